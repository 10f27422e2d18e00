"""Bounded resources, checked before any work: hostile study values get a range and a message, never a traceback."""

from __future__ import annotations

import math
import time

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rotorrub.model.parameters import ParameterError
from rotorrub.study.resources import estimate_resources
from rotorrub.study.spec import LIMITS, load_study, parse_study
from rotorrub.study.store import ResourceError, ResultStore

BASE = {"parameters": {"e": 0.353}, "grid": {"speed": [5.0, 6.0]},
        "settings": {"periods": 30, "keep": 10, "samples_per_period": 16}}


def _with(section: str, key: str, value):
    data = {k: dict(v) for k, v in BASE.items()}
    data.setdefault(section, {})[key] = value
    if section == "initial" and key in ("starts", "radius", "velocity"):
        data["initial"]["strategy"] = "multi-start"
    return data


HOSTILE = [
    ("initial", "starts", 10**8, "initial.starts"),
    ("analysis", "peaks", 10**8, "analysis.peaks"),
    ("settings", "max_steps", 1e20, "settings.max_steps"),
    ("settings", "max_steps", 10**20, "settings.max_steps"),
    ("settings", "periods", int("9" * 400), "settings.periods"),
    ("settings", "keep", int("9" * 400), "settings.keep"),
    ("settings", "samples_per_period", 10**400, "settings.samples_per_period"),
    ("study", "seed", 10**400, "study.seed"),
    ("execution", "batch", 10**30, "execution.batch"),
    ("initial", "x0", [1e307, 0.0, 0.0, 0.0], "initial.x0"),
    ("initial", "radius", 1e300, "initial.radius"),
]


@pytest.mark.parametrize("section, key, value, field", HOSTILE, ids=[h[3] + "=" + str(h[2])[:12] for h in HOSTILE])
def test_hostile_values_are_refused_naming_the_dotted_key(section, key, value, field):
    with pytest.raises(ParameterError) as err:
        parse_study(_with(section, key, value))
    assert err.value.field == field and "allowed" in str(err.value)
    assert len(str(err.value)) < 300  # a 400-digit number is not echoed in full


def test_the_grid_size_is_bounded_before_any_value_is_made():
    for spec in ({"start": 1.0, "stop": 8.0, "num": 10**11}, {"start": 1.0, "stop": 8.0, "step": 1e-12}):
        t0 = time.perf_counter()
        with pytest.raises(ParameterError) as err:
            parse_study({**BASE, "grid": {"speed": spec}})
        assert time.perf_counter() - t0 < 1.0
        assert err.value.field.startswith("grid.speed") and "at most" in str(err.value)
    # two axes each within bounds whose product is not: refused from the sizes alone
    with pytest.raises(ParameterError, match="points; allowed: at most") as err:
        parse_study({**BASE, "grid": {"speed": {"start": 1.0, "stop": 8.0, "num": 10**6},
                                      "mu": {"start": 0.0, "stop": 1.0, "num": 10**6}}})
    assert err.value.field == "grid"


def test_a_huge_spectrum_axis_is_refused_without_overflow():
    with pytest.raises(ParameterError) as err:
        parse_study(_with("analysis", "fmax", 1e308) | {"analysis": {"fmax": 1e308, "frequency_step": 1e-10}})
    assert err.value.field == "analysis.frequency_step" and "bins" in str(err.value)


def test_ten_million_points_are_planned_from_the_shape_and_refused_by_the_store_estimate(tmp_path, monkeypatch):
    import rotorrub.study.resources as resources

    t0 = time.perf_counter()
    study = parse_study({**BASE, "grid": {"speed": {"start": 1.0, "stop": 8.0, "num": 10**7}},
                         "settings": {"periods": 1000, "keep": 200}})
    est = estimate_resources(study)
    assert study.size == 10**7 and time.perf_counter() - t0 < 30  # about 2 s: the values, nothing per point
    # poincare alone: 200 sections x 4 states x 8 bytes per point, the spectrum 401 float32 bins
    assert est.store_bytes >= 10**7 * (200 * 4 * 8 + 401 * 4)
    monkeypatch.setattr(resources, "free_disk", lambda path: 64e9)  # a 64 GB disk
    with pytest.raises(ResourceError, match="grid: the store would take up to") as err:
        ResultStore.open(tmp_path / "huge.zarr", study)
    assert "64 GB free" in str(err.value)
    assert not (tmp_path / "huge.zarr").exists()
    monkeypatch.setattr(resources, "free_disk", lambda path: 1e15)
    assert resources.check_resources(study, tmp_path / "huge.zarr", workers=1).points == 10**7


