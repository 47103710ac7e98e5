"""Disk cache of operators and the steady state: keys, hits, corrupt files."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sweep.flow import PlateSolver, SolverParams
from sweep.flow.cache import load
from sweep.flow.grid import Grid


def test_key_is_stable_and_covers_every_parameter():
    base = SolverParams()
    assert base.key() == SolverParams().key()
    assert base.key() == SolverParams(n_plate=48).key()  # resolved n_plate is what counts
    for change in (
        {"dx": 0.0075},
        {"dt": 0.003},
        {"re": 100.0},
        {"xlim": (-2.5, 3.0)},
        {"ddf": "yang3"},
        {"if_taps": 15},
        {"steady_t_end": 4.0},
    ):
        assert replace(base, **change).key() != base.key(), change


def test_steady_state_is_cached_and_a_corrupt_file_is_rebuilt(tmp_path, small_params):
    solver = PlateSolver(small_params, cache_dir=tmp_path)
    assert not solver.ops.built_from_cache
    first = solver.steady_state()
    path = tmp_path / f"steady-{small_params.key()}.npz"
    assert path.exists() and load(path, small_params.key()) is not None
    again = PlateSolver(small_params, cache_dir=tmp_path)
    assert again.ops.built_from_cache
    assert np.array_equal(again.steady_state().omega, first.omega)
    # flip bytes in the middle of the file: detected, recomputed, rewritten
    raw = bytearray(path.read_bytes())
    mid = len(raw) // 2
    raw[mid : mid + 64] = bytes(64)
    path.write_bytes(bytes(raw))
    assert load(path, small_params.key()) is None
    assert again.steady_state() is again.steady_state()  # memoized in the process
    rebuilt = PlateSolver(small_params, cache_dir=tmp_path).steady_state()
    assert np.allclose(rebuilt.omega, first.omega, rtol=0, atol=1e-12 * np.abs(first.omega).max())
    assert load(path, small_params.key()) is not None
    # a file written under another key is a miss
    assert load(path, replace(small_params, dt=0.01).key()) is None


def test_steady_state_matches_a_fresh_impulsive_start(tmp_path, small_params):
    solver = PlateSolver(small_params, cache_dir=tmp_path)
    steady = solver.steady_state()
    n = round(small_params.steady_t_end / small_params.dt)
    state, _ = solver.run(solver.initial_state(), n)
    assert np.allclose(state.omega, steady.omega, rtol=0, atol=1e-12 * np.abs(state.omega).max())


def test_bad_parameters_are_rejected_early():
    with pytest.raises(ValueError, match="dtype"):
        SolverParams(dtype="float16")
    with pytest.raises(ValueError, match="odd"):
        SolverParams(if_taps=12)
    with pytest.raises(ValueError, match="pivot"):
        Grid.from_box((0.1, 1.0), (-0.5, 0.5), 0.015)
    with pytest.raises(ValueError, match="enlarge the box"):
        PlateSolver(SolverParams(xlim=(-0.3, 0.3), ylim=(-0.2, 0.2)), cache=False)
    # list-valued limits (as a config file gives them) are normalised: the params hash
    assert hash(SolverParams(xlim=[-1.25, 1.5])) == hash(SolverParams())
