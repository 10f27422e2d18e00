"""Contact damping (docs/units.md "Contact damping"): field, Jacobian, saltation, energy balance.

The normal force in contact is ``N = β(r − 1) + 2(ζs + ζhc(r − 1)) r'``; the
rotor is in contact only where ``r > 1`` and ``N > 0``. The checks are against
the pure-NumPy twins, central finite differences, the closed-form divergence,
and an energy budget integrated independently of the kernels.
"""

import math

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import brentq

from rotorrub.model.field import (
    contact_saltation,
    contact_state,
    divergence,
    rhs_complex,
    rhs_reference,
    rub_jacobian,
    rub_rhs,
    rub_tangent_rhs,
)
from rotorrub.model.friction import friction_curve
from rotorrub.model.parameters import ParameterError, RotorParameters
from rotorrub.solver.integrator import STATUS_OK, integrate

DAMPED = [
    dict(speed=4.0, e=0.494, mu=0.1, zeta_s=0.05),
    dict(speed=6.9, e=0.353, mu=0.3, friction="tanh", v_min=0.05, zeta_hc=0.4),
    dict(speed=3.0, e=0.2, mu=0.0, zeta_s=0.2, zeta_hc=0.1, speed_rate=0.01),
]


def contact_states(rng, n=300):
    """States in and out of contact, moving in and out, slip speeds in and out of the band."""
    radius = rng.uniform(0.5, 4.0, n)
    angle = rng.uniform(0, 2 * np.pi, n)
    vel = rng.normal(0, 3.0, (n, 2))
    return np.column_stack([radius * np.cos(angle), radius * np.sin(angle), vel])


def normal_force(y, params):
    x, yy, u, w = y
    r = math.hypot(x, yy)
    return params.beta * (r - 1) + 2 * (params.zeta_s + params.zeta_hc * (r - 1)) * (x * u + yy * w) / r


