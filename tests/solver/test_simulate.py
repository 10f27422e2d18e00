"""One operating point against closed forms (MODEL.md §4) and the paper's backward whirl."""

import math

import numpy as np
import pytest

from rotorrub import ParameterError, RotorParameters, SimulationSettings, simulate
from rotorrub.solver.simulate import sample_times


def synchronous_amplitude(speed, e, m=0.9285, Jp=0.143, zeta=0.01):
    """|Z| = m e Ω² / |1 − (1 − Jp)Ω² + 2iζΩ| (MODEL.md §4)."""
    return m * e * speed**2 / abs(1 - (1 - Jp) * speed**2 + 2j * zeta * speed)


def test_synchronous_no_contact_amplitude_closed_form():
    res = simulate(speed=3.0, e=0.494, mu=0.1)
    assert res.ok
    assert synchronous_amplitude(3.0, 0.494) == pytest.approx(0.6149, abs=1e-4)
    np.testing.assert_allclose(res.r, synchronous_amplitude(3.0, 0.494), atol=1e-4)
    assert res.contact_fraction == 0.0
    # the start-up transient decays like e^{Re(s) τ}, Re(s) ≈ −ζ·O(1): after 800 periods
    # it is a few 1e-6, well inside the 1e-4 of the claim
    assert np.ptp(res.r) < 2e-5


@pytest.mark.parametrize("speed", [0.5, 2.0, 5.0])
def test_free_vibration_matches_the_complex_closed_form(speed):
    """e = 0, no contact: Z = c1 e^{s1 τ} + c2 e^{s2 τ}, s² + (2ζ − i Jp Ω) s + 1 = 0."""
    params = RotorParameters(speed=speed, e=0.0, mu=0.1, zeta=0.02)
    x0 = (0.3, 0.2, 0.1, -0.2)
    res = simulate(params, SimulationSettings(periods=30, keep=30, samples_per_period=16, x0=x0))
    a = 2 * params.zeta - 1j * params.Jp * speed
    root = np.sqrt(a * a - 4)
    s1, s2 = (-a + root) / 2, (-a - root) / 2
    z0, v0 = complex(x0[1], -x0[0]), complex(x0[3], -x0[2])
    c1 = (v0 - s2 * z0) / (s1 - s2)
    c2 = z0 - c1
    z = c1 * np.exp(s1 * res.t) + c2 * np.exp(s2 * res.t)
    assert np.max(np.abs(z)) < 1.0  # never touches the stator
    np.testing.assert_allclose(res.y[:, 1], z.real, atol=2e-8)
    np.testing.assert_allclose(res.y[:, 0], -z.imag, atol=2e-8)
    # decay rates: both modes decay with Re(s) < 0, and |Z| follows the slower one
    assert s1.real < 0 and s2.real < 0


def test_poincare_points_lie_exactly_on_section_times():
    res = simulate(speed=6.9, e=0.353, periods=50, keep=10, samples_per_period=64)
    period = 2 * math.pi / 6.9
    expected = np.arange(41, 51) * period
    assert np.array_equal(res.poincare_t, expected)
    assert len(res.poincare) == 10
    assert np.array_equal(res.poincare, res.y[63::64])


def test_speed_ramp_samples_sit_at_equal_spin_angles():
    params = RotorParameters(speed=2.0, speed_rate=0.01)
    t = sample_times(params, 1, 100, 8)
    theta = params.speed * t + 0.5 * params.speed_rate * t**2
    np.testing.assert_allclose(theta, 2 * np.pi * np.arange(1, 101) / 8, rtol=1e-14)
    with pytest.raises(ParameterError) as info:
        simulate(speed=1.0, speed_rate=-0.01, periods=100, keep=10)
    assert info.value.field == "speed_rate"


def test_backward_whirl_of_the_paper_at_6_9():
    """ê = 0.353, μ = 0.1, Ω = 6.9 from rest: full annular rub, r ≈ 5.8–6.7 (paper Fig. 6c)."""
    res = simulate(speed=6.9, e=0.353, mu=0.1)
    assert res.ok
    assert res.r_min > 5.7 and res.r_max < 6.8
    assert res.contact_fraction == 1.0
    # whirl against the spin: mean angular momentum of the centre is negative
    x, y, u, w = res.y.T
    assert np.mean(x * w - y * u) < 0


def test_no_contact_at_3_0_for_the_five_eccentricities():
    for e in (0.2, 0.283, 0.353, 0.424, 0.494):
        res = simulate(speed=3.0, e=e, mu=0.1, keep=50)
        assert res.ok and res.r_max < 1.0
        assert res.r_max == pytest.approx(synchronous_amplitude(3.0, e), abs=1e-4)


def test_failed_run_reports_reason_not_garbage():
    res = simulate(speed=6.9, e=0.353, max_steps=100)
    assert res.status.startswith("failed: step budget")
    d = res.to_dict()
    assert d["status"] == res.status and d["poincare"] == [] and d["r_max"] is None
