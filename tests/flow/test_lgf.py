"""LGF and the free-space Poisson solve (acceptance item 1)."""

from __future__ import annotations

import numpy as np

from sweep.flow.grid import Grid, laplacian
from sweep.flow.lgf import lgf_asymptotic, lgf_full, lgf_integral, lgf_table
from sweep.flow.poisson import LGFConvolution, Window


def unit_laplacian(g: np.ndarray) -> np.ndarray:
    return g[2:, 1:-1] + g[:-2, 1:-1] + g[1:-1, 2:] + g[1:-1, :-2] - 4.0 * g[1:-1, 1:-1]


def test_lgf_known_values():
    t = lgf_table(3, 3)
    assert t[0, 0] == 0.0
    assert abs(t[1, 0] - 0.25) < 1e-14
    assert abs(t[1, 1] - 1.0 / np.pi) < 1e-14
    assert np.allclose(t, t.T, atol=1e-14)


def test_laplacian_of_lgf_is_delta():
    # big enough that the far-field expansion is used in part of it
    g = lgf_full(140, 60)
    lap = unit_laplacian(g)
    delta = np.zeros_like(lap)
    delta[139, 59] = 1.0
    assert np.max(np.abs(lap - delta)) < 1e-12


def test_expansion_matches_integral_in_far_field():
    m = np.array([90, 110, 130])
    n = np.array([0, 37, 80])
    quad = lgf_integral(m, n)
    mm, nn = np.meshgrid(m, n, indexing="ij")
    assert np.max(np.abs(quad - lgf_asymptotic(mm, nn))) < 1e-12


def test_poisson_solve_inverts_laplacian_for_compact_vorticity():
    rng = np.random.default_rng(1)
    grid = Grid.from_box((-0.6, 0.9), (-0.4, 0.4), 0.02)
    table = lgf_table(grid.nx - 1, grid.ny - 1)
    solve = LGFConvolution(grid, table, Window.full(grid))
    omega = np.zeros(grid.shape)
    omega[20:45, 10:30] = rng.standard_normal((25, 20))
    psi = solve(omega)
    residual = -laplacian(grid, psi) - omega
    assert np.max(np.abs(residual[1:-1, 1:-1])) < 1e-10 * np.max(np.abs(omega))
    # the windowed (compact-source) plan gives the same streamfunction
    win = LGFConvolution(grid, table, Window(18, 8, 30, 25))
    assert np.max(np.abs(win(omega) - psi)) < 1e-12 * np.max(np.abs(psi))


def test_point_vortex_far_field_is_logarithmic():
    grid = Grid.from_box((-1.0, 1.0), (-1.0, 1.0), 0.01)
    table = lgf_table(grid.nx - 1, grid.ny - 1)
    solve = LGFConvolution(grid, table, Window.full(grid))
    omega = np.zeros(grid.shape)
    omega[grid.i0, grid.j0] = 1.0 / grid.dx**2  # unit circulation
    psi = solve(omega)
    x, y = grid.node_coordinates()
    r = np.hypot(x, y)
    far = r > 0.5
    # ψ = −ln(r)/2π + const for a unit point vortex (ψ = −Δx²(G∗ω) = −G)
    rest = psi[far] + np.log(r[far]) / (2.0 * np.pi)
    const = -(np.euler_gamma + 1.5 * np.log(2.0) - np.log(grid.dx)) / (2.0 * np.pi)
    # the leading correction −P₄/(24π r⁶) (r in cells) varies by ±1/(24π r²)
    bound = 2.0 / (24.0 * np.pi * (0.5 / grid.dx) ** 2)
    assert np.ptp(rest) < 1.1 * bound
    assert abs(np.median(rest) - const) < bound
