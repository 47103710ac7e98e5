"""Nonlinear term of the body-frame vorticity equation: N(ω) = −∇·(ω û).

In the body frame (pitch rate α̇, rotation rate Ω = −α̇ counter-clockwise) the absolute
vorticity ω is carried by the velocity relative to the rotating grid,

    û = u′ − Ω ẑ × x̂ = (u_ψ + cos α − α̇ ŷ,  v_ψ + sin α + α̇ x̂),

with (u_ψ, v_ψ) = (∂ψ/∂ŷ, −∂ψ/∂x̂) the velocity induced by the vorticity and (cos α, sin α)
the free stream (1, 0) of the wind tunnel in body axes. Both parts are divergence-free,
and with absolute vorticity there is no Coriolis or Euler source. Discretization: fluxes
ω û on the cell edges (x̂-flux at (x_{i+½}, y_j), ŷ-flux at (x_i, y_{j+½})) with two-point
averages of ω and the edge-averaged velocity, then the divergence at the interior nodes;
this conserves circulation to round-off. The outer ring of nodes gets N = 0, so
vorticity that reaches it is not advected further (it is deleted: free-space outflow).
Units: 1/time².
"""

from __future__ import annotations

import numpy as np

from . import jit
from .grid import Grid


class Advection:
    """Planned N(ω, ψ; α, α̇) on a node grid, with preallocated work arrays."""

    def __init__(self, grid: Grid, dtype=np.float64, use_jit: bool | None = None):
        self.grid = grid
        self.use_jit = jit.HAVE_NUMBA if use_jit is None else use_jit
        if self.use_jit:
            jit.warm_up()
        self.xs = grid.x.astype(dtype)
        self.ys = grid.y.astype(dtype)
        self.ux = np.zeros((grid.nx - 1, grid.ny), dtype)
        self.vy = np.zeros((grid.nx, grid.ny - 1), dtype)
        nx, ny = grid.shape
        self.inv2dx = 0.5 / grid.dx
        self.invdx = 1.0 / grid.dx
        dt = np.dtype(dtype)
        self.y_mid = grid.y[1:-1][None, :].astype(dt)  # ŷ at the x̂-flux rows
        self.x_mid = grid.x[1:-1][:, None].astype(dt)  # x̂ at the ŷ-flux columns
        self.uc = np.empty((nx, ny - 2), dt)
        self.vc = np.empty((nx - 2, ny), dt)
        self.fx = np.empty((nx - 1, ny - 2), dt)
        self.fy = np.empty((nx - 2, ny - 1), dt)
        self.tmpx = np.empty((nx - 1, ny - 2), dt)
        self.tmpy = np.empty((nx - 2, ny - 1), dt)

    def __call__(
        self,
        omega: np.ndarray,
        psi: np.ndarray,
        alpha: float,
        alpha_dot: float,
        out: np.ndarray,
        want_cfl: bool = False,
    ) -> float:
        """Write N into ``out`` (ring zero); return max(|û_x| + |û_y|)/Δx if asked (else 0).

        The CFL number is this value times Δt.
        """
        if self.use_jit:
            return jit.advect(
                omega, psi, np.cos(alpha), np.sin(alpha), alpha_dot, self.xs, self.ys,
                self.inv2dx, self.invdx, self.ux, self.vy, out, want_cfl,
            )  # fmt: skip
        uc, vc, fx, fy, tx, ty = self.uc, self.vc, self.fx, self.fy, self.tmpx, self.tmpy
        # node-centred u_ψ = ∂ψ/∂y (rows j = 1..ny−2), v_ψ = −∂ψ/∂x (columns i = 1..nx−2)
        np.subtract(psi[:, 2:], psi[:, :-2], out=uc)
        uc *= self.inv2dx
        np.subtract(psi[:-2, :], psi[2:, :], out=vc)
        vc *= self.inv2dx
        # x̂-flux at (i+½, j): û_x = avg(u_ψ) + cos α − α̇ ŷ
        np.add(uc[:-1], uc[1:], out=fx)
        fx *= 0.5
        fx += np.cos(alpha) - alpha_dot * self.y_mid
        cfl = 0.0
        if want_cfl:
            cfl_x = np.abs(fx[:-1]) + np.abs(fx[1:])
        np.add(omega[:-1, 1:-1], omega[1:, 1:-1], out=tx)
        tx *= 0.5
        fx *= tx
        # ŷ-flux at (i, j+½): û_y = avg(v_ψ) + sin α + α̇ x̂
        np.add(vc[:, :-1], vc[:, 1:], out=fy)
        fy *= 0.5
        fy += np.sin(alpha) + alpha_dot * self.x_mid
        if want_cfl:
            cfl_y = np.abs(fy[:, :-1]) + np.abs(fy[:, 1:])
            cfl = 0.5 * float(np.max(cfl_x + cfl_y)) * self.invdx
        np.add(omega[1:-1, :-1], omega[1:-1, 1:], out=ty)
        ty *= 0.5
        fy *= ty
        inner = out[1:-1, 1:-1]
        np.subtract(fx[:-1], fx[1:], out=inner)
        inner += fy[:, :-1]
        inner -= fy[:, 1:]
        inner *= self.invdx
        out[0, :] = 0.0
        out[-1, :] = 0.0
        out[:, 0] = 0.0
        out[:, -1] = 0.0
        return cfl
