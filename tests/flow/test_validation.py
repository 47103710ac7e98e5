"""Long validation runs (slow): Wagner, box size, refinement, frame, the paper's Table.

Acceptance items 5 and 6, the paper's Table (no control and P-control, docs/model.md §3), the
steady lift at 10° and a Theodorsen trend check. Values printed (``-s``) on the paper's
grid when this was written (2026-12-13): c_L(0.3, 0.6, 0.9) = 0.5926, 0.6421, 0.6946
(3.4, 4.0, 3.0 % below Wagner); box 2× within 0.17 % for t ≤ 0.8; Δx/2 changes c_L(0.6) by
1.2 %; body frame vs fixed grid 2.1 % (c_L), 1.8 % (c_M); representative ‖c_L‖₁ 0.2477,
return 58.72; extreme ‖c_L‖₁ 1.246, return −107.7; P-control returns 70.8, 76.7, 74.1, 62.3
(paper 70.6, 76.5, 73.8, 63.1); steady c_L(10°) 0.728; pitching at k = 0.5, 1: amplitude
0.86, 0.65 of Theodorsen's, phase 16°, 14° behind.
"""

from __future__ import annotations

import numpy as np
import pytest

from sweep.flow import FlowState, PlateSolver, PulseParams, SolverParams

from .inertial_reference import InertialPlate

ALPHA = np.radians(10.0)


def wagner(t):
    """Jones' approximation of Wagner's function, s = 2t semichords."""
    s = 2.0 * np.asarray(t)
    return 1.0 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)


def impulsive_lift(params: SolverParams, t_end: float, cache_dir) -> np.ndarray:
    solver = PlateSolver(params, cache_dir=cache_dir)
    n = round(t_end / params.dt)
    _, outs = solver.run(solver.initial_state(alpha=ALPHA), n)
    return np.array([(o.t, o.c_L) for o in outs])


def lift_at(run: np.ndarray, t: float) -> float:
    return float(np.interp(t, run[:, 0], run[:, 1]))


@pytest.fixture(scope="module")
def paper_run(cache_dir):
    return impulsive_lift(SolverParams(), 0.9, cache_dir)


@pytest.mark.slow
def test_impulsive_start_below_wagner(paper_run):
    for t in (0.3, 0.6, 0.9):
        cl, cw = lift_at(paper_run, t), 2 * np.pi * ALPHA * wagner(t)
        deficit = 1.0 - cl / cw
        print(f"t = {t}: c_L = {cl:.4f}, Wagner {cw:.4f}, {100 * deficit:.1f} % below")
        assert 0.0 < deficit < 0.15


@pytest.mark.slow
def test_box_twice_as_large_agrees(paper_run, cache_dir):
    big = impulsive_lift(SolverParams(xlim=(-2.5, 3.0), ylim=(-1.0, 1.0)), 0.8, cache_dir)
    t = big[:, 0]
    sel = (t >= 0.05) & (t <= 0.8 + 1e-9)
    ref = np.interp(t[sel], paper_run[:, 0], paper_run[:, 1])
    rel = np.max(np.abs(big[sel, 1] - ref) / np.abs(big[sel, 1]))
    print(f"box 2×: max relative difference of c_L for t ≤ 0.8: {100 * rel:.2f} %")
    assert rel < 0.02


@pytest.mark.slow
def test_grid_refinement_changes_lift_little(paper_run, cache_dir):
    fine = impulsive_lift(SolverParams(dx=0.0075, dt=0.003, if_taps=15), 0.6, cache_dir)
    a, b = lift_at(paper_run, 0.6), lift_at(fine, 0.6)
    print(f"Δx/2: c_L(0.6) = {b:.4f} vs {a:.4f}: {100 * abs(b - a) / abs(a):.2f} %")
    assert abs(b - a) < 0.05 * abs(a)


