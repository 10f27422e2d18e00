"""Lyapunov spectrum (rotorrub.analysis.lyapunov): analytic Jacobian, linear exponents, Liouville's sum (MODEL.md §4)."""

import math

import numpy as np
import pytest

from rotorrub import ParameterError, RotorParameters, SimulationSettings, simulate
from rotorrub.analysis.lyapunov import lyapunov_spectrum
from rotorrub.model.field import contact_state, divergence, rub_jacobian, rub_rhs, rub_tangent_rhs


def _f(t, y, p):
    out = np.empty(4)
    rub_rhs(t, np.asarray(y, dtype=float), p, out)
    return out


def _fd_jacobian(t, y, p, h=1e-7):
    jac = np.empty((4, 4))
    for k in range(4):
        e = np.zeros(4)
        e[k] = h
        jac[:, k] = (_f(t, y + e, p) - _f(t, y - e, p)) / (2 * h)
    return jac


def _states(params):
    """(label, t, y, expected region) covering no contact, sliding both ways and the ramp band."""
    def surface(t):  # R θ'(t)
        return params.R * (params.speed + params.speed_rate * t)

    # on the x axis at r = 1.5, v_rel = R θ' + (φx φy' − φy φx')/r = R θ' + φy'
    return [
        ("free", 0.3, np.array([0.2, -0.5, 0.3, 0.7]), "free"),
        ("slip+", 1.1, np.array([1.5, 0.0, 0.2, 0.4]), "slip"),
        ("slip-", 2.3, np.array([1.5, 0.0, -0.1, -surface(2.3) - 2.0]), "slip"),
        ("band", 0.7, np.array([1.5, 0.0, 0.05, 0.4 * params.v_min - surface(0.7)]), "band"),
        ("band-oblique", 0.9, np.array([1.2, -1.3, 0.0, 0.0]), None),
    ]


def _oblique_in_band(params, t, y):
    """Adjust the velocity of ``y`` so that its slip sits inside the band (any position with r > 1)."""
    x, yy = y[0], y[1]
    r = math.hypot(x, yy)
    target = 0.3 * params.v_min - params.R * (params.speed + params.speed_rate * t)  # (x w − y u)/r
    u = 0.1
    w = (target * r + yy * u) / x
    return np.array([x, yy, u, w])


@pytest.mark.parametrize(
    "params",
    [
        RotorParameters(speed=6.9, e=0.353, mu=0.1),
        RotorParameters(speed=4.0, mu=0.3, friction="tanh", g=0.2),
        RotorParameters(speed=3.0, mu=0.1, speed_rate=0.01, R=1.3),
        RotorParameters(speed=5.0, mu=0.0),
    ],
)
def test_jacobian_matches_finite_differences(params):
    p = params.pack()
    for label, t, y, region in _states(params):
        if label == "band-oblique":
            y = _oblique_in_band(params, t, y)
        r, g, mus, dmu, v = contact_state(t, y, p)
        if region == "free":
            assert r < 1 and g == 0.0
        if label.startswith("band") and params.mu > 0 and params.friction == "ramp":
            assert abs(v) < params.v_min and dmu == pytest.approx(params.mu / params.v_min)
        if region == "slip" and params.friction == "ramp":
            assert abs(v) > params.v_min and dmu == 0.0
        jac = np.empty((4, 4))
        rub_jacobian(t, y, p, jac)
        fd = _fd_jacobian(t, y, p)
        assert np.allclose(jac, fd, rtol=1e-6, atol=1e-6 * max(1.0, np.abs(fd).max())), label
        # the divergence is the trace of the Jacobian (MODEL.md §4)
        assert divergence(t, y, p) == pytest.approx(np.trace(fd), rel=1e-6, abs=1e-8), label
        # the tangent system: its first 4 components are f, the rest J W
        w = np.random.default_rng(0).normal(size=(4, 4))
        yt = np.concatenate([y, w.ravel(order="F")])
        dt = np.empty(20)
        rub_tangent_rhs(t, yt, p, dt)
        assert np.allclose(dt[:4], _f(t, y, p), rtol=1e-14, atol=1e-14)
        assert np.allclose(dt[4:].reshape(4, 4, order="F"), jac @ w, rtol=1e-12, atol=1e-12), label


