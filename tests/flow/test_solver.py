"""Body-frame plate solver: symmetry, signs, loads, immutability, divergence (items 4, 8, 9)."""

from __future__ import annotations

import numpy as np
import pytest

from sweep.flow import PlateSolver, PulseParams, SolverDiverged, SolverParams

ALPHA10 = np.radians(10.0)


def test_zero_incidence_has_no_lift(paper_solver):
    state = paper_solver.initial_state()
    for _ in range(100):
        state, out = paper_solver.step(state, 0.0)
        assert abs(out.c_L) < 1e-10
        assert abs(out.c_M) < 1e-10
    assert out.c_D > 0.3  # skin friction of the young boundary layers (both sides)


def test_symmetric_pulse_keeps_zero_lift(paper_solver):
    # a pulse on the chord line pushing along it: the flow stays mirror-symmetric
    pulse = PulseParams(-1.0, 0.0, 0.07, 0.07, 0.1, 0.02, 1.0, 0.0)
    state = paper_solver.steady_state()
    c_d = []
    for _ in range(100):
        state, out = paper_solver.step(state, 0.0, [pulse])
        assert abs(out.c_L) < 1e-10 and abs(out.c_M) < 1e-10
        c_d.append(out.c_D)
    assert np.ptp(c_d) > 1e-3  # the disturbance did reach the plate


def test_steady_state_is_symmetric_and_drags(paper_solver):
    steady = paper_solver.steady_state()
    assert steady.t == 0.0 and steady.alpha == 0.0 and steady.alpha_dot == 0.0
    _state, out = paper_solver.step(steady, 0.0)
    assert abs(out.c_L) < 1e-10
    assert 0.2 < out.c_D < 0.32  # design notes: ≈ 0.26 at t = 5 in the paper box


@pytest.fixture(scope="module")
def alpha10_run(paper_solver):
    state, outs = paper_solver.run(paper_solver.initial_state(alpha=ALPHA10), 50)
    return state, outs


def test_signs_at_positive_incidence(alpha10_run):
    _, outs = alpha10_run
    out = outs[-1]
    assert out.c_L > 0.4 and out.c_D > 0.0
    # the lift acts near the quarter chord, ahead of the pivot: nose-up moment ≈ c_L/4
    assert 0.15 < out.c_M / out.c_L < 0.35
    dp = out.pressure_at(np.linspace(-0.4, 0.4, 9))
    assert np.all(dp > 0.0) and dp[0] > dp[-1]  # pushes up, strongest at the leading edge


def test_pressure_jump_integrates_to_the_normal_force(alpha10_run):
    _, outs = alpha10_run
    for out in outs[10::10]:
        # normal force per unit span from the wind-tunnel coefficients
        c_n = out.c_L * np.cos(out.alpha) + out.c_D * np.sin(out.alpha)
        x = np.linspace(-0.5, 0.5, 2001)
        for smooth in (True, False):
            integral = np.trapezoid(out.pressure_at(x, smooth=smooth), x)
            assert abs(integral - 0.5 * c_n) < 0.02 * abs(0.5 * c_n)


def test_step_never_mutates_its_input(paper_solver, alpha10_run):
    state, _ = alpha10_run
    before = state.omega.copy()
    assert not state.omega.flags.writeable and not state.psi.flags.writeable
    new, _ = paper_solver.step(state, 3.0)
    assert np.array_equal(state.omega, before)
    assert new.t == pytest.approx(state.t + paper_solver.params.dt)
    h = paper_solver.params.dt
    assert new.alpha == pytest.approx(state.alpha + 0.5 * 3.0 * h * h)
    assert new.alpha_dot == pytest.approx(3.0 * h)


def test_pitch_rate_far_beyond_limit_raises(paper_solver):
    state = paper_solver.steady_state()
    outs = []
    with pytest.raises(SolverDiverged) as info:
        for _ in range(200):
            state, out = paper_solver.step(state, 20.0)  # α̇ grows by 0.12 per step
            outs.append(out)
    assert "CFL" in info.value.cause and "α̇" in info.value.cause and info.value.t > 0.0
    assert all(np.isfinite(o.c_L) for o in outs)
    # raised just beyond the env's bound |α̇| < 1.8, where the corner CFL passes the limit
    assert 1.8 < abs(outs[-1].alpha_dot) < 2.3


def test_legitimate_pitch_rates_do_not_raise(paper_solver):
    # the env's bounds |α̇| < 1.8, |α| < 60°: the worst corner CFL stays below the limit
    assert paper_solver.cfl_limit > 2.0
    for alpha in np.radians([0.0, 45.0, -45.0, 59.0]):
        for rate in (1.79, -1.79):
            assert paper_solver.kinematic_cfl(alpha, rate) < paper_solver.cfl_limit
    assert paper_solver.kinematic_cfl(0.0, 3.0) > paper_solver.cfl_limit


def test_non_finite_state_raises(paper_solver):
    steady = paper_solver.steady_state()
    omega = np.array(steady.omega)
    omega[100, 30] = np.nan
    bad = type(steady)(1.0, 0.0, 0.0, omega, np.array(steady.psi))
    with pytest.raises(SolverDiverged, match="non-finite") as info:
        paper_solver.step(bad, 0.0)
    assert info.value.t == pytest.approx(1.0 + paper_solver.params.dt)


def test_vorticity_has_coordinates(paper_solver, alpha10_run):
    state, _ = alpha10_run
    x, y, omega = paper_solver.vorticity(state)
    assert omega.shape == (x.size, y.size) == (185, 69)
    assert x[0] == pytest.approx(-1.26) and y[-1] == pytest.approx(0.51)
    _xw, yw, _ = paper_solver.vorticity(state, frame="wind_tunnel")
    # the trailing edge (x̂ = 0.5, ŷ = 0) sits below the pivot at positive incidence
    i_te = int(np.argmin(np.abs(x - 0.5)))
    assert yw[i_te, paper_solver.grid.j0] == pytest.approx(-0.5 * np.sin(state.alpha), abs=0.02)
    # Kelvin: an impulsive start from rest keeps zero total circulation (nothing left the box)
    assert abs(omega.sum()) < 1e-10 * np.abs(omega).sum()


def test_float32_fields_track_float64(alpha10_run, cache_dir):
    single = PlateSolver(SolverParams(dtype="float32"), cache_dir=cache_dir)
    state, outs = single.run(single.initial_state(alpha=ALPHA10), 50)
    assert state.omega.dtype == np.float32
    ref = alpha10_run[1][-1]
    assert abs(outs[-1].c_L - ref.c_L) < 1e-4 * abs(ref.c_L)
    assert abs(outs[-1].c_D - ref.c_D) < 1e-4 * abs(ref.c_D)
