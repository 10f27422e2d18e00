"""The vector field against its complex form (MODEL.md §3), its oracle, and physics."""

import math

import numpy as np
import pytest

from rotorrub.model.field import divergence, rhs_complex, rhs_reference, rub_jacobian, rub_rhs
from rotorrub.model.parameters import RotorParameters

CASES = [
    dict(speed=6.9, e=0.353, mu=0.1),
    dict(speed=4.0, e=0.494, mu=0.3, friction="tanh", v_min=0.05),
    dict(speed=2.5, e=0.2, mu=0.0, g=0.3, R=1.7),
    dict(speed=3.0, e=0.494, mu=0.1, speed_rate=0.02, zeta=0.05, Jp=0.4, beta=3.0),
]


def random_states(rng, n=200):
    """States inside and outside contact, with slip speeds in and out of the ramp band."""
    radius = rng.uniform(0.2, 7.0, n)
    angle = rng.uniform(0, 2 * np.pi, n)
    vel = rng.normal(0, 3.0, (n, 2))
    return np.column_stack([radius * np.cos(angle), radius * np.sin(angle), vel])


@pytest.mark.parametrize("case", CASES)
def test_kernel_matches_complex_form_and_reference(case):
    params = RotorParameters(**case)
    p = params.pack()
    rng = np.random.default_rng(1)
    out = np.empty(4)
    for y in random_states(rng):
        t = rng.uniform(0, 500)
        rub_rhs(t, y, p, out)
        np.testing.assert_allclose(out, rhs_complex(t, y, params), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(out, rhs_reference(t, y, params), rtol=1e-12, atol=1e-12)


def test_unbalance_rotates_with_the_spin():
    """At rest and centred the only force is the unbalance m e Ω² (cos θ, sin θ) on (X, Y) = (φy, −φx)."""
    params = RotorParameters(speed=2.0, e=0.4, mu=0.0)
    p = params.pack()
    out = np.empty(4)
    for t in np.linspace(0, 3, 7):
        rub_rhs(t, np.zeros(4), p, out)
        fx, fy = out[3], -out[2]  # X'' = φy'', Y'' = −φx''
        theta = params.speed * t
        amp = params.m * params.e * params.speed**2
        assert fx == pytest.approx(amp * math.cos(theta), abs=1e-13)
        assert fy == pytest.approx(amp * math.sin(theta), abs=1e-13)


@pytest.mark.parametrize("law", ["ramp", "tanh"])
def test_friction_power_on_the_sliding_motion_is_never_positive(law):
    """The friction moment projected on the slip direction, times v_rel, is ≤ 0 (MODEL.md §3.2)."""
    with_friction = RotorParameters(speed=5.0, e=0.3, mu=0.25, friction=law)
    without = with_friction.replace(mu=0.0)
    rng = np.random.default_rng(7)
    a, b = np.empty(4), np.empty(4)
    powers = []
    for y in random_states(rng, 2000):
        x, yy, u, w = y
        r = math.hypot(x, yy)
        if r <= 1.0:
            continue
        rub_rhs(0.3, y, with_friction.pack(), a)
        rub_rhs(0.3, y, without.pack(), b)
        friction = a[2:] - b[2:]  # friction part of (φx'', φy'')
        tangent = np.array([-yy, x]) / r  # direction of increasing whirl angle in (φx, φy)
        v_rel = with_friction.R * with_friction.speed + (x * w - yy * u) / r
        power = float(friction @ tangent) * v_rel
        powers.append(power)
        g = 1 - 1 / r
        mus = 0.25 * (np.tanh(v_rel / 0.01) if law == "tanh" else np.clip(v_rel / 0.01, -1, 1))
        assert power == pytest.approx(-with_friction.beta * g * r * mus * v_rel, rel=1e-9, abs=1e-12)
    powers = np.array(powers)
    assert len(powers) > 500
    assert np.all(powers <= 0.0)
    assert np.mean(powers < 0) > 0.99


def test_divergence_is_the_trace_of_the_jacobian():
    params = RotorParameters(speed=6.9, e=0.353, mu=0.1, friction="tanh", v_min=0.5)
    p = params.pack()
    jac = np.empty((4, 4))
    rng = np.random.default_rng(3)
    for y in random_states(rng, 300):
        rub_jacobian(1.0, y, p, jac)
        assert divergence(1.0, y, p) == pytest.approx(np.trace(jac), rel=1e-12, abs=1e-14)
    # out of contact the divergence is exactly −4ζ
    assert divergence(0.0, np.array([0.1, 0.2, 1.0, 2.0]), p) == -4 * params.zeta


def test_contact_force_is_continuous_at_the_clearance():
    params = RotorParameters(speed=3.0, e=0.0, mu=0.1)
    p = params.pack()
    inside, outside = np.empty(4), np.empty(4)
    direction = np.array([0.6, 0.8])
    for eps in (1e-6, 1e-9):
        rub_rhs(0.0, np.r_[direction * (1 - eps), 0.3, -0.1], p, inside)
        rub_rhs(0.0, np.r_[direction * (1 + eps), 0.3, -0.1], p, outside)
        assert np.max(np.abs(inside - outside)) < 10 * eps
