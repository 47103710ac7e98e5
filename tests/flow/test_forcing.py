"""Pulsed point forcing (acceptance item 7)."""

from __future__ import annotations

import numpy as np
import pytest

from sweep.flow import Grid, PulseForcing, PulseParams

GRID = Grid.from_box((-1.25, 1.5), (-0.5, 0.5), 0.015)
DT = 0.006


def rep_pulse(normalisation="authors_code", **kw) -> PulseParams:
    base = dict(x0=-1.0, y0=-0.125, sigma_x=0.07, sigma_y=0.07, t0=0.5, sigma_t=0.02)
    base.update(amp_x=1.0, amp_y=3 * 0.125 / 0.35, normalisation=normalisation)
    if normalisation == "paper_text":
        base.update(x0=-0.5, sigma_t=0.2, amp_x=1.5)
    base.update(kw)
    return PulseParams(**base)


def wind_tunnel_impulse(forcing: PulseForcing, pulse: PulseParams, alpha: float):
    """Σ_t Σ_edges f Δx² Δt, body components rotated back to wind-tunnel axes."""
    total = np.zeros(2)
    ca, sa = np.cos(alpha), np.sin(alpha)
    for t in np.arange(0.0, 2.0 * pulse.t0 + 1e-9, DT):
        forces = forcing.edge_forces([pulse], t, alpha)
        if forces is None:
            continue
        fxh = forces[0].sum() * GRID.dx**2 * DT
        fyh = forces[1].sum() * GRID.dx**2 * DT
        total += (fxh * ca + fyh * sa, -fxh * sa + fyh * ca)
    return total


@pytest.mark.parametrize("normalisation", ["authors_code", "paper_text"])
@pytest.mark.parametrize("alpha_deg", [0.0, 10.0])
def test_total_impulse_matches_analytic(normalisation, alpha_deg):
    pulse = rep_pulse(normalisation)
    got = wind_tunnel_impulse(PulseForcing(GRID), pulse, np.radians(alpha_deg))
    want = np.array(pulse.impulse())
    assert np.allclose(got, want, rtol=0.01, atol=0.0)


def test_authors_code_impulse_is_sigma_t_sqrt_pi_times_amplitude():
    p = rep_pulse()
    assert np.allclose(p.impulse(), (0.02 * np.sqrt(np.pi), 0.02 * np.sqrt(np.pi) * p.amp_y))


def test_net_circulation_is_zero():
    forcing = PulseForcing(GRID)
    out = np.zeros(GRID.shape)
    # a pulse right at the box edge, where a truncated force would leak circulation
    assert forcing.vorticity_source([rep_pulse(x0=-1.24)], 0.5, 0.3, out)
    assert np.abs(out).max() > 1.0
    assert abs(out.sum()) < 1e-12 * np.abs(out).sum()
    assert np.all(out[0] == 0) and np.all(out[:, -1] == 0)


def test_pulse_on_the_axis_gives_symmetric_forcing_at_zero_incidence():
    forcing = PulseForcing(GRID)
    out = np.zeros(GRID.shape)
    forcing.vorticity_source([rep_pulse(y0=0.0, amp_y=0.0)], 0.5, 0.0, out)
    # f = (f_x, 0) even in ŷ → its curl is odd in ŷ (the grid is symmetric about ŷ = 0)
    assert np.abs(out).max() > 1.0
    assert np.max(np.abs(out + out[:, ::-1])) < 1e-12 * np.abs(out).max()


def test_forcing_follows_the_plate_rotation():
    # a pulse on the chord line, pushing along the chord: in body axes it must look the
    # same at every α as the α = 0 pulse at the same body position
    forcing = PulseForcing(GRID)
    ref = np.zeros(GRID.shape)
    forcing.vorticity_source([rep_pulse(x0=-0.8, y0=0.0, amp_x=1.0, amp_y=0.3)], 0.5, 0.0, ref)
    a = np.radians(20.0)
    rot = rep_pulse(
        x0=-0.8 * np.cos(a),
        y0=0.8 * np.sin(a),
        amp_x=1.0 * np.cos(a) + 0.3 * np.sin(a),
        amp_y=-1.0 * np.sin(a) + 0.3 * np.cos(a),
    )
    got = np.zeros(GRID.shape)
    forcing.vorticity_source([rot], 0.5, a, got)
    assert np.max(np.abs(got - ref)) < 1e-10 * np.abs(ref).max()


def test_inactive_pulse_is_skipped():
    p = rep_pulse()
    assert p.active(p.t0 + 3.9 * p.sigma_t) and not p.active(p.t0 + 4.1 * p.sigma_t)
    assert PulseForcing(GRID).edge_forces([p], p.t0 + 0.1, 0.0) is None


def test_bad_normalisation_is_rejected():
    with pytest.raises(ValueError, match="normalisation"):
        rep_pulse(normalisation="older_library")
