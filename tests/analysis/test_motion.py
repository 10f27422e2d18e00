"""Motion and periodicity classification (rotorrub.analysis.motion): synthetic windows and the paper's Fig. 6 points."""

import numpy as np
import pytest

from rotorrub import RotorParameters, SimulationSettings, simulate
from rotorrub.analysis.campbell import natural_frequencies
from rotorrub.analysis.motion import classify_motion, classify_periodicity, periodicity_details, slip_speed
from rotorrub.solver.simulate import Response, sample_times
from rotorrub.analysis.spectrum import find_peaks, full_spectrum

SPEED = 6.9
KEEP, SPP = 40, 64


def _response(z_of_t, speed=SPEED, keep=KEEP, spp=SPP, mu=0.1, poincare=None):
    """A Response whose disc centre follows ``Z(τ) = φy − iφx`` (velocities by differentiation)."""
    params = RotorParameters(speed=speed, mu=mu)
    settings = SimulationSettings(periods=keep, keep=keep, samples_per_period=spp)
    t = sample_times(params, 1, keep * spp, spp)
    z, zd = z_of_t(t)
    y = np.column_stack([-z.imag, z.real, -zd.imag, zd.real])
    if poincare is not None:
        y[spp - 1 :: spp] = poincare
    return Response(params, settings, t, y, "ok", 0, 0, 0, 0.0)


def _circle(radius, omega):
    return lambda t: (radius * np.exp(1j * omega * t), 1j * omega * radius * np.exp(1j * omega * t))


def test_slip_speed_of_a_circular_whirl():
    """Z = r e^{iωτ}: φx φy' − φy φx' = r²ω, so v_rel = R Ω + r ω (MODEL.md §2)."""
    res = _response(_circle(2.0, -1.5))
    assert np.allclose(slip_speed(res), SPEED + 2.0 * (-1.5))


def test_no_contact_forward_unbalance_orbit():
    m = classify_motion(_response(_circle(0.5, SPEED)))
    assert m["motion"] == "no_contact" and m["rolling_share"] is None and m["backward_kind"] is None
    assert m["whirl_speed"] == pytest.approx(SPEED)


def test_full_rub_directions_and_rolling():
    rolling = classify_motion(_response(_circle(5.0, -SPEED / 5.0)))  # v_rel = Ω − rω = 0
    assert rolling["motion"] == "full_rub_backward"
    assert rolling["whirl_speed"] == pytest.approx(-SPEED / 5.0)
    assert rolling["rolling_share"] == 1.0 and rolling["backward_kind"] == "rolling"
    sliding = classify_motion(_response(_circle(5.0, -1.0)))  # v_rel = 6.9 − 5 = 1.9
    assert sliding["motion"] == "full_rub_backward"
    assert sliding["rolling_share"] == 0.0 and sliding["backward_kind"] == "sliding"
    forward = classify_motion(_response(_circle(1.5, SPEED)))
    assert forward["motion"] == "full_rub_forward" and forward["backward_kind"] is None


def test_bouncing():
    # a forward circle offset so that it crosses the clearance circle r = 1 twice a turn
    z = lambda t: (0.6 + 0.8 * np.exp(1j * SPEED * t), 1j * SPEED * 0.8 * np.exp(1j * SPEED * t))
    m = classify_motion(_response(z))
    assert m["motion"] == "bouncing" and 0.0 < m["contact_fraction"] < 1.0


def test_periodicity_from_poincare_points():
    rng = np.random.default_rng(1)
    base = rng.normal(size=(3, 4))
    for n in (1, 2, 3):
        pts = np.array([base[k % n] for k in range(KEEP)])
        res = _response(_circle(0.5, SPEED), poincare=pts)
        assert classify_periodicity(res) == f"period-{n}"
    # a period-2 point set with noise well inside / outside the tolerance (1e-4 at rtol 1e-8)
    pts2 = np.array([base[k % 2] for k in range(KEEP)])
    scale = np.sqrt(np.mean(np.sum(pts2**2, axis=1)))
    small = _response(_circle(0.5, SPEED), poincare=pts2 + 1e-7 * scale * rng.normal(size=pts2.shape))
    assert periodicity_details(small)["period"] == 2
    big = _response(_circle(0.5, SPEED), poincare=pts2 + 1e-2 * scale * rng.normal(size=pts2.shape))
    assert classify_periodicity(big) == "quasi-periodic"


