"""Exact integrating factor E(τ) = exp(ντ L_h) of the discrete heat equation.

The 5-point Laplacian splits as L_h = (D²_x + D²_y)/Δx² with commuting 1-D second
differences, so E(τ) = exp(b D²_x) exp(b D²_y) with b = ντ/Δx² (dimensionless). On the
unbounded lattice the 1-D factor is the convolution with the taps

    e_n = e^{−2b} I_n(2b) = ive(n, 2b),   n ∈ ℤ,

(I_n the modified Bessel function), which decay super-exponentially: for the half step of
the paper's grid (b = νΔt/(2Δx²) ≈ 0.067) e₆ ≈ 1e−10 and the 13 taps e₋₆ … e₆ miss
a mass of 2e−12. A warning is issued when the truncated mass 1 − Σe_n exceeds 1e−10.
Vorticity is zero outside the node box (free space), so each pass is a zero-padded 1-D
correlation; applying the two passes gives E(τ)ω exactly for the truncated taps.
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy.ndimage import correlate1d
from scipy.special import ive


def heat_taps(b: float, n_taps: int) -> np.ndarray:
    """Symmetric 1-D taps e_n = ive(n, 2b), n = −(n_taps−1)/2 … (n_taps−1)/2 (n_taps odd)."""
    if n_taps % 2 != 1 or n_taps < 1:
        raise ValueError(f"n_taps must be odd and positive, got {n_taps}")
    half = n_taps // 2
    return ive(np.abs(np.arange(-half, half + 1)), 2.0 * b)


class IntegratingFactor:
    """Planned E(τ) = exp(ντ L_h) on a node box of spacing ``dx`` (τ in convective times)."""

    def __init__(self, nu: float, tau: float, dx: float, n_taps: int, dtype=np.float64):
        self.b = nu * tau / dx**2
        taps = heat_taps(self.b, n_taps)
        if 1.0 - taps.sum() > 1e-10:
            warnings.warn(
                f"{n_taps} integrating-factor taps truncate a mass {1.0 - taps.sum():.1e} "
                f"at b = ντ/Δx² = {self.b:.3g}; use more taps",
                stacklevel=2,
            )
        self.taps = taps.astype(dtype)
        self.identity = tau == 0.0

    def __call__(self, omega: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """E(τ)ω (a new array unless ``out`` is given; ``out`` must not alias ``omega``)."""
        if self.identity:
            if out is None:
                return omega.copy()
            out[...] = omega
            return out
        tmp = correlate1d(omega, self.taps, axis=0, mode="constant", cval=0.0)
        return correlate1d(tmp, self.taps, axis=1, mode="constant", cval=0.0, output=out)
