"""Order of accuracy of the IF-HERK integrator on a smooth constrained case (item 3)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from sweep.flow import PlateSolver, SolverParams
from sweep.flow.ifherk import amplification, stability_limit


def final_state(params: SolverParams, dt: float, start, t_span: float, alpha_ddot: float):
    solver = PlateSolver(replace(params, dt=dt), cache=False)
    state = start
    n = round(t_span / dt)
    for _ in range(n):
        state, out = solver.step(state, alpha_ddot)
    return state, out


def test_second_order_in_time(small_solver, small_params):
    # smooth start: an impulsive start at 5° developed for 0.36 convective times
    start, _ = small_solver.run(small_solver.initial_state(alpha=np.radians(5.0)), 30)
    t_span, add = 0.096, 2.0  # pitching up: time-dependent constraint and frame velocity
    dts = [0.012, 0.006, 0.003, 0.0015]
    runs = [final_state(small_params, dt, start, t_span, add) for dt in dts]
    omegas = [s.omega for s, _ in runs]
    lifts = [o.c_L for _, o in runs]
    e = [np.linalg.norm(omegas[k] - omegas[k + 1]) for k in range(3)]
    ratios = [e[0] / e[1], e[1] / e[2]]
    assert min(ratios) > 3.5, ratios  # order ≥ 2: ratio 4 when Δt halves
    # the multiplier (hence c_L) of a half-explicit scheme converges at a lower order
    el = [abs(lifts[k] - lifts[k + 1]) for k in range(3)]
    assert el[0] / el[1] > 1.8 and el[1] / el[2] > 1.8, el
    print("omega ratios", ratios, "lift ratios", el[0] / el[1], el[1] / el[2])


def test_inviscid_stability_limit_is_that_of_rk3():
    # stability polynomial 1 + z + z²/2 + z³/6: |R(iy)| ≤ 1 exactly for |y| ≤ √3
    assert abs(stability_limit(0.0) - np.sqrt(3.0)) < 1e-6
    y = np.linspace(0.0, 3.0, 301)
    r = np.abs(amplification(1j * y, np.zeros_like(y)))
    assert np.all(r[y <= np.sqrt(3.0) - 1e-9] <= 1.0 + 1e-12)
    assert np.all(r[y >= np.sqrt(3.0) + 1e-3] > 1.0)


def test_viscous_factor_raises_the_limit_on_the_paper_grid():
    b = (1.0 / 200.0) * 0.006 / 0.015**2
    limit = stability_limit(b)
    assert 2.0 < limit < 2.2
    # a pure diffusion mode decays exactly like exp(hλ_d)
    zd = np.array([-0.3, -1.0])
    assert np.allclose(amplification(np.zeros(2, complex), zd), np.exp(zd), rtol=1e-14)