@pytest.mark.parametrize("case", DAMPED)
def test_kernel_matches_complex_form_and_reference(case):
    params = RotorParameters(**case)
    p = params.pack()
    rng = np.random.default_rng(3)
    out = np.empty(4)
    for y in contact_states(rng):
        t = rng.uniform(0, 100)
        rub_rhs(t, y, p, out)
        np.testing.assert_allclose(out, rhs_complex(t, y, params), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(out, rhs_reference(t, y, params), rtol=1e-12, atol=1e-12)


def test_damping_changes_the_field_and_the_stator_never_pulls():
    """In contact moving outward the damping adds force; moving inward fast enough there is no force at all."""
    elastic = RotorParameters(speed=3.0, mu=0.1, e=0.0)
    damped = elastic.replace(zeta_s=0.3)
    a, b = np.empty(4), np.empty(4)
    out_going = np.array([1.2, 0.0, 0.5, 0.0])  # r' = 0.5
    rub_rhs(0.0, out_going, elastic.pack(), a)
    rub_rhs(0.0, out_going, damped.pack(), b)
    # N/r·(φx − μs φy) with φy = 0: the extra radial push is 2ζs r'/r · φx = 2·0.3·0.5
    assert a[2] - b[2] == pytest.approx(2 * 0.3 * 0.5, rel=1e-12)
    in_going = np.array([1.05, 0.0, -2.0, 0.0])  # N = 1.32·0.05 − 2·0.3·2 < 0
    assert normal_force(in_going, damped) < 0
    free = elastic.replace(beta=0.0)
    rub_rhs(0.0, in_going, damped.pack(), a)
    rub_rhs(0.0, in_going, free.pack(), b)
    assert np.array_equal(a, b)
    r, g, *_ = contact_state(0.0, in_going, damped.pack())
    assert g == 0.0 and r > 1


def numeric_jacobian(t, y, p, h=1e-6):
    jac = np.empty((4, 4))
    a, b = np.empty(4), np.empty(4)
    for k in range(4):
        dy = np.zeros(4)
        dy[k] = h * max(1.0, abs(y[k]))
        rub_rhs(t, y + dy, p, a)
        rub_rhs(t, y - dy, p, b)
        jac[:, k] = (a - b) / (2 * dy[k])
    return jac


@pytest.mark.parametrize("case", DAMPED)
def test_jacobian_tangent_and_divergence_against_finite_differences(case):
    params = RotorParameters(**case)
    p = params.pack()
    rng = np.random.default_rng(5)
    jac = np.empty((4, 4))
    tangent = np.empty(20)
    checked = 0
    for y in contact_states(rng, 400):
        t = rng.uniform(0, 50)
        r = math.hypot(y[0], y[1])
        v = params.R * (params.speed + params.speed_rate * t) + (y[0] * y[3] - y[1] * y[2]) / r
        # away from the kinks: the contact circle, N = 0, the ramp band edges
        if abs(r - 1) < 1e-3 or abs(normal_force(y, params)) < 1e-3 or abs(abs(v) - params.v_min) < 1e-3:
            continue
        in_contact = r > 1 and normal_force(y, params) > 0
        checked += in_contact
        rub_jacobian(t, y, p, jac)
        np.testing.assert_allclose(jac, numeric_jacobian(t, y, p), rtol=1e-6, atol=1e-6)
        yt = np.zeros(20)
        yt[:4] = y
        yt[4:] = np.eye(4).T.ravel()  # W = I, column-major
        rub_tangent_rhs(t, yt, p, tangent)
        np.testing.assert_allclose(tangent[4:].reshape(4, 4).T, jac, rtol=0, atol=0)
        assert divergence(t, y, p) == pytest.approx(np.trace(jac), rel=1e-12, abs=1e-12)
    assert checked > 50


def test_divergence_closed_form():
    """``∇·f = −4ζ − N μ'(v) − 2(ζs + ζhc(r − 1))`` in contact (tanh law, so μ' ≠ 0 everywhere)."""
    params = RotorParameters(speed=5.0, mu=0.2, friction="tanh", v_min=0.5, zeta=0.02, zeta_s=0.1, zeta_hc=0.3)
    y = np.array([1.3, 0.4, 0.7, 0.1])
    r = math.hypot(y[0], y[1])
    v = params.R * params.speed + (y[0] * y[3] - y[1] * y[2]) / r
    dmu = params.mu * (1 - math.tanh(v / params.v_min) ** 2) / params.v_min
    expected = -4 * params.zeta - normal_force(y, params) * dmu - 2 * (params.zeta_s + params.zeta_hc * (r - 1))
    assert divergence(0.0, y, params.pack()) == pytest.approx(expected, rel=1e-12)


def work_budget(params, y0, t_end, n=200_001):
    """``(E(t_end) − E(0), W_contact, W_damping, in_contact)`` along one integrated trajectory.

    ``E = ½|φ'|² + ½|φ|²`` (the gyroscopic moments do no work); with no
    unbalance, gravity or bearing damping it changes only by the work of the
    contact force, whose power in contact is ``−N r' − μs N v_t``
    (``v_t = (φx φy' − φy φx')/r``); the damping's share is ``−N_d r'``. Both are
    evaluated with NumPy on the integrated samples (friction from
    :func:`~rotorrub.model.friction.friction_curve`) and summed by the
    trapezoidal rule.
    """
    t = np.linspace(0.0, t_end, n)
    out = np.empty((n, 4))
    status, _, _ = integrate(rub_rhs, 0.0, np.asarray(y0, float), t, params.pack(), 1e-12, 1e-13, 0.0,
                             10_000_000, out, np.zeros(3, np.int64))
    assert status == STATUS_OK
    x, yy, u, w = out.T
    r = np.hypot(x, yy)
    energy = 0.5 * (u**2 + w**2) + 0.5 * r**2
    rdot = (x * u + yy * w) / r
    vt = (x * w - yy * u) / r
    damping = 2 * (params.zeta_s + params.zeta_hc * (r - 1)) * rdot
    normal = params.beta * (r - 1) + damping
    in_contact = (r > 1) & (normal > 0)
    mus = friction_curve(params.R * params.speed + vt, params.mu, params.friction, params.v_min)

    def integral(power):
        power = np.where(in_contact, power, 0.0)
        return float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))

    return energy[-1] - energy[0], integral(-normal * rdot - mus * normal * vt), integral(-damping * rdot), in_contact


