"""Physics of the classical model: Jones' step response, steady lift, added mass, Neumark."""

import numpy as np
import pytest
from scipy.integrate import quad

from sweep.aero.wagner import (
    I_ADOT,
    I_AEFF,
    I_ALPHA,
    I_HDOT,
    I_W1,
    I_W2,
    JONES_A,
    JONES_B,
    JONES_C,
    JONES_C_PAPER,
    JONES_D,
    WagnerModel,
    WagnerParams,
    jones_step_response,
    pressure_basis,
    zoh,
)


def test_realization_matches_paper_coefficients():
    np.testing.assert_allclose(JONES_A, [[-0.691, -0.0546], [1, 0]], atol=1e-15)
    # The paper's Ĉ₁ = 0.2161 comes from Jones' rounded 0.2808 (×2); exact: 0.216015.
    np.testing.assert_allclose(JONES_C, JONES_C_PAPER, atol=1e-4)
    assert JONES_D == 0.5


def test_wake_step_response_is_jones_phi():
    """c_L,cir response to a unit step of c_L,qs equals Φ(t) at the sample instants."""
    phi, gam = zoh(JONES_A, JONES_B[:, None], 0.1)
    x = np.zeros(2)
    errs = []
    for k in range(1001):
        errs.append(JONES_C @ x + JONES_D - jones_step_response(k * 0.1))
        x = phi @ x + gam[:, 0]
    assert np.max(np.abs(errs)) < 1e-6


def test_full_model_step_of_alpha_eff_gives_wagner_lift():
    """A step in α (held, no motion afterwards) gives c_L = 2πα Φ(t) with both wake options."""
    for wake_input in ("zoh", "held"):
        m = WagnerModel(WagnerParams(wake_input=wake_input))
        x = np.zeros((1, 6))
        x[0, I_AEFF] = x[0, I_ALPHA] = 0.01
        u = np.zeros((1, 2))
        for k in range(300):
            cl = m.lift(x, u)[0]
            assert cl == pytest.approx(2 * np.pi * 0.01 * jones_step_response(0.1 * k), abs=1e-9)
            x = m.step(x, u)


def test_constant_alpha_gives_steady_2pi_alpha():
    m = WagnerModel()
    for alpha in (-0.05, 0.02, 0.1):
        x = m.initial_state(3, alpha)
        u = np.zeros((3, 2))
        np.testing.assert_allclose(m.lift(x, u), 2 * np.pi * alpha, rtol=1e-12)
        for _ in range(50):
            x = m.step(x, u)
        np.testing.assert_allclose(m.lift(x, u), 2 * np.pi * alpha, rtol=1e-10)


def test_added_mass_lift():
    """c_L,am = −(π/2)(ḧ − α̇): the part of c_L not carried by the circulation."""
    m = WagnerModel()
    rng = np.random.default_rng(0)
    x = rng.normal(size=(20, 6))
    u = rng.normal(size=(20, 2))
    am = m.lift_added_mass(x, u)
    np.testing.assert_allclose(am, -np.pi / 2 * (u[:, 0] - x[:, I_ADOT]), rtol=1e-14)
    np.testing.assert_allclose(m.lift(x, u), am + m.lift_circulatory(x), rtol=1e-12, atol=1e-14)


def test_exact_discretization_matches_continuous_solution():
    """ZOH: the discrete step equals integrating ẋ = Ax + Bu with u held (fine RK4)."""
    m = WagnerModel()
    rng = np.random.default_rng(1)
    x0, u = rng.normal(size=6), rng.normal(size=2)
    n = 2000
    h = 0.1 / n
    x = x0.copy()
    f = lambda y: m.a @ y + m.b @ u  # noqa: E731
    for _ in range(n):
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    np.testing.assert_allclose(m.step(x0[None], u[None])[0], x, rtol=1e-10, atol=1e-12)
    # α and ḣ integrate α̇ and ḧ.
    assert x[I_HDOT] == pytest.approx(x0[I_HDOT] + 0.1 * u[0], rel=1e-12)


@pytest.mark.parametrize("factor", ["paper", "authors_code"])
def test_neumark_pressures_integrate_to_the_lift_parts(factor):
    m = WagnerModel(WagnerParams(pressure_factor=factor))
    rng = np.random.default_rng(2)
    x, u = rng.normal(size=(1, 6)), rng.normal(size=(1, 2))
    am_rate = u[:, 0] - x[:, I_ADOT]
    cl_cir = m.lift_circulatory(x)

    def dp(xh, part):
        am, cir = pressure_basis(np.array([xh]), factor)
        if part == "am":
            return -2.0 * am_rate[0] * am[0]
        return (cl_cir[0] / np.pi) * cir[0]

    l_am = quad(dp, -0.5, 0.5, args=("am",), epsabs=1e-12)[0]
    l_cir = quad(dp, -0.5, 0.5, args=("cir",), epsabs=1e-12, limit=200)[0]
    assert l_am == pytest.approx(m.lift_added_mass(x, u)[0] / 2, abs=1e-6)
    assert l_cir == pytest.approx(cl_cir[0] / 2, abs=1e-6)