def test_quasi_periodic_and_chaotic_need_the_lyapunov_spectrum():
    k = np.arange(KEEP)
    angle = 2 * np.pi * k * (np.sqrt(5) - 1) / 2  # an irrational rotation on an invariant circle
    pts = np.column_stack([np.cos(angle), np.sin(angle), 0.3 * np.cos(angle), 0.3 * np.sin(angle)])
    res = _response(_circle(2.0, -1.0), poincare=pts)
    assert classify_periodicity(res) == "quasi-periodic"
    assert classify_periodicity(res, [1e-5, -0.05, -0.06, -0.07]) == "quasi-periodic"
    assert classify_periodicity(res, [0.05, 0.0, -0.06, -0.07]) == "chaotic"
    # not significant against its error estimate
    lyap = {"exponents": [0.004, -0.01, -0.02, -0.03], "error": [0.002, 0.001, 0.001, 0.001]}
    assert classify_periodicity(res, lyap) == "quasi-periodic"
    # a repeating Poincaré sequence is periodic whatever the exponent says
    per = _response(_circle(0.5, SPEED), poincare=np.tile(pts[:1], (KEEP, 1)))
    assert classify_periodicity(per, [0.05, 0.0, -0.06, -0.07]) == "period-1"


def test_fig6_backward_whirl_point():
    """ê = 0.353, μ = 0.1, Ω = 6.9 from rest: quasi-periodic backward full annular rub (the paper's Fig. 6c–d)."""
    res = simulate(speed=6.9, e=0.353, mu=0.1)
    m = classify_motion(res)
    assert m["motion"] == "full_rub_backward"
    assert m["whirl_speed"] < 0
    assert classify_periodicity(res) == "quasi-periodic"
    peaks = find_peaks(full_spectrum(res), 4)
    strongest = peaks[0]["frequency"]
    stiffened_bw = natural_frequencies(6.9, 0.143, 1 + 1.32)[1]  # 1.1077
    assert -stiffened_bw - 0.1 < strongest < -stiffened_bw + 0.1 and strongest > -stiffened_bw
    assert strongest == pytest.approx(m["whirl_speed"], abs=0.01)  # the whirl is the dominant component
    assert peaks[1]["frequency"] == pytest.approx(6.9, abs=1e-6)  # the unbalance, forward


def test_fig6_no_contact_point():
    """Ω = 3.0: no contact, period-1 (MODEL.md §5)."""
    res = simulate(speed=3.0, e=0.353, mu=0.1)
    assert classify_motion(res)["motion"] == "no_contact"
    assert classify_periodicity(res) == "period-1"


def test_synchronous_forward_rub_without_friction():
    """Near resonance, μ = 0: full annular forward rub, Z = r e^{iΩτ} with r from the closed form

    r |1 + β(1 − 1/r) − (1 − Jp)Ω² + 2iζΩ| = m e Ω²  (MODEL.md §3 complex form, contact as a spring k(r)).
    """
    from scipy.optimize import brentq

    om, e = 1.2, 0.494
    res = simulate(speed=om, e=e, mu=0.0)
    m = classify_motion(res)
    assert m["motion"] == "full_rub_forward" and classify_periodicity(res) == "period-1"
    assert m["whirl_speed"] == pytest.approx(om, rel=1e-6)
    p = res.params

    def balance(r):
        return r * abs(1 + p.beta * (1 - 1 / r) - (1 - p.Jp) * om**2 + 2j * p.zeta * om) - p.m * e * om**2

    radius = brentq(balance, 1.0 + 1e-9, 10.0)
    assert res.r_min == pytest.approx(radius, rel=1e-5) and res.r_max == pytest.approx(radius, rel=1e-5)


def test_bouncing_without_friction():
    """ê = 0.494, μ = 0, Ω = 3.6 from rest: partial contact (bouncing)."""
    res = simulate(speed=3.6, e=0.494, mu=0.0)
    m = classify_motion(res)
    assert m["motion"] == "bouncing" and 0.0 < m["contact_fraction"] < 1.0
    assert m["r_min"] < 1.0 < m["r_max"]


def test_failed_response():
    params = RotorParameters(speed=SPEED)
    settings = SimulationSettings(periods=2, keep=2)
    bad = Response(params, settings, np.zeros(0), np.zeros((0, 4)), "failed: step budget exceeded", 0, 0, 0, 0.0)
    assert classify_motion(bad)["motion"] is None
    assert classify_periodicity(bad) is None


# ---------------------------------------------------------------- settled or not (drift)


