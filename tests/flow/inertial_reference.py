"""Test-only reference: the pitching plate moving through a grid fixed in the wind tunnel.

Same numerics as ``sweep.flow`` (LGF Poisson solve, integrating factor, IF-HERK, DDF), but
in the inertial frame: the plate's points X_k(t) = x̂_k (cos α, −sin α) move, so the
surface operators and both Schur complements are rebuilt at every constraint time
(≈ 40× slower than the body-frame solver; fine for a short validation run). The free
stream is (1, 0), the plate velocity Ω ẑ × X with Ω = −α̇, and there is no frame velocity.
"""

from __future__ import annotations

import numpy as np

from sweep.flow.advection import Advection
from sweep.flow.ifherk import ifherk_step
from sweep.flow.integrating_factor import IntegratingFactor
from sweep.flow.lgf import lgf_table
from sweep.flow.params import SolverParams
from sweep.flow.plate import SurfaceOperators, advance, plate_points
from sweep.flow.poisson import LGFConvolution, Window


class InertialPlate:
    """ConstrainedSystem of the plate pitching from α = 0 with constant α̈ from t = 0."""

    def __init__(self, params: SolverParams, alpha_ddot: float):
        self.p = params
        self.alpha_ddot = alpha_ddot
        self.grid = g = params.grid()
        self.table = lgf_table(g.nx - 1, g.ny - 1)
        self.poisson = LGFConvolution(g, self.table, Window.full(g))
        self.half = IntegratingFactor(params.nu, 0.5 * params.dt, g.dx, params.if_taps)
        self.adv = Advection(g)
        self.xhat, self.ds = plate_points(params.n_points)
        self.n = self.xhat.size
        self._built: dict = {}
        self._last = None

    def kinematics(self, t: float) -> tuple[float, float]:
        return advance(0.0, 0.0, self.alpha_ddot, t)

    def points(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        a, _ = self.kinematics(t)
        return self.xhat * np.cos(a), -self.xhat * np.sin(a)

    def _ops(self, t: float, kind: str):
        key = (round(t, 12), kind)
        if key in self._built:
            return self._built[key]
        g, n2 = self.grid, 2 * self.n
        px, py = self.points(t)
        surf = SurfaceOperators(g, px, py, self.ds, self.p.ddf)
        b1 = surf.b1_dense()
        if kind == "H":
            sup = Window.bounding(np.any(b1 != 0.0, axis=2))
            pad = self.p.if_taps // 2
            sl = (
                slice(sup.i_lo - pad, sup.i_lo + sup.ni + pad),
                slice(sup.j_lo - pad, sup.j_lo + sup.nj + pad),
            )
            m = np.zeros_like(b1)
            m[sl] = self.half(b1[sl])
        else:
            m = b1
        win = Window.bounding(np.any(m != 0.0, axis=2))
        conv = LGFConvolution(g, self.table, win)
        mw = m[win.slices].reshape(win.ni * win.nj, n2)
        s = np.empty((n2, n2))
        for k in range(n2):
            s[:, k] = surf.point_velocity(conv(mw[:, k].reshape(win.ni, win.nj)))
        ops = (surf, win, conv, mw, np.linalg.inv(s))
        self._built = {key: ops}  # keep only the latest (memory)
        return ops

    # ConstrainedSystem roles
    def explicit(self, omega, psi, t, out, want_cfl):
        return self.adv(omega, psi, 0.0, 0.0, out, want_cfl)

    def half_step(self, x):
        return self.half(x)

    def project(self, ystar, t, kind):
        surf, win, conv, mw, sinv = self._last = self._ops(t, kind)
        ystar[0, :] = ystar[-1, :] = 0.0
        ystar[:, 0] = ystar[:, -1] = 0.0
        psi = self.poisson(ystar)
        _, ad = self.kinematics(t)
        px, py = self.points(t)
        r2 = np.concatenate([ad * py - 1.0, -ad * px]) - surf.point_velocity(psi)
        g = sinv @ r2
        corr = (mw @ g).reshape(win.ni, win.nj)
        ystar[win.slices] += corr
        psi += conv(corr)
        return ystar, psi, g

    def add_force(self, x, g, kind, scale):
        _, win, _, mw, _ = self._last
        x[win.slices] += (scale * (mw @ g)).reshape(win.ni, win.nj)

    def run(self, n_steps: int) -> np.ndarray:
        """Impulsive start; rows (t, c_L, c_D, c_M) per step (wind-tunnel axes)."""
        h = self.p.dt
        omega = np.zeros(self.grid.shape)
        psi = np.zeros(self.grid.shape)
        work = np.empty(self.grid.shape)
        rows = []
        for k in range(n_steps):
            t = k * h
            omega, psi, z, _ = ifherk_step(self, omega, psi, t, h, work)
            px, py = self.points(t + h)
            fx, fy = -self.ds * z[: self.n], -self.ds * z[self.n :]
            moment = -np.sum(px * fy - py * fx)  # clockwise (nose-up) positive
            rows.append((t + h, 2 * fy.sum(), 2 * fx.sum(), 2 * moment))
        return np.array(rows)
