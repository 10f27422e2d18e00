"""The built-in rotor as a Model (rotorrub.model.overhung): the same numbers through the interface.

Independent checks: the contact plane of docs/model.md §3, ``(X, Y) = (φy, −φx)``
with the spin from X to Y, so the unbalance response whirls forward; the slip
speed of the interface's definition ``R θ' + (x vy − y vx)/r`` equals the
paper's ``R θ' + (φx φy' − φy φx')/r``; the Campbell modes from the linear state
matrix are the roots of ``ω² ∓ Jp Ω ω − 1 = 0`` (ζ = 0) with forward and
backward whirl told apart at the contact.
"""

import pickle

import numpy as np
import pytest

from rotorrub import RotorParameters, SimulationSettings, simulate
from rotorrub.analysis.campbell import model_frequencies, natural_frequencies
from rotorrub.model import Contact, OverhungRotor, ParameterError, as_model

SHORT = SimulationSettings(periods=200, keep=40, samples_per_period=32)


def test_simulate_with_the_model_is_simulate_with_its_parameters_to_the_bit():
    params = RotorParameters(speed=6.9, e=0.353)
    a = simulate(params, SHORT)
    b = simulate(model=OverhungRotor(params), settings=SHORT)
    assert np.array_equal(a.y, b.y) and np.array_equal(a.t, b.t)
    assert b.params == params and a.r_max == b.r_max and a.contact_fraction == b.contact_fraction
    c = simulate(model=OverhungRotor.from_values(speed=3.0), settings=SHORT, speed=6.9, e=0.353)
    assert np.array_equal(a.y, c.y)


def test_contact_observables_follow_the_contact_plane_of_the_model():
    res = simulate(speed=6.9, e=0.353, periods=200, keep=40)
    (disc,) = res.contacts()
    y = res.y
    assert np.array_equal(disc.x, y[:, 1]) and np.array_equal(disc.y, -y[:, 0])
    assert np.array_equal(disc.r, res.r)
    p = res.params
    slip = p.R * p.speed + (disc.x * disc.vy - disc.y * disc.vx) / disc.r
    assert np.allclose(slip, disc.slip_speed, rtol=0, atol=1e-12)
    inside = disc.r > 1.0
    assert np.allclose(disc.normal_force[inside], p.beta * (disc.r[inside] - 1.0))
    assert np.all(disc.normal_force[~inside] == 0.0)
    # the built-in rule of docs/models.md "Validity": r ≤ 5, i.e. a penetration of at most 4 clearances
    assert res.model.contacts == (Contact("disc", 1.0, p.v_min, max_penetration=4.0),)


def test_unbalance_response_whirls_forward_in_the_contact_plane():
    from rotorrub.analysis.motion import whirl_speed

    res = simulate(speed=3.0, e=0.1, periods=300, keep=40)
    assert whirl_speed(res) == pytest.approx(3.0, rel=1e-3)  # +Ω: forward (the free vibration left is small)


@pytest.mark.parametrize("speed", [0.0, 2.0, 6.9])
def test_campbell_of_the_linear_state_matrix_is_the_closed_form(speed):
    model = OverhungRotor(RotorParameters(speed=1.0, zeta=0.0))
    fw, bw = natural_frequencies(speed, model.params.Jp, 1.0)
    modes = model_frequencies(model, speed)
    assert [m["frequency"] for m in modes] == pytest.approx(sorted([bw, fw]), rel=1e-12)
    if speed > 0:
        assert [m["whirl"] for m in modes] == ["backward", "forward"]


def test_lyapunov_through_the_model_is_the_one_through_the_parameters():
    from rotorrub.analysis.lyapunov import lyapunov_spectrum

    params = RotorParameters(speed=3.0)
    a = lyapunov_spectrum(params, SimulationSettings(periods=300, keep=100))
    b = lyapunov_spectrum(OverhungRotor(params), SimulationSettings(periods=300, keep=100))
    assert a.ok and np.array_equal(a.exponents, b.exponents) and np.array_equal(a.error, b.error)


def test_model_values_replace_and_pickle():
    m = OverhungRotor.from_values(speed=2.0)
    assert m.replace(mu=0.2).params.mu == 0.2 and m.n_states == 4
    assert pickle.loads(pickle.dumps(m)) == m
    with pytest.raises(ParameterError, match="^mu:"):
        m.replace(mu=-1)
    assert as_model(m.params) == m
    with pytest.raises(ParameterError, match="^model:"):
        as_model({"speed": 2.0})
