"""Exact integrating factor E(τ) = exp(ντL_h) (acceptance item 2)."""

from __future__ import annotations

import numpy as np

from sweep.flow.grid import Grid
from sweep.flow.integrating_factor import IntegratingFactor, heat_taps

NU = 1.0 / 200.0


def lamb_oseen(x, y, t):
    """Unit-circulation Gaussian vortex ω = exp(−r²/4νt)/(4πνt), exact for the heat eq."""
    return np.exp(-(x * x + y * y) / (4.0 * NU * t)) / (4.0 * np.pi * NU * t)


def test_taps_conserve_circulation_and_decay():
    taps = heat_taps(0.0667, 13)
    # the paper grid's half step: 13 taps hold all but ~2e−12 of the (unit) heat kernel
    assert 0.0 < 1.0 - taps.sum() < 1e-11
    assert taps[0] < 1e-9 and np.allclose(taps, taps[::-1])
    assert abs(heat_taps(0.0667, 31).sum() - 1.0) < 1e-15


def heat_error(dx: float, taps: int = 31) -> float:
    """Max error of n·E(τ) applied to a sampled Gaussian vs the exact heat solution."""
    grid = Grid.from_box((-0.5, 0.5), (-0.5, 0.5), dx)
    x, y = grid.node_coordinates()
    t0, tau, n = 0.5, 0.003, 200  # σ² = 4νt grows from 0.01 to 0.022
    omega = lamb_oseen(x, y, t0)
    half = IntegratingFactor(NU, tau, dx, taps)
    for _ in range(n):
        omega = half(omega)
    exact = lamb_oseen(x, y, t0 + n * tau)
    return float(np.max(np.abs(omega - exact)) / np.max(exact))


def test_gaussian_vortex_matches_heat_solution():
    fine = heat_error(0.005)
    assert fine < 1e-3
    # what is left is the O(Δx²) error of the 5-point Laplacian, not of the time factor
    assert 3.5 < heat_error(0.01) / fine < 4.5


def test_integrating_factor_is_a_semigroup():
    grid = Grid.from_box((-0.5, 0.5), (-0.5, 0.5), 0.015)
    x, y = grid.node_coordinates()
    omega0 = lamb_oseen(x, y, 0.5)
    step = IntegratingFactor(NU, 0.003, grid.dx, 13)
    omega = omega0
    for _ in range(100):
        omega = step(omega)
    once = IntegratingFactor(NU, 0.3, grid.dx, 81)(omega0)
    inner = np.hypot(x, y) < 0.3  # away from the box edge, where the zero padding acts
    assert np.max(np.abs(once - omega)[inner]) < 1e-9 * np.max(omega0)
