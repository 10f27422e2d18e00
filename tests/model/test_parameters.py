"""Validation once at the boundary: every bad value is refused with its field named."""

import math

import pytest

from rotorrub.model.dimensional import DimensionalRotor, to_dimensional, to_nondimensional
from rotorrub.model.parameters import ParameterError, RotorParameters, SimulationSettings, parse_state


def test_defaults_are_the_papers_table_1():
    p = RotorParameters(speed=3.0)
    assert (p.m, p.Jp, p.beta, p.e, p.mu, p.zeta, p.g, p.R, p.v_min) == (0.9285, 0.143, 1.32, 0.494, 0.1, 0.01, 0.0, 1.0, 0.01)
    assert p.friction == "ramp"
    s = SimulationSettings()
    assert (s.periods, s.keep, s.samples_per_period, s.rtol, s.atol) == (1000, 200, 64, 1e-8, 1e-10)
    assert s.x0 == (0.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(speed=0.0), "speed"),
        (dict(speed=-1.0), "speed"),
        (dict(speed=float("nan")), "speed"),
        (dict(speed="fast"), "speed"),
        (dict(speed=3.0, e=float("inf")), "e"),
        (dict(speed=3.0, mu=-0.1), "mu"),
        (dict(speed=3.0, zeta=-0.01), "zeta"),
        (dict(speed=3.0, friction="coulomb"), "friction"),
        (dict(speed=3.0, v_min=0.0), "v_min"),
    ],
)
def test_bad_model_values_name_their_field(kwargs, field):
    with pytest.raises(ParameterError) as info:
        RotorParameters(**kwargs)
    assert info.value.field == field
    assert "allowed" in str(info.value)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(periods=10, keep=20), "keep"),
        (dict(rtol=-1e-8), "rtol"),
        (dict(atol=0.0), "atol"),
        (dict(periods=2.5), "periods"),
        (dict(samples_per_period=0), "samples_per_period"),
        (dict(x0="1,2,3"), "x0"),
        (dict(x0="1,2,3,nan"), "x0"),
        (dict(x0="a,b,c,d"), "x0"),
    ],
)
def test_bad_settings_name_their_field(kwargs, field):
    with pytest.raises(ParameterError) as info:
        SimulationSettings(**kwargs)
    assert info.value.field == field


def test_state_parsing():
    assert parse_state("1, 2,3,4") == (1.0, 2.0, 3.0, 4.0)
    assert parse_state([0, 0, 0.5, 0]) == (0.0, 0.0, 0.5, 0.0)


def test_dimensional_round_trip():
    rotor = DimensionalRotor(m=2.5, Jt=0.01, Jp=0.004, a=0.3, b=0.35, c=4e-4, e=1.2e-4, k_phi=2.0e4,
                             k_s=3.0e5, D=0.8, speed=400.0, g=9.81, contact_radius=0.02)
    nd = to_nondimensional(rotor, mu=0.1)
    js = rotor.Jt + rotor.a**2 * rotor.m
    wn = math.sqrt(rotor.k_phi / js)
    cstar = rotor.c * rotor.a / rotor.b
    # the formulas of the paper's Eq. (1)–(2), written out independently
    assert nd.m == pytest.approx(rotor.m * rotor.a**2 / js)
    assert nd.Jp == pytest.approx(rotor.Jp / js)
    assert nd.beta == pytest.approx(rotor.k_s / (rotor.k_phi / rotor.b**2))
    assert nd.e == pytest.approx(rotor.e / cstar)
    assert nd.zeta == pytest.approx(rotor.D / (2 * js * wn))
    assert nd.g == pytest.approx(rotor.g / (cstar * wn**2))
    assert nd.speed == pytest.approx(rotor.speed / wn)
    assert nd.R == pytest.approx(rotor.contact_radius / rotor.c)
    back = to_dimensional(nd, a=rotor.a, b=rotor.b, c=rotor.c, k_phi=rotor.k_phi, Js=js)
    for key, value in rotor.to_dict().items():
        assert getattr(back, key) == pytest.approx(value, rel=1e-12), key


def test_dimensional_inputs_are_checked():
    with pytest.raises(ParameterError) as info:
        DimensionalRotor(m=-1, Jt=0.01, Jp=0.004, a=0.3, b=0.35, c=4e-4, e=0, k_phi=2e4, k_s=0, D=0, speed=1)
    assert info.value.field == "m"