@pytest.mark.parametrize("friction", ["ramp", "tanh"])
def test_21_state_field_is_the_tangent_system_and_its_divergence(friction):
    """model.field's 21-state branches: the 20-state tangent branch plus ∇·f (= model.divergence in the region)."""
    from rotorrub.model.field import (
        MODE_TRUE,
        rub_tangent_branch_rhs,
        rub_tangent_divergence_branch_rhs,
        rub_tangent_divergence_rhs,
    )

    params = RotorParameters(speed=6.9, mu=0.1, friction=friction)
    p = params.pack()
    w = np.random.default_rng(1).normal(size=(4, 4)).ravel(order="F")
    for label, t, y, _ in _states(params):
        if label == "band-oblique":
            y = _oblique_in_band(params, t, y)
        y21 = np.concatenate([y, w, [0.7]])
        tangent = np.empty(20)
        region = rub_tangent_branch_rhs(t, y21[:20], p, MODE_TRUE, tangent)
        a = np.empty(21)
        rub_tangent_divergence_rhs(t, y21, p, a)
        assert np.array_equal(a[:20], tangent), label
        assert a[20] == pytest.approx(divergence(t, y, p), rel=1e-13, abs=1e-15), label
        assert a[20] == pytest.approx(np.trace(_fd_jacobian(t, y, p)), rel=1e-6, abs=1e-8), label
        for mode in (MODE_TRUE, region):  # the own region's branch is the field itself
            b = np.empty(21)
            assert rub_tangent_divergence_branch_rhs(t, y21, p, mode, b) == region
            assert np.allclose(a, b, rtol=1e-14, atol=1e-14), (label, mode)
        for mode in range(4):  # every branch: its 20 tangent states, and the trace of its own Jacobian
            b = np.empty(21)
            rub_tangent_divergence_branch_rhs(t, y21, p, mode, b)
            branch = np.empty(20)
            rub_tangent_branch_rhs(t, y21[:20], p, mode, branch)
            assert np.array_equal(b[:20], branch), (label, mode)
            # J W with W = I: the trace is Σ (J e_c)_c
            eye = np.concatenate([y, np.eye(4).ravel(order="F")])
            rub_tangent_branch_rhs(t, eye, p, mode, branch)
            assert b[20] == pytest.approx(branch[4] + branch[9] + branch[14] + branch[19], rel=1e-12, abs=1e-15)


def _linear_state_matrix(speed, jp=0.143, zeta=0.01):
    """State matrix of (φx, φy, φx', φy') without contact (MODEL.md §2): written out independently."""
    g = jp * speed
    return np.array(
        [
            [0, 0, 1, 0],
            [0, 0, 0, 1],
            [-1, 0, -2 * zeta, -g],
            [0, -1, g, -2 * zeta],
        ],
        dtype=float,
    )


# free linear points (r < 1 throughout, checked): speed, ê; the gap between the whirl modes'
# decay rates (it grows with Jp·Ω) ranges from 3e-4 to 1e-2
FREE_POINTS = [(3.0, 0.494), (0.5, 0.2), (1.0, 0.1), (2.0, 0.3), (5.0, 0.05), (8.0, 0.05), (0.2, 0.3), (1.5, 0.1)]


@pytest.mark.parametrize("speed,e", FREE_POINTS)
def test_no_contact_exponents_are_real_parts_of_the_linear_eigenvalues(speed, e):
    """Closed form: the exponents of the free linear system, and the reported error bounds the true one."""
    params = RotorParameters(speed=speed, e=e)
    settings = SimulationSettings()
    assert simulate(params, settings).r_max < 1.0
    res = lyapunov_spectrum(params, settings)
    assert res.status == "ok"
    expected = np.sort(np.linalg.eigvals(_linear_state_matrix(speed)).real)[::-1]
    true_error = np.abs(res.exponents - expected)
    assert np.all(true_error <= res.error), (res.exponents, expected, res.error)
    assert np.all(true_error <= 1e-4) and np.all(res.error <= 1e-4)  # the acceptance of issue 9, item 9
    # Liouville: the sum against −4ζ, within the sum of the errors
    assert abs(res.exponents.sum() + 4 * params.zeta) <= res.error.sum()
    assert res.exponents.sum() == pytest.approx(-4 * params.zeta, abs=1e-9)
    assert res.divergence_mean == pytest.approx(-4 * params.zeta, abs=1e-12)


