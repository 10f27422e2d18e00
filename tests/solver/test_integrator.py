"""The compiled integrator (rotorrub.solver.integrator): exact landing, convergence, failure statuses, determinism.

Checked against closed forms (damped linear oscillator; the no-contact
synchronous response of MODEL.md §4) and against SciPy's DOP853 at a tight
tolerance on a contact case, never against numbers the code produced before.
One generic test field (``field``, its behaviour chosen by ``p[0]``) keeps the
number of compilations of :func:`integrate` small.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from rotorrub.solver.integrator import (
    MODE_TRUE,
    STAT_EVALS,
    STAT_EVENTS,
    STAT_REJECTED,
    STAT_STEPS,
    STATUS_MAX_STEPS,
    STATUS_MESSAGES,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_STEP_UNDERFLOW,
    cacheable,
    integrate,
    is_piecewise,
)
from rotorrub.model.field import (
    MODE_BAND,
    MODE_FREE,
    MODE_SLIP_NEG,
    MODE_SLIP_POS,
    rhs_reference,
    rub_branch_rhs,
    rub_rhs,
    rub_switching,
    rub_tangent_rhs,
)
from rotorrub.model.parameters import RotorParameters
from rotorrub.solver.simulate import sample_times, simulate

OSCILLATOR, SQUARE, NAN_AFTER, GROWTH, RUB_GENERIC = 0, 1, 2, 3, 4


@cacheable
@njit(cache=True)
def field(t, y, p, dydt):
    """Test fields, chosen by ``p[0]``; ``p[1:]`` are their parameters."""
    kind = int(p[0])
    if kind == OSCILLATOR:  # uncoupled y'' + 2 ζ y' + y = 0 pairs, ζ = p[1]
        for i in range(0, y.shape[0], 2):
            dydt[i] = y[i + 1]
            dydt[i + 1] = -y[i] - 2.0 * p[1] * y[i + 1]
    elif kind == SQUARE:  # y' = y², blows up at t = 1/y0
        dydt[0] = y[0] * y[0]
    elif kind == NAN_AFTER:  # NaN beyond t = p[1]
        dydt[0] = math.nan if t > p[1] else 1.0
    elif kind == GROWTH:  # y' = p[1] y, overflows
        dydt[0] = p[1] * y[0]
    else:  # the rub model, unregistered: the generic path on a kinked field
        rub_rhs(t, y, p[1:], dydt)


def run(rhs, y0, t_samples, p, rtol=1e-8, atol=1e-10, max_steps=10_000_000, t0=0.0):
    out = np.zeros((len(t_samples), len(y0)))
    stats = np.zeros(4, dtype=np.int64)
    status, t_reached, h_next = integrate(
        rhs, t0, np.asarray(y0, dtype=float), np.asarray(t_samples, dtype=float), p, rtol, atol, 0.0, max_steps, out, stats
    )
    return status, t_reached, h_next, out, stats


def oscillator_exact(t, zeta, x0=1.0, v0=0.0):
    """y'' + 2ζy' + y = 0, y(0) = x0, y'(0) = v0 (underdamped)."""
    wd = math.sqrt(1.0 - zeta**2)
    a = x0
    b = (v0 + zeta * x0) / wd
    env = np.exp(-zeta * t)
    x = env * (a * np.cos(wd * t) + b * np.sin(wd * t))
    v = env * ((-zeta * a + wd * b) * np.cos(wd * t) + (-zeta * b - wd * a) * np.sin(wd * t))
    return x, v


OSC_P = np.array([OSCILLATOR, 0.05])


def rub_params(speed=6.9, e=0.353, mu=0.1):
    return RotorParameters(speed=speed, e=e, mu=mu)


# ---------------------------------------------------------------- exact landing


def test_lands_exactly_on_sample_times():
    """Irregular sample times: states match the closed form there; the run ends exactly on the last one."""
    t_samples = np.array([0.0, 1.0 / 3.0, 1.0 / 3.0, math.pi, 7.25, 10.0 + 1e-9, 31.0])
    status, t_reached, _, out, _ = run(field, [1.0, 0.0], t_samples, OSC_P, rtol=1e-11, atol=1e-13)
    assert status == STATUS_OK
    assert t_reached == t_samples[-1]  # the time is set to the sample's value, not t + h
    assert np.array_equal(out[0], [1.0, 0.0])  # a sample at t0 is the initial state itself
    assert np.array_equal(out[1], out[2])  # a repeated sample time repeats the state
    x, v = oscillator_exact(t_samples, 0.05)
    np.testing.assert_allclose(out[:, 0], x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out[:, 1], v, rtol=0, atol=1e-9)


def test_a_sample_is_a_step_end_not_an_interpolation():
    """Stopping at a sample time and integrating on gives the same bits as running through it."""
    t_samples = np.array([2.5, 6.0])
    _, _, _, through, _ = run(field, [1.0, 0.0], t_samples, OSC_P)
    status, t_reached, _, stop, _ = run(field, [1.0, 0.0], t_samples[:1], OSC_P)
    assert status == STATUS_OK and t_reached == 2.5
    assert np.array_equal(stop[0], through[0])


def test_poincare_points_land_on_the_section():
    """simulate(): section times are k·2π/Ω exactly, and the state there is the integrated one."""
    res = simulate(speed=3.0, e=0.494, periods=40, keep=5)
    assert res.ok
    period = 2.0 * math.pi / 3.0
    ks = np.arange(36, 41)
    np.testing.assert_array_equal(res.poincare_t, ks * period)  # bit for bit
    # integrating the model to the last section time alone ends on the same state (to tolerance:
    # the sampled run takes more, shorter steps)
    status, t_reached, _, out, _ = run(rub_rhs, [0.0] * 4, res.poincare_t[-1:], res.params.pack())
    assert status == STATUS_OK and t_reached == res.poincare_t[-1]
    np.testing.assert_allclose(out[0], res.poincare[-1], rtol=0, atol=1e-6)


# ---------------------------------------------------------------- convergence


def test_convergence_to_the_closed_form_as_rtol_shrinks():
    """Damped oscillator over 40 periods: the global error falls with rtol and stays near it."""
    t_samples = np.linspace(0.5, 250.0, 200)
    x, v = oscillator_exact(t_samples, 0.05)
    errors = []
    for rtol in (1e-5, 1e-7, 1e-9, 1e-11):
        status, _, _, out, stats = run(field, [1.0, 0.0], t_samples, OSC_P, rtol=rtol, atol=rtol * 1e-2)
        assert status == STATUS_OK
        errors.append(max(np.max(np.abs(out[:, 0] - x)), np.max(np.abs(out[:, 1] - v))))
        assert errors[-1] < 100 * rtol
    assert all(b < a / 10 for a, b in zip(errors, errors[1:])), errors


def synchronous_response(params):
    """The no-contact steady state ``Z = A e^{iθ}``, ``A = m e Ω² / (1 − (1 − Jp)Ω² + 2iζΩ)`` (MODEL.md §4)."""
    w = params.speed
    amplitude = params.m * params.e * w**2 / (1 - (1 - params.Jp) * w**2 + 2j * params.zeta * w)
    z, zd = amplitude, 1j * w * amplitude  # at θ = 0; Z = φy − iφx
    return abs(amplitude), (-z.imag, z.real, -zd.imag, zd.real)


def test_no_contact_response_converges_to_the_synchronous_amplitude():
    """Ω = 3.0, ê = 0.494, started on the synchronous orbit: r stays 0.6149 to within the tolerance."""
    params = RotorParameters(speed=3.0, e=0.494, mu=0.1)
    r_exact, x0 = synchronous_response(params)
    assert r_exact == pytest.approx(0.6149, abs=5e-5)
    deviations = []
    for rtol in (1e-5, 1e-7, 1e-9):
        # one sample a period: the steps are DOP853's own, not forced by the samples
        res = simulate(params, rtol=rtol, atol=rtol * 1e-2, periods=300, keep=300, samples_per_period=1, x0=x0)
        assert res.ok and res.r_max < 1.0
        deviations.append(np.max(np.abs(res.r - r_exact)))
        assert deviations[-1] < 0.5 * rtol
    assert deviations[0] > 30 * deviations[1] > 900 * deviations[2], deviations


def test_transient_from_rest_decays_to_the_synchronous_amplitude():
    """From rest (through a brief contact in the transient), 2000 periods later r is the closed form."""
    params = RotorParameters(speed=3.0, e=0.494, mu=0.1)
    r_exact, _ = synchronous_response(params)
    res = simulate(params, periods=2000, keep=20)
    assert res.ok
    assert np.max(np.abs(res.r - r_exact)) < 1e-8


@pytest.fixture(scope="module")
def whirl():
    """A state on the backward-whirl attractor at Ω = 6.9, ê = 0.353 (full annular rub, v_rel crossing
    the friction band twice a period): the end of 1000 periods from rest, and its time."""
    res = simulate(speed=6.9, e=0.353, mu=0.1, periods=1000, keep=1, samples_per_period=1)
    assert res.ok and res.r_min > 5.0
    return res.params, float(res.t[-1]), res.final_state


def whirl_samples(params, t0, periods):
    period = 2.0 * math.pi / params.speed
    return t0 + np.arange(1, 64 * periods + 1) * (period / 64)


def test_contact_case_agrees_with_scipy_dop853_at_tight_tolerance(whirl):
    """Backward whirl (contact, friction band crossed): our samples vs SciPy DOP853 at rtol 1e-12."""
    from scipy.integrate import solve_ivp

    params, t0, y0 = whirl
    t_samples = whirl_samples(params, t0, 4)
    ref = solve_ivp(
        lambda t, y: rhs_reference(t, y, params), (t0, t_samples[-1]), y0,
        method="DOP853", rtol=1e-12, atol=1e-14, t_eval=t_samples,
    ).y.T
    scale = np.max(np.abs(ref))
    for rtol, bound in ((1e-8, 1e-7), (1e-10, 1e-9)):
        status, _, _, out, stats = run(rub_rhs, y0, t_samples, params.pack(), rtol=rtol, atol=rtol * 1e-2, t0=t0)
        assert status == STATUS_OK
        assert stats[STAT_EVENTS] >= 8  # the friction band is entered and left twice a period
        assert np.max(np.abs(out - ref)) / scale < bound


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"friction": "tanh"},
        {"mu": 0.0},
        {"g": 0.3, "speed_rate": 0.002, "R": 0.5},
    ],
    ids=["ramp", "tanh", "no-friction", "speed-ramp-gravity"],
)
def test_region_stepping_matches_the_generic_path(whirl, options):
    """The registered (region-by-region) and the generic stepping of the same field agree to tolerance."""
    base, t0, y0 = whirl
    params = base.replace(**options)
    t_samples = whirl_samples(params, t0, 4)
    p = params.pack()
    assert is_piecewise(rub_rhs) and not is_piecewise(field)
    _, _, _, regions, st_regions = run(rub_rhs, y0, t_samples, p, rtol=1e-10, atol=1e-12, t0=t0)
    status, _, _, generic, st_generic = run(field, y0, t_samples, np.append(RUB_GENERIC, p), rtol=1e-10, atol=1e-12, t0=t0)
    assert status == STATUS_OK and st_generic[STAT_EVENTS] == 0
    assert np.max(np.abs(regions - generic)) / np.max(np.abs(regions)) < 1e-7
    if st_regions[STAT_EVENTS] == 0:  # (tanh, μ = 0: no kink is met in full annular contact)
        assert np.array_equal(regions, generic)  # then both paths take the same steps
    else:
        assert st_regions[STAT_EVALS] < st_generic[STAT_EVALS]  # stepping across kinks costs more


def test_any_state_size_and_the_tangent_system():
    """Generic fields of 2 … 20 states, and the 20-state tangent system (state part as the 4-state run)."""
    for n in (2, 6, 20):
        y0 = np.zeros(n)
        y0[0::2] = 1.0
        status, _, _, out, _ = run(field, y0, [5.0], OSC_P, rtol=1e-10, atol=1e-12)
        assert status == STATUS_OK
        x, v = oscillator_exact(5.0, 0.05)
        np.testing.assert_allclose(out[0, 0::2], x, atol=1e-8)
        np.testing.assert_allclose(out[0, 1::2], v, atol=1e-8)
    params = rub_params()
    t_end = sample_times(params, 5 * 64, 1, 64)
    y20 = np.zeros(20)
    y20[4::5] = 1.0  # W = identity, column-major
    status, _, _, tangent, stats = run(rub_tangent_rhs, y20, t_end, params.pack(), rtol=1e-10, atol=1e-12)
    assert status == STATUS_OK and stats[STAT_EVENTS] > 0
    _, _, _, plain, _ = run(rub_rhs, np.zeros(4), t_end, params.pack(), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(tangent[0, :4], plain[0], rtol=0, atol=1e-7)
    # W = ∂y(t)/∂y(0) through contact and the friction band (no saltation: the field is continuous)
    W = tangent[0, 4:].reshape(4, 4).T
    eps = 1e-6
    W_fd = np.empty((4, 4))
    for i in range(4):
        dy = np.zeros(4)
        dy[i] = eps
        _, _, _, up, _ = run(rub_rhs, dy, t_end, params.pack(), rtol=1e-12, atol=1e-14)
        _, _, _, down, _ = run(rub_rhs, -dy, t_end, params.pack(), rtol=1e-12, atol=1e-14)
        W_fd[:, i] = (up[0] - down[0]) / (2 * eps)
    np.testing.assert_allclose(W, W_fd, rtol=0, atol=1e-4 * np.max(np.abs(W_fd)))


# ---------------------------------------------------------------- failures


def test_non_finite_field_fails_with_nonfinite_status():
    status, t_reached, _, out, stats = run(field, [0.0], [2.0], np.array([NAN_AFTER, 1.0]))
    assert status == STATUS_NONFINITE
    assert t_reached <= 1.0
    assert np.all(out == 0.0)  # the unreached sample is left as it was
    assert "non-finite" in STATUS_MESSAGES[status]


def test_overflowing_solution_fails_with_nonfinite_status():
    status, t_reached, _, _, _ = run(field, [1.0], [10.0], np.array([GROWTH, 1000.0]))
    assert status == STATUS_NONFINITE
    assert 0.5 < t_reached < 0.75  # e^(1000 t) overflows near t = 0.71


def test_finite_time_blow_up_fails_with_step_underflow():
    status, t_reached, h_next, _, _ = run(field, [1.0], [2.0], np.array([SQUARE], dtype=float))
    assert status == STATUS_STEP_UNDERFLOW
    assert t_reached == pytest.approx(1.0, abs=1e-6)  # the singularity of y = 1/(1 − t)
    assert h_next < 1e-12
    assert "underflow" in STATUS_MESSAGES[status]


def test_step_budget():
    status, t_reached, _, _, stats = run(field, [1.0, 0.0], [100.0], OSC_P, max_steps=5)
    assert status == STATUS_MAX_STEPS
    assert t_reached < 100.0
    assert stats[STAT_STEPS] + stats[STAT_REJECTED] == 5
    assert "max_steps" in STATUS_MESSAGES[status]


def test_failed_run_through_simulate_reports_the_reason():
    res = simulate(speed=6.9, e=0.353, periods=10, keep=1, max_steps=50)
    assert not res.ok
    assert res.status == "failed: " + STATUS_MESSAGES[STATUS_MAX_STEPS]
    assert math.isnan(res.r_max)


# ---------------------------------------------------------------- determinism, bookkeeping


def test_bitwise_deterministic():
    params = rub_params(speed=4.0, e=0.494)
    t_samples = sample_times(params, 20 * 64 + 1, 2 * 64, 64)
    first = run(rub_rhs, np.zeros(4), t_samples, params.pack())
    second = run(rub_rhs, np.zeros(4), t_samples, params.pack())
    assert first[0] == second[0] == STATUS_OK
    assert first[1] == second[1] and first[2] == second[2]
    assert np.array_equal(first[3], second[3])
    assert np.array_equal(first[4], second[4])


def test_stats_accumulate_and_three_counters_suffice():
    out = np.zeros((1, 2))
    stats = np.zeros(3, dtype=np.int64)
    p = OSC_P
    integrate(field, 0.0, np.array([1.0, 0.0]), np.array([3.0]), p, 1e-8, 1e-10, 0.0, 10**6, out, stats)
    once = stats.copy()
    assert once[STAT_STEPS] > 0 and once[STAT_EVALS] >= 6 * once[STAT_STEPS]
    integrate(field, 0.0, np.array([1.0, 0.0]), np.array([3.0]), p, 1e-8, 1e-10, 0.0, 10**6, out, stats)
    assert np.array_equal(stats, 2 * once)


def test_h_next_continues_a_run():
    """The returned step proposal restarts a run where the last one stopped."""
    status, t1, h1, mid, _ = run(field, [1.0, 0.0], [4.0], OSC_P)
    out = np.zeros((1, 2))
    stats = np.zeros(4, dtype=np.int64)
    status, t2, _ = integrate(field, t1, mid[0], np.array([9.0]), OSC_P, 1e-8, 1e-10, h1, 10**6, out, stats)
    assert status == STATUS_OK and t2 == 9.0
    x, v = oscillator_exact(9.0, 0.05)
    np.testing.assert_allclose(out[0], [x, v], atol=1e-7)


# ---------------------------------------------------------------- the piecewise contract of the model


def test_rub_branches_satisfy_the_registration_contract():
    """branch(MODE_TRUE) is rub_rhs bit for bit; the state's own branch too; switching ≥ 0 exactly in its region."""
    rng = np.random.default_rng(7)
    for law in ("ramp", "tanh"):
        p = RotorParameters(speed=6.9, e=0.353, mu=0.1, friction=law).pack()
        for _ in range(400):
            y = rng.normal(scale=[1.5, 1.5, 8.0, 8.0])
            if rng.random() < 0.3:  # put some states in the friction band
                r = math.hypot(y[0], y[1])
                y[2:] = rng.normal(size=2)
                y[3] = (rng.uniform(-0.02, 0.02) - 6.9 + y[1] * y[2] / r) * r / y[0]
            f, g, h = np.empty(4), np.empty(4), np.empty(4)
            rub_rhs(0.3, y, p, f)
            region = rub_branch_rhs(0.3, y, p, MODE_TRUE, g)
            assert np.array_equal(f, g)
            assert rub_branch_rhs(0.3, y, p, region, h) == region
            assert np.array_equal(f, h)
            modes = (MODE_FREE, MODE_SLIP_NEG, MODE_BAND, MODE_SLIP_POS) if law == "ramp" else (MODE_FREE, MODE_BAND)
            assert region in modes
            for mode in modes:
                s = rub_switching(0.3, y, p, mode)
                assert (s >= 0.0) == (mode == region) or s == 0.0