def test_two_sensors_determine_both_pressure_parts():
    """Δp at two distinct points is an invertible linear map of (L_am, L_cir)."""
    m = WagnerModel()
    rng = np.random.default_rng(3)
    x, u = rng.normal(size=(5, 6)), rng.normal(size=(5, 2))
    sensors = np.array([0.0, 0.25])
    p = m.pressure(x, u, sensors)
    am, cir = pressure_basis(sensors)
    # Δp = L_am (8/π) am(x̂) + L_cir (2/π) cir(x̂); solve the 2×2 system back.
    basis = np.stack([8 / np.pi * am, 2 / np.pi * cir], axis=1)
    parts = np.linalg.solve(basis, p.T).T
    np.testing.assert_allclose(parts[:, 0], m.lift_added_mass(x, u) / 2, rtol=1e-10)
    np.testing.assert_allclose(parts[:, 1], m.lift_circulatory(x) / 2, rtol=1e-10)
    assert np.linalg.cond(basis) < 20  # well conditioned: the two parts are separable


def test_a_sensor_at_a_quarter_chord_reads_only_the_lift():
    """At 25 % chord (x̂ = −¼) the two pressure shapes, each normalised by its integral, are
    equal, so Δp there is a fixed multiple of the lift, which every observation set already
    holds; at 75 % (or 50 %) the mix differs from the lift's, and one sensor with the lift
    determines both parts (docs/results.md, "Sensor placement")."""
    m = WagnerModel()
    rng = np.random.default_rng(5)
    x, u = rng.normal(size=(20, 6)), rng.normal(size=(20, 2))
    p = m.pressure(x, u, np.array([-0.25, 0.0, 0.25]))
    lift = m.lift_added_mass(x, u) + m.lift_circulatory(x)
    quarter = p[:, 0] / lift
    np.testing.assert_allclose(quarter, quarter[0], rtol=1e-9)
    for k in (1, 2):  # not proportional: both parts follow from it and the lift
        other = p[:, k] / lift
        assert np.std(other) > 0.1 * np.abs(np.mean(other))
        parts = np.linalg.lstsq(
            np.stack([m.lift_added_mass(x, u), m.lift_circulatory(x)], axis=1), p[:, k], rcond=None
        )[0]
        assert abs(parts[0] - parts[1]) > 0.2 * abs(parts).max()  # weights differ: independent


def test_sensors_off_the_plate_are_rejected():
    with pytest.raises(ValueError, match="inside the plate"):
        pressure_basis(np.array([0.0, 0.5]))


def test_bad_model_options_name_the_allowed_ones():
    with pytest.raises(ValueError, match="'zoh', 'held'"):
        WagnerParams(wake_input="euler")


@pytest.mark.parametrize("wake_input", ["zoh", "held"])
def test_authors_code_wake_c_shifts_the_lift_by_the_rounding_of_c1(wake_input):
    """Ĉ₁ = 0.2161 (authors' code) vs the exact 0.216015: on one trajectory the lifts differ
    by exactly ΔĈ₁·x̂₁ (the states do not depend on Ĉ), and only the exact Ĉ reproduces
    Jones' step response Φ(t) to 1e−6 (the rounded one misses it by ≈ 1e−4)."""
    exact = WagnerModel(WagnerParams(wake_input=wake_input, wake_c="exact"))
    code = WagnerModel(WagnerParams(wake_input=wake_input, wake_c="authors_code"))
    np.testing.assert_array_equal(exact.ad, code.ad)
    assert code.c[I_W1] == 0.2161 and code.c[I_W2] == 0.0273
    assert exact.c[I_W1] == pytest.approx(0.216015, abs=1e-12)
    rng = np.random.default_rng(3)
    x = np.zeros((2, 6))
    step_err = {"exact": 0.0, "code": 0.0}
    for _ in range(400):
        u = np.c_[rng.uniform(-0.01, 0.01, 2), rng.uniform(-0.1, 0.1, 2)]
        diff = code.lift(x, u) - exact.lift(x, u)
        np.testing.assert_allclose(diff, (0.2161 - JONES_C[0]) * x[:, I_W1], rtol=1e-9, atol=1e-16)
        np.testing.assert_allclose(
            code.lift_circulatory(x) - exact.lift_circulatory(x), diff, rtol=1e-9, atol=1e-16
        )
        x = exact.step(x, u)
    phi, gam = zoh(JONES_A, JONES_B[:, None], 0.1)
    w = np.zeros(2)
    for k in range(1001):
        target = jones_step_response(k * 0.1)
        step_err["exact"] = max(step_err["exact"], abs(JONES_C @ w + JONES_D - target))
        step_err["code"] = max(step_err["code"], abs(JONES_C_PAPER @ w + JONES_D - target))
        w = phi @ w + gam[:, 0]
    assert step_err["exact"] < 1e-6 < 5e-5 < step_err["code"] < 5e-4


def test_fidelity_picks_the_wake_c():
    """fidelity=authors_code: the env's model uses Ĉ = [0.2161, 0.0273]; paper: the exact Ĉ."""
    from sweep.envs.wagner import WagnerEnvParams, WagnerPOMDP

    code = WagnerPOMDP(WagnerEnvParams(fidelity="authors_code")).model
    paper = WagnerPOMDP(WagnerEnvParams(fidelity="paper")).model
    np.testing.assert_array_equal(code.c[I_W1 : I_W2 + 1], [0.2161, 0.0273])
    np.testing.assert_array_equal(paper.c[I_W1 : I_W2 + 1], JONES_C)
    assert JONES_C[0] != 0.2161
