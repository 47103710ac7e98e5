"""Parameters of the viscous solver (docs/model.md §3) and their stable cache key."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass

import numpy as np

from .grid import Grid

#: bump when a change of the numerics invalidates cached operators or steady states
CACHE_VERSION = 1


@dataclass(frozen=True)
class SolverParams:
    """Viscous flat-plate solver parameters (nondimensional: U = c = ρ = 1).

    re: Reynolds number Uc/ν. dx: grid spacing (paper: 3/Re). dt: solver step (paper:
    0.4Δx). xlim, ylim: the body-frame box (free space beyond; vorticity leaving it is
    lost). n_plate: number of plate points (None: round(1/(ds_ratio·Δx)), 48 on the paper's
    grid). ddf: ``"roma"`` or ``"yang3"``. if_taps: taps of the 1-D integrating factor
    (odd). dtype: ``"float64"`` or ``"float32"`` for the grid fields. steady_t_end: length
    of the impulsive start that defines the cached α = 0 steady state. cfl_max: the
    integrator's stability limit on (|û_x| + |û_y|)Δt/Δx; None computes it from the
    scheme with the exact viscous factor (``ifherk.stability_limit``: √3 without viscosity,
    2.07 on the paper's grid).
    """

    re: float = 200.0
    dx: float = 0.015
    dt: float = 0.006
    xlim: tuple[float, float] = (-1.25, 1.5)
    ylim: tuple[float, float] = (-0.5, 0.5)
    n_plate: int | None = None
    ds_ratio: float = 1.4
    ddf: str = "roma"
    if_taps: int = 13
    dtype: str = "float64"
    steady_t_end: float = 5.0
    cfl_max: float | None = None

    def __post_init__(self) -> None:
        if self.dtype not in ("float64", "float32"):
            raise ValueError(f"dtype must be 'float64' or 'float32', got {self.dtype!r}")
        if self.if_taps % 2 != 1:
            raise ValueError(f"if_taps must be odd, got {self.if_taps}")
        if self.re <= 0 or self.dx <= 0 or self.dt <= 0:
            raise ValueError("re, dx and dt must be positive")
        object.__setattr__(self, "xlim", tuple(float(v) for v in self.xlim))
        object.__setattr__(self, "ylim", tuple(float(v) for v in self.ylim))

    @property
    def nu(self) -> float:
        return 1.0 / self.re

    @property
    def n_points(self) -> int:
        """Resolved number of plate points."""
        if self.n_plate is not None:
            return int(self.n_plate)
        return max(2, round(1.0 / (self.ds_ratio * self.dx)))

    @property
    def np_dtype(self) -> np.dtype:
        return np.dtype(self.dtype)

    def grid(self) -> Grid:
        return Grid.from_box(self.xlim, self.ylim, self.dx)

    def key(self) -> str:
        """Stable hash of every parameter (with n_plate resolved) and the cache version."""
        d = asdict(self)
        d["n_plate"] = self.n_points
        d["version"] = CACHE_VERSION
        text = json.dumps(d, sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()[:20]