@pytest.mark.slow
def test_body_frame_matches_plate_moving_through_fixed_grid(cache_dir):
    params = SolverParams()
    n = round(0.3 / params.dt)
    solver = PlateSolver(params, cache_dir=cache_dir)
    _, outs = solver.run(solver.initial_state(), n, alpha_ddot=1.0)
    body = np.array([(o.t, o.c_L, o.c_D, o.c_M) for o in outs])
    ref = InertialPlate(params, alpha_ddot=1.0).run(n)
    assert np.allclose(body[:, 0], ref[:, 0])
    late = body[:, 0] >= 0.05
    for col, name in ((1, "c_L"), (3, "c_M")):
        err = np.max(np.abs(body[late, col] - ref[late, col])) / np.max(np.abs(ref[late, col]))
        print(
            f"ramp α̈ = 1: max |{name} body − {name} fixed grid| / max|{name}| = {100 * err:.2f} %"
        )
        assert err < 0.03


def no_control_episode(solver, pulses) -> float:
    """Σ|c_L| over 100 agent steps (c_L after every 5th solver step) from the steady state."""
    state = solver.steady_state()
    lifts = []
    for _ in range(100):
        for _ in range(5):
            state, out = solver.step(state, 0.0, pulses)
        lifts.append(out.c_L)
    return float(np.sum(np.abs(lifts)))


@pytest.mark.slow
def test_representative_episode_matches_the_paper_table(paper_solver):
    pulses = [
        PulseParams(-1.0, -0.125, 0.07, 0.07, t0, 0.02, 1.0, 3 * 0.125 / 0.35) for t0 in (0.5, 1.25)
    ]
    total = no_control_episode(paper_solver, pulses)
    norm, ret = 0.03 * total, 100.0 - total / 0.2
    print(f"representative episode, no control: ‖c_L‖₁ = {norm:.4f}, return = {ret:.2f}")
    assert abs(norm - 0.247) < 0.005  # paper 0.247, independent implementation 0.2476
    assert abs(ret - 58.8) < 1.0


@pytest.mark.slow
def test_extreme_episode_runs_and_is_near_the_paper(paper_solver):
    # three σ = 0.04 dipoles: their local CFL passes the linear limit briefly (≈ 1.45×)
    pulses = [
        PulseParams(-1.0, y0, 0.04, 0.04, t0, 0.02, 2.0, ay)
        for t0, y0, ay in ((0.5, -0.25, 3.0), (0.8, 0.25, -3.0), (1.1, -0.25, 3.0))
    ]
    total = no_control_episode(paper_solver, pulses)
    norm, ret = 0.03 * total, 100.0 - total / 0.2
    print(f"extreme episode, no control: ‖c_L‖₁ = {norm:.4f}, return = {ret:.2f}")
    # paper 1.063 / −77.2; independent implementation 1.247 / −107.8 (resolution-sensitive)
    assert abs(norm - 1.063) < 0.3 * 1.063


@pytest.mark.slow
def test_steady_lift_at_ten_degrees(cache_dir):
    params = SolverParams()
    solver = PlateSolver(params, cache_dir=cache_dir)
    _, outs = solver.run(solver.initial_state(alpha=ALPHA), round(10.0 / params.dt))
    cl = np.array([o.c_L for o in outs[-round(1.0 / params.dt) :]])
    print(f"α = 10°, t ∈ [9, 10]: mean c_L = {cl.mean():.4f} (range {np.ptp(cl):.1e})")
    assert abs(cl.mean() - 0.72) < 0.02  # design notes: ≈ 0.72 in the paper box
    assert np.ptp(cl) < 0.01  # steady