def test_a_run_too_large_for_memory_is_refused_before_it_starts(tmp_path):
    study = parse_study({**BASE, "settings": {"periods": 300, "keep": 200, "samples_per_period": 10**6}})
    with pytest.raises(ResourceError, match="settings.samples_per_period") as err:
        ResultStore.open(tmp_path / "s.zarr", study)
    assert "allowed" in str(err.value) and not (tmp_path / "s.zarr").exists()


def test_the_limits_themselves_are_accepted():
    for key, (low, high) in LIMITS.items():
        section, name = key.split(".")
        if section == "grid" or key == "analysis.bins":
            continue
        data = _with(section, name, high)
        if key == "settings.keep":
            data["settings"]["periods"] = high
        if key in ("settings.periods",):
            data["settings"]["keep"] = 10
        parse_study(data)  # the bound is inclusive: no error
    # the largest spectrum axis: fmax / frequency_step = 100000
    assert parse_study({**BASE, "analysis": {"fmax": 10.0, "frequency_step": 1e-4}}).analysis.frequency.size == 200_001


# every outcome of a hostile value is a Study or a ParameterError naming the key: never another exception
_numbers = st.one_of(
    st.integers(min_value=-(10**30), max_value=10**30),
    st.integers(min_value=10**300, max_value=10**400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 1e308, 1e-308, 5e-324, 2**63, 2**64, 10**19]),
    st.booleans(),
    st.text(max_size=5),
    st.lists(st.floats(allow_nan=False, width=32), max_size=5),
)
_KEYS = [("settings", "periods"), ("settings", "keep"), ("settings", "samples_per_period"),
         ("settings", "max_steps"), ("settings", "rtol"), ("settings", "atol"), ("analysis", "fmax"),
         ("analysis", "frequency_step"), ("analysis", "peaks"), ("initial", "starts"), ("initial", "radius"),
         ("initial", "velocity"), ("initial", "attractor_tol"), ("initial", "x0"), ("execution", "batch"),
         ("study", "seed")]


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(where=st.sampled_from(_KEYS), value=_numbers)
def test_any_value_is_a_study_or_a_message_naming_its_key(where, value):
    section, key = where
    try:
        study = parse_study(_with(section, key, value))
    except ParameterError as exc:
        assert exc.field.startswith(f"{section}.") or exc.field in ("settings.keep", "settings.periods"), exc.field
        return
    assert math.isfinite(study.size)


# sizes either small or beyond the limit: a valid ten-million-value axis takes seconds (tested once, above)
_steps = st.one_of(st.floats(0.01, 1e3), st.floats(-1e3, -0.01), st.floats(-1e-6, 1e-6),
                   st.sampled_from([0.0, math.nan, math.inf, -math.inf, 5e-324]), st.integers(-10, 10))


@settings(max_examples=150, deadline=None, derandomize=True, database=None)
@given(start=st.floats(-1e3, 1e3), stop=st.floats(-1e3, 1e3),
       num=st.one_of(st.integers(-5, 2000), st.integers(10**7 + 1, 10**12), st.floats()), step=_steps,
       by=st.sampled_from(["num", "step"]))
def test_any_range_is_a_grid_or_a_message(start, stop, num, step, by):
    spec = {"start": start, "stop": stop, by: num if by == "num" else step}
    try:
        study = parse_study({**BASE, "grid": {"mu": spec}, "parameters": {"speed": 5.0}})
    except ParameterError as exc:
        assert exc.field.startswith("grid"), exc.field
        return
    values = study.axis("mu").values
    assert len(values) <= LIMITS["grid.points"][1] and values[0] == start


def test_load_study_of_a_huge_file_value_is_quick(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('[grid]\nspeed = [5.0]\n[settings]\nperiods = ' + "9" * 400 + "\n")
    t0 = time.perf_counter()
    with pytest.raises(ParameterError) as err:
        load_study(path)
    assert err.value.field == "settings.periods" and time.perf_counter() - t0 < 1


def test_a_step_of_the_wrong_sign_is_refused_even_when_the_product_underflows():
    """(stop - start)·step underflows to -0.0 for 1.2e-167: the signs themselves are compared."""
    tiny = 1.1671962327168538e-167
    with pytest.raises(ParameterError) as err:
        parse_study({**BASE, "grid": {"mu": {"start": tiny, "stop": 0.0, "step": tiny}}, "parameters": {"speed": 5.0}})
    assert err.value.field == "grid.mu.step"
