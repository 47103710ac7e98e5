"""Discrete delta functions: moment conditions and the plate's surface operators."""

from __future__ import annotations

import numpy as np
import pytest

from sweep.flow.ddf import kernel
from sweep.flow.grid import Grid
from sweep.flow.plate import SurfaceOperators, plate_points


@pytest.mark.parametrize("name", ["roma", "yang3"])
def test_moments(name):
    phi, half = kernel(name)
    k = np.arange(-4, 5)
    for r in np.linspace(0.0, 1.0, 23):
        w = phi(r - k)
        assert abs(w.sum() - 1.0) < 1e-14
        assert abs(np.dot(r - k, w)) < 1e-14
        assert np.all(w[np.abs(r - k) >= half] == 0.0)


def test_unknown_ddf_is_rejected():
    with pytest.raises(ValueError, match="unknown DDF"):
        kernel("peskin9")


@pytest.mark.parametrize("name", ["roma", "yang3"])
def test_interpolation_exact_for_linear_streamfunction(name):
    # ψ = a y − b x is the uniform flow (a, b): E C ψ must give it at every point
    grid = Grid.from_box((-0.8, 0.9), (-0.4, 0.4), 0.03)
    xhat, ds = plate_points(24)
    ops = SurfaceOperators(grid, xhat, 0.3 * xhat, ds, name)
    x, y = grid.node_coordinates()
    vel = ops.point_velocity(0.7 * y - 0.2 * x)
    assert np.allclose(vel[:24], 0.7, atol=1e-12) and np.allclose(vel[24:], 0.2, atol=1e-12)
    # B₁ = (ds/Δx²)(EC)ᵀ: a uniform traction creates no net circulation
    src = ops.vorticity_source(np.concatenate([np.ones(24), 0.5 * np.ones(24)]))
    assert abs(src.sum()) < 1e-9 * np.abs(src).sum()