@pytest.mark.parametrize("align", [0, 20, 100])
def test_the_error_bounds_the_frame_transient_of_a_short_alignment(align):
    """Ω = 3, ê = 0.494 with a fixed short alignment: the bias is large, and the error says so."""
    params = RotorParameters(speed=3.0, e=0.494)
    settings = SimulationSettings()
    res = lyapunov_spectrum(params, settings, align_periods=align)
    assert res.align_periods == align
    expected = np.sort(np.linalg.eigvals(_linear_state_matrix(3.0)).real)[::-1]
    true_error = np.abs(res.exponents - expected)
    assert true_error.max() > 5e-5  # not aligned: the frame's transient is visible
    assert np.all(true_error <= res.error)
    adaptive = lyapunov_spectrum(params, settings)
    assert adaptive.align_periods > align and adaptive.error.max() < 0.1 * true_error.max()


def test_frame_bias_bound_and_alignment_needed():
    from rotorrub.analysis.lyapunov import FRAME_LEAN2 as K
    from rotorrub.analysis.lyapunov import alignment_needed, frame_bias_bound

    lam = np.array([0.0, -0.01, -0.05, -0.05])
    bound = frame_bias_bound(lam, 100.0)
    # the worst neighbour: ε² g exp(−2gT) over the other exponents (the equal pair contributes 0)
    assert bound[0] == pytest.approx(K * max(0.01 * math.exp(-2.0), 0.05 * math.exp(-10.0)))
    assert bound[2] == pytest.approx(K * max(0.04 * math.exp(-8.0), 0.05 * math.exp(-10.0)))
    assert np.all(frame_bias_bound(lam, 0.0) <= K * 0.05 + 1e-15)  # never more than ε² times the largest gap
    need = alignment_needed(lam, np.zeros(4), 1e-5)
    assert need == pytest.approx(math.log(K * 0.01 / 1e-5) / 0.02)  # the smallest resolved gap decides
    assert np.all(frame_bias_bound(lam, need)[:2] <= 1e-5 * (1 + 1e-12))
    # a gap within the estimates' spread is not resolved: no alignment asked for it
    assert alignment_needed(lam, np.full(4, 0.006), 1e-5) == pytest.approx(math.log(K * 0.04 / 1e-5) / 0.08)


@pytest.mark.parametrize("estimator", ["fit", "endpoint"])
@pytest.mark.parametrize("periods,keep", [(400, 100), (300, 100), (200, 50)])
@pytest.mark.parametrize("speed,e", FREE_POINTS)
def test_the_error_bounds_the_true_error_on_short_runs(speed, e, periods, keep, estimator):
    """Closed form on shorter runs (the alignment capped by the transient) and both estimators."""
    params = RotorParameters(speed=speed, e=e)
    settings = SimulationSettings(periods=periods, keep=keep)
    assert simulate(params, settings).r_max < 1.0
    res = lyapunov_spectrum(params, settings, estimator=estimator)
    expected = np.sort(np.linalg.eigvals(_linear_state_matrix(speed)).real)[::-1]
    assert np.all(np.abs(res.exponents - expected) <= res.error), (res.exponents - expected, res.error)
    assert abs(res.exponents.sum() + 4 * params.zeta) <= res.error.sum()


def test_sum_is_minus_four_zeta_without_friction_in_contact():
    params = RotorParameters(speed=4.0, e=0.494, mu=0.0)
    settings = SimulationSettings(periods=300, keep=100)
    assert simulate(params, settings).contact_fraction > 0  # the claim is about a contact case
    res = lyapunov_spectrum(params, settings)
    assert res.status == "ok"
    assert res.exponents.sum() == pytest.approx(-4 * params.zeta, abs=1e-6)
    assert abs(res.exponents.sum() + 4 * params.zeta) <= res.error.sum()
    assert res.divergence_mean == pytest.approx(-4 * params.zeta, abs=1e-12)