def _spiral(rho, turn, m=200, centre=(0.4, 0.1, -0.2, 0.3), amplitude=1e-2):
    """Poincaré points spiralling into ``centre``: ``P_k = P* + amplitude ρ^k (cos kφ, sin kφ, …)``."""
    k = np.arange(m)
    a = amplitude * rho**k
    return np.asarray(centre) + np.column_stack([a * np.cos(turn * k), a * np.sin(turn * k),
                                                 0.5 * a * np.sin(turn * k), -0.5 * a * np.cos(turn * k)])


def test_a_decaying_spiral_is_unsettled_not_period_n():
    """A free vibration still decaying, with a rotation of nearly 3/7 turn per period, is not period-7.

    Its return distance of order 7 is far below its order-1 step (the accident that gave
    "period-7"); the drift test sees the steps shrink by ρ^150 over the window.
    """
    rho, turn = 0.992, 2 * np.pi * 3 / 7 + 1e-4
    pts = _spiral(rho, turn, amplitude=3e-4)
    res = _response(_circle(0.5, SPEED), keep=200, poincare=pts)
    d = periodicity_details(res)
    assert d["periodicity"] == "unsettled" and d["period"] is None
    assert d["drift_contraction"] == pytest.approx(rho**150, rel=1e-9)  # RMS of a geometric sequence, closed form
    assert d["drift"] > d["tolerance"]
    # the same spiral once it has decayed below the tolerance: period-1
    late = _response(_circle(0.5, SPEED), keep=200, poincare=_spiral(rho, turn, amplitude=1e-7))
    assert classify_periodicity(late) == "period-1"


def test_stationary_attractors_are_not_unsettled():
    """An invariant circle, a noisy period-2 set and a chaotic (logistic) sequence keep their labels."""
    k = np.arange(200)
    angle = 2 * np.pi * k * (np.sqrt(5) - 1) / 2
    torus = np.column_stack([np.cos(angle), np.sin(angle), 0.3 * np.cos(angle), 0.3 * np.sin(angle)])
    res = _response(_circle(2.0, -1.0), keep=200, poincare=torus)
    d = periodicity_details(res)
    assert d["periodicity"] == "quasi-periodic" and abs(np.log(d["drift_contraction"])) < 0.05
    x = np.empty(201)
    x[0] = 0.3
    for i in range(200):
        x[i + 1] = 3.99 * x[i] * (1 - x[i])
    chaos = np.column_stack([x[:-1], x[1:], x[:-1] ** 2, np.ones(200)])
    assert classify_periodicity(_response(_circle(2.0, -1.0), keep=200, poincare=chaos)) == "quasi-periodic"
    rng = np.random.default_rng(3)
    two = np.array([[1.0, 0.0, 0.5, 0.0], [-1.0, 0.2, -0.5, 0.1]])[k % 2] + 1e-2 * rng.normal(size=(200, 4))
    assert classify_periodicity(_response(_circle(0.5, SPEED), keep=200, poincare=two)) == "quasi-periodic"
    exact_two = np.array([[1.0, 0.0, 0.5, 0.0], [-1.0, 0.2, -0.5, 0.1]])[k % 2] + _spiral(0.99, 1.0) - _spiral(
        0.99, 1.0)[-1]
    assert classify_periodicity(_response(_circle(0.5, SPEED), keep=200, poincare=exact_two)) != "unsettled"


def test_linear_unbalance_response_from_rest_is_unsettled_at_1000_periods():
    """Ω = 5, ê = 0.353, μ = 0 from rest (once reported period-7): no contact, the free vibration still decays.

    Closed form: without contact w = φy + iφx obeys w'' + (2ζ + iĴpΩ) w' + w = 0; its slower root s has
    Re s = −0.00663, and with only that mode left the steps' RMS ratio over the window is exp(Re s · T · 150).
    """
    res = simulate(speed=5.0, e=0.353, mu=0.0)
    assert classify_motion(res)["motion"] == "no_contact"
    d = periodicity_details(res)
    assert d["periodicity"] == "unsettled"
    p = res.params
    roots = np.roots([1.0, 2 * p.zeta + 1j * p.Jp * 5.0, 1.0])
    slow = max(roots.real)
    assert d["drift_contraction"] == pytest.approx(np.exp(slow * 2 * np.pi / 5.0 * 150), rel=0.01)


def test_quasi_periodic_backward_whirl_is_not_unsettled():
    """Ω = 6.9, ê = 0.353, μ = 0.1 (Fig. 6c): the torus's steps are stationary (contraction within 2 % of 1)."""
    d = periodicity_details(simulate(speed=6.9, e=0.353, mu=0.1))
    assert d["periodicity"] == "quasi-periodic" and abs(d["drift_contraction"] - 1.0) < 0.02
