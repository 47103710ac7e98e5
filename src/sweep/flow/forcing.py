"""Pulsed point forces (docs/model.md §3 "Disturbance"), defined in wind-tunnel coordinates.

A pulse is a force per unit mass added to the momentum equation. With wind-tunnel
coordinates (x, y) centred on the pivot, a body point (x̂, ŷ) at pitch angle α is
x = x̂ cos α + ŷ sin α, y = −x̂ sin α + ŷ cos α, and a wind-tunnel vector (F_x, F_y) has body
components (F_x cos α − F_y sin α, F_x sin α + F_y cos α).

Two normalisations (docs/model.md §7, config ``fidelity``):

- ``"authors_code"`` (default):
  f = (A_x, A_y)/(2π σ_x σ_y) · exp(−½[(x−x₀)²/σ_x² + (y−y₀)²/σ_y²]) · exp(−(t−t₀)²/σ_t²),
  total impulse ∫∫ f dA dt = σ_t √π (A_x, A_y);
- ``"paper_text"``:
  f = (D_x, D_y)/(π^{3/2} σ_x σ_y σ_t) · exp(−(x−x₀)²/σ_x² − (y−y₀)²/σ_y² − (t−t₀)²/σ_t²),
  total impulse (D_x, D_y).

The force is sampled at the velocity edges in body coordinates (f_x̂ on u-edges, f_ŷ on
v-edges) and enters the vorticity equation as its discrete curl at the nodes. Only edges
joining two interior nodes carry force, so the curl's sum over the nodes telescopes to
zero: the forcing adds no net circulation. A pulse is skipped when |t − t₀| > 4σ_t.
Units: force per unit mass (U²/c); the vorticity source is in U²/c².
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .grid import Grid

NORMALISATIONS = ("authors_code", "paper_text")
SKIP_SIGMAS = 4.0


@dataclass(frozen=True)
class PulseParams:
    """One force pulse: centre (x0, y0) (wind tunnel, origin at the pivot), widths
    sigma_x, sigma_y, peak time t0, duration sigma_t and amplitude (amp_x, amp_y): A for
    ``"authors_code"``, D for ``"paper_text"``."""

    x0: float
    y0: float
    sigma_x: float
    sigma_y: float
    t0: float
    sigma_t: float
    amp_x: float
    amp_y: float
    normalisation: str = "authors_code"

    def __post_init__(self) -> None:
        if self.normalisation not in NORMALISATIONS:
            raise ValueError(
                f"normalisation must be one of {NORMALISATIONS}, got {self.normalisation!r}"
            )
        if min(self.sigma_x, self.sigma_y, self.sigma_t) <= 0:
            raise ValueError("pulse widths must be positive")

    def active(self, t: float) -> bool:
        return abs(t - self.t0) <= SKIP_SIGMAS * self.sigma_t

    def impulse(self) -> tuple[float, float]:
        """Analytic total impulse ∫∫ f dA dt (wind-tunnel components)."""
        if self.normalisation == "authors_code":
            s = self.sigma_t * np.sqrt(np.pi)
            return (s * self.amp_x, s * self.amp_y)
        return (self.amp_x, self.amp_y)

    def profile(self, x: np.ndarray, y: np.ndarray, t: float) -> np.ndarray:
        """Scalar space-time factor g with f = (amp_x, amp_y)·g at wind-tunnel (x, y)."""
        ax = (x - self.x0) / self.sigma_x
        ay = (y - self.y0) / self.sigma_y
        tt = ((t - self.t0) / self.sigma_t) ** 2
        if self.normalisation == "authors_code":
            c = np.exp(-tt) / (2.0 * np.pi * self.sigma_x * self.sigma_y)
            return c * np.exp(-0.5 * (ax * ax + ay * ay))
        c = np.exp(-tt) / (np.pi**1.5 * self.sigma_x * self.sigma_y * self.sigma_t)
        return c * np.exp(-(ax * ax) - ay * ay)


class PulseForcing:
    """Planned evaluation of the pulses' edge forces and vorticity source on a grid."""

    def __init__(self, grid: Grid, dtype=np.float64):
        self.grid = grid
        self.dtype = np.dtype(dtype)
        xu, yu = grid.u_edge_coordinates()
        xv, yv = grid.v_edge_coordinates()
        # interior edges: both end nodes off the outer ring
        self.u_sl = (slice(1, grid.nx - 1), slice(1, grid.ny - 2))
        self.v_sl = (slice(1, grid.nx - 2), slice(1, grid.ny - 1))
        self.xu, self.yu = xu[self.u_sl], yu[self.u_sl]
        self.xv, self.yv = xv[self.v_sl], yv[self.v_sl]

    def edge_forces(
        self, pulses: Sequence[PulseParams], t: float, alpha: float
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Body-frame force (f_x̂ on u-edges, f_ŷ on v-edges), full edge shapes, or None
        when no pulse is active at t."""
        live = [p for p in pulses if p.active(t)]
        if not live:
            return None
        g = self.grid
        ca, sa = np.cos(alpha), np.sin(alpha)
        fu = np.zeros((g.nx, g.ny - 1), dtype=self.dtype)
        fv = np.zeros((g.nx - 1, g.ny), dtype=self.dtype)
        xu_w, yu_w = self.xu * ca + self.yu * sa, -self.xu * sa + self.yu * ca
        xv_w, yv_w = self.xv * ca + self.yv * sa, -self.xv * sa + self.yv * ca
        for p in live:
            # body components of the wind-tunnel amplitude
            fxh = p.amp_x * ca - p.amp_y * sa
            fyh = p.amp_x * sa + p.amp_y * ca
            fu[self.u_sl] += fxh * p.profile(xu_w, yu_w, t)
            fv[self.v_sl] += fyh * p.profile(xv_w, yv_w, t)
        return fu, fv

    def vorticity_source(
        self, pulses: Sequence[PulseParams], t: float, alpha: float, out: np.ndarray
    ) -> bool:
        """Add curl f = ∂f_ŷ/∂x̂ − ∂f_x̂/∂ŷ at the interior nodes to ``out``; True if any."""
        forces = self.edge_forces(pulses, t, alpha)
        if forces is None:
            return False
        fu, fv = forces
        dx = self.grid.dx
        out[1:-1, 1:-1] += (fv[1:, 1:-1] - fv[:-1, 1:-1]) / dx - (fu[1:-1, 1:] - fu[1:-1, :-1]) / dx
        return True