def test_fig6_point_sum_equals_mean_divergence_and_largest_is_zero():
    """ê = 0.353, μ = 0.1, Ω = 6.9: friction in its ramp band part of the time, quasi-periodic."""
    params = RotorParameters(speed=6.9, e=0.353, mu=0.1)
    settings = SimulationSettings()
    res = lyapunov_spectrum(params, settings)
    assert res.status == "ok"
    assert res.exponents.shape == (4,) and np.all(np.diff(res.exponents) <= 0)
    # the band makes the divergence much more negative than −4ζ: the check is not trivial
    assert res.divergence_mean < -4 * params.zeta - 0.05
    assert res.exponents.sum() == pytest.approx(res.divergence_mean, abs=1e-6)
    # quasi-periodic: largest exponent zero (the drift along the invariant torus), the others negative;
    # the zero is a closed form the reported error must cover
    assert abs(res.exponents[0]) < 1e-3
    assert abs(res.exponents[0]) <= res.error[0]
    assert np.all(res.exponents[1:] < -1e-2)


def test_divergence_mean_against_an_independent_quadrature():
    """The 21st-state integral of ∇·f against a quadrature over the samples of a plain run.

    ∇·f = −4ζ − β (r − 1) μ0/v_min inside the ramp band, −4ζ outside (MODEL.md §4): per
    sample interval the share of time in the band follows from v_rel interpolated
    linearly, and the per-period integrals are averaged as the exponents are (the
    least-squares slope of the cumulative integral at the period ends).
    """
    params = RotorParameters(speed=6.9, e=0.353, mu=0.1)
    spp = 256
    settings = SimulationSettings(periods=300, keep=100, samples_per_period=spp)
    res = lyapunov_spectrum(params, settings)
    run = simulate(params, settings)
    t0 = 200 * params.forcing_period  # the window starts one sample before the first kept one
    t = np.concatenate([[t0], run.t])
    y = np.vstack([run.y[:1], run.y])  # (the first interval is 1/25600 of the window)
    r = np.hypot(y[:, 0], y[:, 1])
    assert r.min() > 1.0  # full annular rub: in contact throughout
    v = params.R * params.speed + (y[:, 0] * y[:, 3] - y[:, 1] * y[:, 2]) / r
    vm = params.v_min
    lo, hi = np.minimum(v[:-1], v[1:]), np.maximum(v[:-1], v[1:])
    share = np.clip(np.minimum(hi, vm) - np.maximum(lo, -vm), 0.0, None) / np.maximum(hi - lo, 1e-300)
    dt = np.diff(t)
    band = params.beta * (0.5 * (r[:-1] + r[1:]) - 1.0) * params.mu / vm * share * dt
    cumulative = np.concatenate([[0.0], np.cumsum(-4 * params.zeta * dt - band)])
    ends = np.arange(0, t.size, spp)
    slope = np.polyfit(t[ends], cumulative[ends], 1)[0]
    assert res.divergence_mean == pytest.approx(slope, rel=2e-3)
    assert np.sum(band) > 0.1 * (t[-1] - t[0]) * 4 * params.zeta  # the band matters


def test_qr_interval_and_estimator():
    params = RotorParameters(speed=6.9, e=0.353, mu=0.1)
    settings = SimulationSettings(periods=300, keep=100)
    once = lyapunov_spectrum(params, settings)
    twice = lyapunov_spectrum(params, settings, qr_every=0.5)
    assert twice.qr_per_period == 2
    assert np.allclose(once.exponents, twice.exponents, atol=1e-4)
    end = lyapunov_spectrum(params, settings, estimator="endpoint")
    assert end.exponents.sum() == pytest.approx(end.divergence_mean, abs=1e-6)
    for bad in (2, 0, -1, 0.3, "x"):
        with pytest.raises(ParameterError, match="qr_every"):
            lyapunov_spectrum(params, settings, qr_every=bad)
    with pytest.raises(ParameterError, match="estimator"):
        lyapunov_spectrum(params, settings, estimator="mean")
    with pytest.raises(ParameterError, match="align_periods"):
        lyapunov_spectrum(params, settings, transient_periods=10, align_periods=20)
    for bad in (0, -1e-5, float("nan"), "x"):
        with pytest.raises(ParameterError, match="align_tol"):
            lyapunov_spectrum(params, settings, align_tol=bad)


def test_failure_is_a_value():
    params = RotorParameters(speed=6.9, e=0.353, mu=0.1)
    res = lyapunov_spectrum(params, SimulationSettings(periods=300, keep=100, max_steps=2000))
    assert res.status.startswith("failed:") and "max_steps" in res.status
    assert np.all(np.isnan(res.exponents))
    assert res.to_dict()["exponents"] == [None] * 4