@pytest.mark.slow
@pytest.mark.parametrize(
    ("gain", "paper_return", "paper_norm"),
    [(0.25, 70.6, 0.144), (0.5, 76.5, 0.082), (0.75, 73.8, 0.062), (1.0, 63.1, 0.057)],
)
def test_representative_episode_with_proportional_control(
    paper_solver, gain, paper_return, paper_norm
):
    # the Table's P-control columns: α̈/α̈_max = −K_p c_L/0.2 with the lift of the last
    # completed solver step (one-step delay), reward 1 − |c_L|/0.2 − 2|Δα̈|/α̈_max
    pulses = [
        PulseParams(-1.0, -0.125, 0.07, 0.07, t0, 0.02, 1.0, 3 * 0.125 / 0.35) for t0 in (0.5, 1.25)
    ]
    state = paper_solver.steady_state()
    lift, prev, ret, lifts = 0.0, 0.0, 0.0, []
    for _ in range(100):
        add = 10.0 * float(np.clip(-gain * lift / 0.2, -1.0, 1.0))
        for _ in range(5):
            state, out = paper_solver.step(state, add, pulses)
        lift = out.c_L
        lifts.append(lift)
        ret += 1.0 - abs(lift) / 0.2 - 2.0 * abs(add - prev) / 10.0
        prev = add
        assert abs(state.alpha_dot) < 1.8
    norm = 0.03 * np.sum(np.abs(lifts))
    print(f"P-control K_p = {gain}: return {ret:.2f} (paper {paper_return}), ‖c_L‖₁ {norm:.4f}")
    assert abs(ret - paper_return) < 1.5
    assert abs(norm - paper_norm) < 0.2 * paper_norm


def theodorsen_lift(k: float, amplitude: float) -> complex:
    """Complex c_L amplitude for α = amplitude·e^{iωt} about the midchord (k = ωc/2U):
    c_L = (π/2)α̇ + 2πC(k)(α + α̇/4)."""
    from scipy.special import hankel2

    c = hankel2(1, k) / (hankel2(1, k) + 1j * hankel2(0, k))
    w = 2.0 * k
    return (np.pi / 2) * 1j * w * amplitude + 2 * np.pi * c * (amplitude + 1j * w * amplitude / 4)


def pitching_response(solver: PlateSolver, k: float, amplitude: float, periods: int = 3):
    """(amplitude, phase in degrees) of c_L over the last period of α = A sin(ωt)."""
    w, h = 2.0 * k, solver.params.dt
    steady = solver.steady_state()
    state = FlowState(0.0, 0.0, amplitude * w, steady.omega, steady.psi)
    ts, cl = [], []
    for _ in range(round(periods * 2 * np.pi / w / h)):
        mid = state.t + 0.5 * h  # piecewise-constant α̈ sampled at the step midpoint
        state, out = solver.step(state, -amplitude * w * w * np.sin(w * mid))
        ts.append(out.t)
        cl.append(out.c_L)
    ts, cl = np.array(ts), np.array(cl)
    last = ts > ts[-1] - 2 * np.pi / w
    basis = np.column_stack([np.sin(w * ts[last]), np.cos(w * ts[last]), np.ones(last.sum())])
    a, b, _ = np.linalg.lstsq(basis, cl[last], rcond=None)[0]
    return float(np.hypot(a, b)), float(np.degrees(np.arctan2(b, a)))


@pytest.mark.slow
def test_small_amplitude_pitching_follows_theodorsen_trend(paper_solver):
    # design notes: Theodorsen's shape and phase with a viscous amplitude reduction at
    # Re = 200 — a trend check, not a tight tolerance
    amp = np.radians(2.0)
    ratios, lags = [], []
    for k in (0.5, 1.0):
        sim_amp, sim_phase = pitching_response(paper_solver, k, amp)
        th = theodorsen_lift(k, amp)
        ratios.append(sim_amp / abs(th))
        lags.append(np.degrees(np.angle(th)) - sim_phase)
        print(
            f"pitching k = {k}: |c_L| {sim_amp:.4f} vs Theodorsen {abs(th):.4f} "
            f"(ratio {ratios[-1]:.3f}), phase {sim_phase:.1f}° vs {np.degrees(np.angle(th)):.1f}°"
        )
    assert 0.5 < ratios[1] < ratios[0] < 1.0
    assert all(0.0 < lag < 20.0 for lag in lags)
