"""Shared solvers for the flow tests (operators cached in a per-session temporary dir)."""

from __future__ import annotations

import pytest

from sweep.flow import PlateSolver, SolverParams

#: a coarse, small box: cheap enough for order-of-accuracy and cache tests
SMALL = SolverParams(dx=0.03, dt=0.012, xlim=(-0.8, 0.9), ylim=(-0.4, 0.4), steady_t_end=0.06)


@pytest.fixture(scope="session")
def cache_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("flow-cache")


@pytest.fixture(scope="session")
def paper_solver(cache_dir) -> PlateSolver:
    return PlateSolver(SolverParams(), cache_dir=cache_dir)


@pytest.fixture(scope="session")
def small_solver(cache_dir) -> PlateSolver:
    return PlateSolver(SMALL, cache_dir=cache_dir)


@pytest.fixture(scope="session")
def small_params() -> SolverParams:
    return SMALL