@pytest.mark.parametrize(
    "damping", [dict(zeta_s=0.15), dict(zeta_hc=1.0), dict(zeta_s=0.05, zeta_hc=0.5, mu=0.2, friction="tanh")]
)
def test_energy_balance_over_a_contact_interval(damping):
    """Through one impact (enter at r = 1, bounce, leave where N = 0) the energy change is the contact work.

    With damping the impact dissipates: the damping work ``∫ −N_d r' dt`` is
    negative, and what the elastic force stored and did not give back is the
    energy ``½β(r_s − 1)²`` left in the stator where it separates (``r_s ≥ 1``).
    """
    params = RotorParameters(speed=2.0, e=0.0, zeta=0.0, **{"mu": 0.0, **damping})
    y0 = (0.6, 0.0, 0.0, 1.6)  # free, heading for the stator; one contact interval in τ ≤ 2.5
    d_energy, work, damping_work, in_contact = work_budget(params, y0, 2.5)
    assert in_contact.any() and not in_contact[-1] and not in_contact[0]
    assert np.count_nonzero(np.diff(in_contact.astype(int)) != 0) == 2  # one interval
    assert damping_work < -1e-3
    assert d_energy < damping_work / 2  # the dissipation is not hidden by the elastic term
    assert d_energy == pytest.approx(work, rel=2e-4, abs=1e-7)


def test_energy_is_conserved_without_damping():
    """The elastic, frictionless impact gives back all it stored: the same budget, closing at zero."""
    params = RotorParameters(speed=2.0, e=0.0, zeta=0.0, mu=0.0)
    d_energy, work, damping_work, in_contact = work_budget(params, (0.6, 0.0, 0.0, 1.6), 2.5)
    assert in_contact.any() and damping_work == 0.0
    assert abs(d_energy) < 1e-9 and abs(work) < 1e-6


def test_saltation_matrix_maps_perturbations_through_contact_onset():
    """With linear damping the flow map's derivative across onset is ``Φ_contact · S · Φ_free`` (not without S).

    No unbalance, friction or bearing damping: the free flow is linear,
    ``y' = A y``, so the crossing time and ``Φ_free = expm(A t_c)`` are exact;
    ``Φ_contact`` comes from the tangent system, and the whole is compared with
    central differences of the flow map integrated with the kernels.
    """
    params = RotorParameters(speed=2.0, e=0.0, zeta=0.0, mu=0.0, zeta_s=0.2)
    p = params.pack()
    jp = params.Jp * params.speed
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-1, 0, 0, -jp], [0, -1, jp, 0]], float)
    y0 = np.array([0.6, 0.1, 0.3, 1.5])
    t1 = 1.0

    def crossing(y):
        return brentq(lambda s: np.hypot(*(expm(A * s) @ y)[:2]) - 1.0, 1e-6, 0.99, xtol=1e-15)

    def flow(y):
        out = np.empty((1, 4))
        status, _, _ = integrate(rub_rhs, 0.0, y, np.array([t1]), p, 1e-13, 1e-14, 0.0, 10_000_000, out,
                                 np.zeros(3, np.int64))
        assert status == STATUS_OK
        return out[0]

    tc = crossing(y0)
    phi_free = expm(A * tc)
    yc = phi_free @ y0
    yt = np.zeros(20)
    yt[:4] = yc
    yt[4:] = np.eye(4).ravel()
    out = np.empty((1, 20))
    status, _, _ = integrate(rub_tangent_rhs, tc, yt, np.array([t1]), p, 1e-13, 1e-14, 0.0, 10_000_000, out,
                             np.zeros(3, np.int64))
    assert status == STATUS_OK
    assert math.hypot(*out[0, :2]) > 1  # still in contact at t1
    phi_contact = out[0, 4:].reshape(4, 4).T
    S = np.empty((4, 4))
    contact_saltation(tc, yc, p, S)
    predicted = phi_contact @ S @ phi_free

    h = 1e-6
    fd = np.column_stack([(flow(y0 + h * e) - flow(y0 - h * e)) / (2 * h) for e in np.eye(4)])
    np.testing.assert_allclose(predicted, fd, rtol=1e-5, atol=1e-5)
    assert np.abs(phi_contact @ phi_free - fd).max() > 1e-2  # without S the tangent map is wrong


