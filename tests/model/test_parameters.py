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


# ---------------------------------------------------------------- the Python API's misuse (issue 9 item 7)


@pytest.mark.parametrize(
    "kwargs, field, words",
    [
        (dict(periods=10**400), "periods", "<= 1e+08"),
        (dict(periods=10**8 + 1), "periods", "<= 1e+08"),
        (dict(periods=10**8, keep=10**7 + 1), "keep", "<= 1e+07"),
        (dict(periods="1e400"), "periods", "allowed"),
        (dict(samples_per_period=10**6 + 1), "samples_per_period", "<= 1e+06"),
        (dict(max_steps=10**12 + 1), "max_steps", "<= 1e+12"),
        (dict(max_steps=1e20), "max_steps", "<= 1e+12"),
        (dict(atol=10**400), "atol", "too large"),
        (dict(periods=True), "periods", "allowed"),
        (dict(periods=[1000]), "periods", "not a number"),
        (dict(x0=(1e307, 0, 0, 0)), "x0", "magnitude <= 1e+06"),
        (dict(x0=(0, 0, -1e6 * (1 + 1e-15), 0)), "x0", "magnitude <= 1e+06"),
        (dict(x0=(10**400, 0, 0, 0)), "x0", "allowed"),
    ],
)
def test_settings_have_upper_bounds_and_never_raise_anything_else(kwargs, field, words):
    with pytest.raises(ParameterError) as info:
        SimulationSettings(**kwargs)
    assert info.value.field == field and words in str(info.value)
    assert len(str(info.value)) < 300  # a 400-digit value is shortened, not echoed


def test_integral_values_of_integer_fields():
    s = SimulationSettings(periods="1e3", keep=100.0, samples_per_period=" 32 ", max_steps=1e9)
    assert (s.periods, s.keep, s.samples_per_period, s.max_steps) == (1000, 100, 32, 10**9)
    assert all(type(v) is int for v in (s.periods, s.keep, s.samples_per_period, s.max_steps))
    assert SimulationSettings(periods=10**8, keep=1, samples_per_period=10**6).periods == 10**8  # the bounds hold


def test_keep_defaults_to_at_most_the_periods():
    assert SimulationSettings().keep == 200
    assert SimulationSettings(periods=10).keep == 10
    assert SimulationSettings(periods=200).keep == 200
    assert SimulationSettings(periods=5000).keep == 200
    with pytest.raises(ParameterError) as info:
        SimulationSettings(periods=10, keep=20)
    assert info.value.field == "keep"
    # a keep never given follows a new periods; a keep given stays (and is checked)
    assert SimulationSettings().replace(periods=10).keep == 10
    assert SimulationSettings(periods=10).replace(periods=1000).keep == 200
    assert SimulationSettings(keep=50).replace(periods=100).keep == 50
    with pytest.raises(ParameterError) as info:
        SimulationSettings(keep=200).replace(periods=10)
    assert info.value.field == "keep"
    assert SimulationSettings(periods=10) == SimulationSettings(periods=10, keep=10)
    assert "keep_given" not in SimulationSettings().to_dict()


def test_replace_refuses_unknown_names():
    with pytest.raises(ParameterError) as info:
        SimulationSettings().replace(bogus=1)
    assert info.value.field == "bogus" and "periods" in str(info.value)
    with pytest.raises(ParameterError) as info:
        RotorParameters(speed=3.0).replace(sped=4.0)
    assert info.value.field == "sped"
    assert SimulationSettings().replace(periods=300).periods == 300


def test_the_kept_window_must_fit_in_memory(monkeypatch):
    from rotorrub.model import parameters

    monkeypatch.setattr(parameters, "machine_memory", lambda: 2**30)  # a 1 GiB machine
    # 1 GiB / (2 × 5 float64 per sample) = 13 421 772 samples
    SimulationSettings(periods=3000, keep=3000, samples_per_period=4096)  # 12.3 M samples
    with pytest.raises(ParameterError) as info:
        SimulationSettings(periods=4000, keep=4000, samples_per_period=4096)  # 16.4 M samples
    assert info.value.field == "samples_per_period" and "1.0 GiB" in str(info.value)
    limit = 2**30 // parameters.BYTES_PER_SAMPLE
    assert f"{limit:.3g}" in str(info.value)


def test_the_machines_memory_is_read():
    have = __import__("rotorrub.model.parameters", fromlist=["machine_memory"]).machine_memory()
    assert have is None or have > 2**26


def test_simulate_refuses_objects_of_the_wrong_kind():
    from rotorrub import simulate

    with pytest.raises(ParameterError) as info:
        simulate(params={"speed": 3.0})
    assert info.value.field == "params" and "RotorParameters" in str(info.value)
    with pytest.raises(ParameterError) as info:
        simulate(RotorParameters(speed=3.0), settings={"periods": 10})
    assert info.value.field == "settings"
    with pytest.raises(ParameterError) as info:
        simulate(speed=3.0, periods=10**400)
    assert info.value.field == "periods"


def test_a_short_run_just_works():
    from rotorrub import simulate

    res = simulate(speed=6.9, periods=10)
    assert res.ok and res.settings.keep == 10 and res.poincare.shape == (10, 4)
