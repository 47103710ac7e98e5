"""The planned operators of the body-frame plate problem, built once per parameter set.

Because the plate never moves in the body frame, everything linear is fixed:

- the LGF kernel transforms of the full-box Poisson solve and of the compact solve over the
  window W that holds the force fields (the support of E(h/2)B₁);
- the integrating factor H = E(h/2);
- the surface operators EC and B₁ (``plate.py``) and the force fields restricted to W,
  M_H = H B₁ and M₀ = B₁ (dense, |W| × 2n);
- the Schur complements S_H = EC Ψ(M_H), S₀ = EC Ψ(M₀) (2n × 2n; Ψ the Poisson solve,
  built from 2n compact solves) and their inverses. S is well conditioned (≈ 30 at
  ds/Δx = 1.4), so an explicit inverse is an accurate and the fastest "factorization".

The LGF transforms, the Schur inverses and the window fields are cached on disk
(``cache.py``) under ``SolverParams.key()``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .cache import load_or_build
from .integrating_factor import IntegratingFactor
from .lgf import lgf_table
from .params import SolverParams
from .plate import SurfaceOperators, plate_points
from .poisson import LGFConvolution, Window


class FlowOperators:
    """All planned operators for ``params``; ``cache_dir=None`` disables the disk cache."""

    def __init__(self, params: SolverParams, cache_dir: Path | None = None):
        self.params = params
        dt = params.np_dtype
        self.grid = g = params.grid()
        self.xhat, self.ds = plate_points(params.n_points)
        self.n = self.xhat.size
        self.surface = SurfaceOperators(g, self.xhat, np.zeros(self.n), self.ds, params.ddf, dt)
        self.half = IntegratingFactor(params.nu, 0.5 * params.dt, g.dx, params.if_taps, dt)
        b1 = self.surface.b1_dense()
        hb1 = IntegratingFactor(params.nu, 0.5 * params.dt, g.dx, params.if_taps)(b1)
        support = np.any(hb1 != 0.0, axis=2) | np.any(b1 != 0.0, axis=2)
        self.window = w = Window.bounding(support)
        if w.i_lo < 1 or w.j_lo < 1 or w.i_lo + w.ni > g.nx - 1 or w.j_lo + w.nj > g.ny - 1:
            raise ValueError("the plate's force support reaches the outer ring; enlarge the box")
        self.built_from_cache = False
        arrays, hit = load_or_build(
            cache_dir, "operators", params.key(), lambda: self._build(b1, hb1)
        )
        self.built_from_cache = hit
        self.poisson = self._conv(Window.full(g), arrays["khat_full"])
        self.poisson_window = self._conv(w, arrays["khat_window"])
        nwin = w.ni * w.nj
        self.m = {"H": arrays["m_H"].astype(dt), "0": arrays["m_0"].astype(dt)}
        self.s_inv = {"H": arrays["sinv_H"], "0": arrays["sinv_0"]}
        assert self.m["H"].shape == (nwin, 2 * self.n)

    def _conv(self, window: Window, khat: np.ndarray) -> LGFConvolution:
        return LGFConvolution(self.grid, None, window, self.params.np_dtype, khat=khat)

    def _build(self, b1: np.ndarray, hb1: np.ndarray) -> dict[str, np.ndarray]:
        g, w = self.grid, self.window
        table = lgf_table(g.nx - 1, g.ny - 1)
        full = LGFConvolution(g, table, Window.full(g))
        win = LGFConvolution(g, table, w)
        sl = w.slices
        m_h = hb1[sl].reshape(w.ni * w.nj, 2 * self.n)
        m_0 = b1[sl].reshape(w.ni * w.nj, 2 * self.n)
        out = {"khat_full": full.khat, "khat_window": win.khat, "m_H": m_h, "m_0": m_0}
        for kind, m in (("H", m_h), ("0", m_0)):
            s = np.empty((2 * self.n, 2 * self.n))
            for k in range(2 * self.n):
                psi = win(m[:, k].reshape(w.ni, w.nj))
                s[:, k] = self.surface.point_velocity(psi)
            out[f"sinv_{kind}"] = np.linalg.inv(s)
            out[f"cond_{kind}"] = np.array(np.linalg.cond(s))
        return out