def test_saltation_is_identity_without_linear_damping():
    S = np.empty((4, 4))
    y = np.array([1.0, 0.0, 0.5, 0.2])
    for params in (RotorParameters(speed=2.0), RotorParameters(speed=2.0, zeta_hc=0.5)):
        contact_saltation(0.0, y, params.pack(), S)
        assert np.array_equal(S, np.eye(4))


@pytest.mark.parametrize("name", ["zeta_s", "zeta_hc"])
def test_negative_damping_is_refused(name):
    with pytest.raises(ParameterError, match=name):
        RotorParameters(speed=2.0, **{name: -0.1})


def test_lyapunov_spectrum_with_contact_damping():
    """Hunt–Crossley: the exponents sum to the mean divergence (Liouville, damping terms included).

    Linear damping: refused with a reason (the integrator applies no saltation matrix).
    """
    from rotorrub.analysis.lyapunov import lyapunov_spectrum
    from rotorrub.model.parameters import SimulationSettings

    settings = SimulationSettings(periods=200, keep=60)
    params = RotorParameters(speed=4.0, e=0.494, mu=0.1, friction="tanh", v_min=0.05, zeta_hc=0.3)
    res = lyapunov_spectrum(params, settings)
    assert res.ok, res.status
    undamped = lyapunov_spectrum(params.replace(zeta_hc=0.0), settings)
    # the divergence in contact has the extra −2ζhc(r − 1) − N_d μ': the mean moves
    assert res.divergence_mean != pytest.approx(undamped.divergence_mean, rel=1e-3)
    assert res.exponents.sum() == pytest.approx(res.divergence_mean, abs=5e-3)
    linear = lyapunov_spectrum(params.replace(zeta_hc=0.0, zeta_s=0.05), settings)
    assert linear.status.startswith("failed: linear contact damping") and np.isnan(linear.exponents).all()


@pytest.mark.parametrize("damping", [dict(zeta_s=0.1), dict(zeta_hc=0.5)])
def test_damped_impacts_converge_with_the_tolerance(damping):
    """Region-by-region stepping across onset and the N = 0 exit: the solution converges as rtol shrinks.

    Free flight with bounces on the stator (no unbalance), 30 time units; the
    error of each tolerance against rtol = 1e-12 decreases and is small.
    """
    params = RotorParameters(speed=2.0, e=0.0, zeta=0.0, mu=0.1, friction="tanh", v_min=0.05, **damping)
    y0 = np.array([0.6, 0.0, 0.0, 1.6])
    t = np.array([30.0])

    def final(rtol):
        out = np.empty((1, 4))
        stats = np.zeros(4, np.int64)
        status, _, _ = integrate(rub_rhs, 0.0, y0, t, params.pack(), rtol, rtol * 1e-2, 0.0, 10_000_000, out, stats)
        assert status == STATUS_OK
        return out[0], stats[3]

    reference, events = final(1e-12)
    assert events >= 4  # several contact intervals, each entered and left at a located switching point
    errors = [np.abs(final(rtol)[0] - reference).max() for rtol in (1e-6, 1e-8, 1e-10)]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-7 and errors[0] < 1e-3


@pytest.mark.parametrize("name", ["zeta_s", "zeta_hc"])
def test_continuation_refuses_contact_damping_it_does_not_model(name):
    """The continuation's rotating-frame field has no contact damping: refused, not silently dropped."""
    from rotorrub.continuation.problem import ParameterLens

    params = RotorParameters(speed=4.0, **{name: 0.1})
    for rotating in (True, False):
        with pytest.raises(ParameterError, match=rf"^{name}: got 0\.1; allowed: 0 \(the continuation"):
            ParameterLens(params, "speed", rotating=rotating)
    ParameterLens(params.replace(**{name: 0.0}), "speed")
