"""Run-up / coast-down against the closed forms: slow ramps follow the steady curve, fast ones lag it."""

import math

import numpy as np
import pytest

from rotorrub.model.parameters import ParameterError, RotorParameters, SimulationSettings
from rotorrub.solver.simulate import run_point
from rotorrub.transients.runup import (
    ramp,
    revolution_summary,
    runup_coastdown,
    synchronous_amplitude,
    synchronous_state,
)
from rotorrub.transients.spectrogram import spectrogram
from rotorrub.vocabulary import Motion

ROTOR = RotorParameters(speed=2.5, e=0.353, mu=0.1)
SMALL = RotorParameters(speed=0.5, e=0.01, mu=0.1)  # small unbalance: no contact even at resonance


def _steady_peak(params, lo, hi):
    w = np.linspace(lo, hi, 200001)
    a = synchronous_amplitude(params, w)
    k = int(np.argmax(a))
    return w[k], a[k]


def test_a_slow_ramp_converges_to_the_steady_response_away_from_contact():
    """Above resonance, without contact: the per-revolution r_max tends to |Z| of MODEL.md §4, error ∝ rate."""
    errors = []
    for rate in (1e-2, 1e-3):
        up = ramp(ROTOR, 2.5, 3.5, rate, lead_in=0, x0=synchronous_state(ROTOR))
        assert up.ok and np.all(up.motion == Motion.NO_CONTACT)
        errors.append(float(np.max(np.abs(up.r_max - synchronous_amplitude(ROTOR, up.speed)))))
    assert errors[1] < 2e-4
    assert errors[0] / errors[1] > 5  # first order in the rate


def test_a_faster_passage_through_resonance_peaks_later_and_lower():
    w_peak, a_peak = _steady_peak(SMALL, 0.5, 1.8)
    assert w_peak == pytest.approx(1 / math.sqrt(1 - SMALL.Jp), rel=2e-3)  # MODEL.md §4
    peaks = []
    for rate in (1e-3, 5e-3):
        up = ramp(SMALL, 0.5, 1.8, rate, lead_in=0, x0=synchronous_state(SMALL))
        assert up.ok and np.all(up.r_max < 1.0)
        k = int(np.argmax(up.r_max))
        peaks.append((up.speed[k], up.r_max[k]))
    (w1, a1), (w2, a2) = peaks
    assert w_peak < w1 < w2
    assert a_peak > a1 > a2


def test_a_coast_down_through_resonance_peaks_earlier_and_lower():
    w_peak, a_peak = _steady_peak(SMALL, 0.5, 1.8)
    start = SMALL.replace(speed=1.8)
    down = ramp(start, 1.8, 0.5, 2e-3, lead_in=0, x0=synchronous_state(start))
    assert down.rate < 0 and down.direction == "coast-down"
    assert np.all(np.diff(down.speed) < 0)
    k = int(np.argmax(down.r_max))
    assert down.speed[k] < w_peak and down.r_max[k] < a_peak


def test_revolutions_follow_the_speed_law():
    up = ramp(ROTOR, 2.5, 3.0, 1e-2, lead_in=10)
    n = math.floor((3.0**2 - 2.5**2) / (2 * 1e-2) / (2 * math.pi))
    assert up.speed.size == n
    spp = up.settings.samples_per_period
    mid = 0.5 * (up.t[np.arange(n) * spp - 1].clip(0) + up.t[np.arange(1, n + 1) * spp - 1])
    mid[0] = 0.5 * (up.t[0] + up.t[spp - 1])
    np.testing.assert_allclose(up.speed, 2.5 + 1e-2 * mid, rtol=1e-12)
    # θ(τ) at each revolution's end is 2πk exactly: Ω̂₀τ + Ω̇τ²/2
    t_end = up.t[np.arange(1, n + 1) * spp - 1]
    np.testing.assert_allclose(2.5 * t_end + 0.5e-2 * t_end**2, 2 * np.pi * np.arange(1, n + 1), rtol=1e-12)


def test_the_motion_per_revolution_follows_the_contact_pattern():
    """On the steady bouncing attractor: a revolution is in contact iff its r_max exceeds 1."""
    p = RotorParameters(speed=3.39, e=0.353, mu=0.1)
    s = SimulationSettings(periods=1000, keep=100)
    res = run_point(p, s, (0.0, 1.5, 0.0, 0.0))
    speed, r_max, r_min, motion = revolution_summary(p, s, res.t, res.y)
    assert np.all(speed == 3.39)
    assert set(np.unique(motion)) <= {Motion.NO_CONTACT, Motion.BOUNCING}
    np.testing.assert_array_equal(motion == Motion.BOUNCING, r_max > 1.0)
    assert np.any(motion == Motion.BOUNCING)


def test_the_spectrogram_follows_the_unbalance_line():
    up = ramp(ROTOR, 2.5, 4.0, 1e-2, lead_in=0, x0=synchronous_state(ROTOR))
    sg = spectrogram(up, window=16)
    resolution = sg.speed / 16  # 2π / (16 revolutions · 2π/Ω̂)
    assert np.all(np.abs(sg.peak_frequency() - sg.speed) < resolution)
    assert np.all(sg.peak_frequency() > 0)  # synchronous whirl is forward
    j = sg.amplitude.shape[0] // 2
    k = int(np.argmax(sg.amplitude[j]))
    assert sg.amplitude[j, k] == pytest.approx(synchronous_amplitude(ROTOR, sg.speed[j]), rel=0.02)


@pytest.mark.parametrize("args, field", [((2.5, 3.0, 0.0), "rate"), ((2.5, 3.0, -1.0), "rate"),
                                         ((2.5, 2.5, 1e-2), "to"), ((-1.0, 3.0, 1e-2), "from"),
                                         ((2.5, 2.6, 10.0), "rate")])
def test_bad_ramps_name_the_field(args, field):
    with pytest.raises(ParameterError) as err:
        ramp(ROTOR, *args)
    assert err.value.field == field


def test_the_coast_down_continues_the_run_up():
    up, down = ramp_pair = runup_coastdown(ROTOR, 2.5, 3.0, 2e-2, lead_in=0, x0=synchronous_state(ROTOR))
    assert up.rate > 0 > down.rate
    assert down.speed_from == pytest.approx(up.instantaneous_speed(up.t[-1]))
    assert abs(down.speed_from - 3.0) < 2e-2 * 2 * np.pi / 2.9
    # away from contact there is no hysteresis: both traces follow the closed form within the ramp lag
    for r in ramp_pair:
        assert np.max(np.abs(r.r_max - synchronous_amplitude(ROTOR, r.speed))) < 5e-3


def test_hysteresis_the_same_speeds_two_histories_two_motions():
    """ê = 0.353, μ = 0.1: run up from the synchronous state, no contact; coast down from a rub, backward whirl."""
    p = RotorParameters(speed=3.0, e=0.353, mu=0.1)
    up = ramp(p, 3.0, 5.0, 1e-2, lead_in=0, x0=synchronous_state(p))
    down = ramp(p, 5.0, 3.0, 1e-2, lead_in=300, x0=(2.0, 0.0, 0.0, 0.0))
    assert np.all(up.motion == Motion.NO_CONTACT) and np.all(up.r_max < 1.0)
    assert np.all(down.motion == Motion.FULL_RUB_BACKWARD) and np.all(down.r_min > 1.0)
    assert up.speed.size == down.speed.size
