"""Body-frame advection term: conservation, frame velocity, numba/numpy agreement."""

from __future__ import annotations

import numpy as np

from sweep.flow.advection import Advection
from sweep.flow.grid import Grid

GRID = Grid.from_box((-1.25, 1.5), (-0.5, 0.5), 0.015)


def blob(x0=0.2, y0=0.1, s=0.05):
    x, y = GRID.node_coordinates()
    w = np.exp(-((x - x0) ** 2 + (y - y0) ** 2) / s**2)
    w[[0, -1], :] = 0.0  # the solver keeps the outer ring at zero
    w[:, [0, -1]] = 0.0
    return w


def test_conserves_circulation_and_agrees_across_backends():
    rng = np.random.default_rng(3)
    omega = blob()
    psi = rng.standard_normal(GRID.shape) * 1e-2
    outs = []
    for use_jit in (True, False):
        out = np.empty(GRID.shape)
        cfl = Advection(GRID, use_jit=use_jit)(omega, psi, 0.2, 0.7, out, True)
        outs.append((out, cfl))
        assert abs(out.sum()) < 1e-12 * np.abs(out).sum()
    assert np.allclose(outs[0][0], outs[1][0], rtol=0, atol=1e-12 * np.abs(outs[1][0]).max())
    assert abs(outs[0][1] - outs[1][1]) < 1e-12 * outs[1][1]


def test_rotating_frame_carries_a_blob_the_right_way():
    # no induced velocity, no free stream: pure frame rotation. With α̇ > 0 (nose-up,
    # clockwise) the fluid turns counter-clockwise relative to the body: at (0.2, 0.1) the
    # relative velocity is (−α̇ŷ, α̇x̂) ∝ (−0.1, 0.2), so ∂ω/∂t = −û·∇ω
    omega = blob()
    out = np.empty(GRID.shape)
    Advection(GRID)(omega, np.zeros(GRID.shape), np.pi / 2, 1.0, out)  # cos α ≈ 0 …
    x, y = GRID.node_coordinates()
    gx, gy = np.gradient(omega, GRID.dx)
    # … sin α = 1 adds a uniform (0, 1) stream
    expect = -((-y) * gx + (x + 1.0) * gy)
    inner = (slice(2, -2), slice(2, -2))
    err = np.abs(out - expect)[inner].max() / np.abs(expect).max()
    assert err < 0.02
