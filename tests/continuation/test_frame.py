"""The rotating-frame field against the fixed-frame model it is derived from (docs/continuation.md §1)."""

import numpy as np
import pytest

from rotorrub.continuation.frame import (
    MODE_BAND,
    MODE_FREE,
    MODE_SLIP_NEG,
    MODE_SLIP_POS,
    check_rotating,
    rotating_branch_jacobian,
    rotating_branch_rhs,
    rotating_rhs,
    rotating_tangent_rhs,
    to_fixed,
    to_rotating,
)
from rotorrub.model.field import rhs_complex, rhs_reference
from rotorrub.model.parameters import ParameterError, RotorParameters, SimulationSettings
from rotorrub.solver.integrator import integrate
from rotorrub.solver.simulate import run_point


def _rot(s, p):
    out = np.zeros(4)
    rotating_rhs(0.0, np.asarray(s, dtype=float), p.pack(), out)
    return out


@pytest.mark.parametrize("friction", ["ramp", "tanh"])
def test_rotating_field_is_the_fixed_field_seen_from_the_turning_frame(friction):
    """d/dτ of to_rotating(τ, y(τ)) along the fixed-frame field (the NumPy oracle) equals the rotating field."""
    params = RotorParameters(speed=2.3, e=0.4, mu=0.1, friction=friction, v_min=0.5)
    rng = np.random.default_rng(1)
    for _ in range(20):
        s = rng.normal(size=4) * 1.5
        t = rng.uniform(0.0, 5.0)
        y = to_fixed(t, s, params.speed)
        np.testing.assert_allclose(to_rotating(t, y, params.speed), s, atol=1e-13)
        h = 1e-5
        f = rhs_reference(t, y, params)
        np.testing.assert_allclose(rhs_complex(t, y, params), f, atol=1e-12)
        # d/dτ to_rotating(τ, y(τ)) = ∂_τ (at fixed y) + the linear map of τ applied to y' = f
        dt = (to_rotating(t + h, y, params.speed) - to_rotating(t - h, y, params.speed)) / (2 * h)
        ds = dt + to_rotating(t, f, params.speed)  # to_rotating is linear in y at fixed τ
        np.testing.assert_allclose(_rot(s, params), ds, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize(
    "state, mode",
    [
        ((0.3, -0.4, 0.1, 0.2), MODE_FREE),
        ((1.2, -0.9, 0.4, 0.3), MODE_SLIP_POS),
        ((1.5, 0.2, 0.0, -6.0), MODE_SLIP_NEG),
        # v_rel = R Ω + Ω r + (x w − y u)/r = 2 + 3 + w: inside the band (|v| < 0.05) at w = −4.99
        ((1.5, 0.0, 0.0, -5.0 + 0.01), MODE_BAND),
    ],
)
def test_analytic_jacobian_matches_finite_differences(state, mode):
    p = RotorParameters(speed=2.0, e=0.4, mu=0.1, v_min=0.05).pack()
    s = np.array(state, dtype=float)
    jac = np.zeros((4, 4))
    region = rotating_branch_jacobian(s, p, mode, jac)
    assert region == mode
    num = np.zeros((4, 4))
    for k in range(4):
        d = np.zeros(4)
        d[k] = 1e-6
        a, b = np.zeros(4), np.zeros(4)
        rotating_branch_rhs(0.0, s + d, p, mode, a)
        rotating_branch_rhs(0.0, s - d, p, mode, b)
        num[:, k] = (a - b) / 2e-6
    np.testing.assert_allclose(jac, num, atol=1e-7)


def test_tangent_system_is_the_jacobian_times_the_matrix():
    p = RotorParameters(speed=3.0, e=0.5, mu=0.1).pack()
    s = np.array([1.1, 0.7, -0.3, 0.5])
    phi = np.random.default_rng(2).normal(size=(4, 4))
    y = np.concatenate([s, phi.T.ravel()])
    out = np.zeros(20)
    rotating_tangent_rhs(0.0, y, p, out)
    jac = np.zeros((4, 4))
    rotating_branch_jacobian(s, p, -1, jac)
    np.testing.assert_allclose(out[:4], _rot(s, RotorParameters(speed=3.0, e=0.5, mu=0.1)))
    np.testing.assert_allclose(out[4:].reshape(4, 4).T, jac @ phi, atol=1e-14)


@pytest.mark.parametrize("speed, e, x0", [(6.9, 0.353, (0.0, 6.0, 0.0, 0.0)), (3.0, 0.494, (0.0, 0.0, 0.0, 0.0))])
def test_integrating_in_the_rotating_frame_and_turning_back_equals_the_fixed_frame_run(speed, e, x0):
    """The rotating-frame flow (through contact and the friction band) is the fixed-frame one, turned."""
    params = RotorParameters(speed=speed, e=e, mu=0.1)
    settings = SimulationSettings(periods=20, keep=20, samples_per_period=16, rtol=1e-11, atol=1e-13, x0=x0)
    fixed = run_point(params, settings)
    assert fixed.ok
    s0 = to_rotating(0.0, np.array(x0), speed)
    out = np.zeros((len(fixed.t), 4))
    stats = np.zeros(3, dtype=np.int64)
    status, _, _ = integrate(rotating_rhs, 0.0, s0, fixed.t, params.pack(), 1e-11, 1e-13, 0.0, 10_000_000, out, stats)
    assert status == 0
    back = to_fixed(fixed.t, out, speed)
    scale = np.max(np.abs(fixed.y))
    assert np.max(np.abs(back - fixed.y)) < 1e-7 * scale


def test_a_model_that_is_not_rotation_invariant_is_refused():
    with pytest.raises(ParameterError, match="^g: "):
        check_rotating(RotorParameters(speed=2.0, g=0.1))
    with pytest.raises(ParameterError, match="^speed_rate: "):
        check_rotating(RotorParameters(speed=2.0, speed_rate=0.01))
