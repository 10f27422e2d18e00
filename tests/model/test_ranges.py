"""The one range syntax (rotorrub.model.ranges, docs/units.md "Ranges"): step vs count, units, lists, refusals."""

from __future__ import annotations

import numpy as np
import pytest

from rotorrub.model.parameters import ParameterError
from rotorrub.model.ranges import parse_axis, parse_table, parse_values


def test_step_range_with_a_unit_includes_the_stop_and_reads_as_written():
    v = parse_values("1000:3000:25 rpm", "speeds")
    assert v.unit == "rpm" and len(v) == 81
    assert v.magnitudes[0] == 1000.0 and v.magnitudes[-1] == 3000.0
    np.testing.assert_array_equal(v.magnitudes, 1000.0 + 25.0 * np.arange(81))
    # each value the double written so: 1.45, not 1.0 + 9 * 0.05
    assert parse_values("1:8:0.05", "speeds").magnitudes[9] == 1.45


def test_count_range_is_marked_with_a_hash():
    v = parse_values("0:200:#41 um", "x")
    assert v.unit == "um" and len(v) == 41
    np.testing.assert_array_equal(v.magnitudes, 5.0 * np.arange(41))


def test_lists_and_single_values():
    assert parse_values("4,6.9", "speeds").magnitudes.tolist() == [4.0, 6.9]
    assert parse_values("4,6.9", "speeds").unit is None
    v = parse_values("1000, 1500 rpm", "speeds")
    assert v.magnitudes.tolist() == [1000.0, 1500.0] and v.unit == "rpm"
    assert v.quantities() == ["1000.0 rpm", "1500.0 rpm"]
    assert parse_values("1500 rpm", "speed").magnitudes.tolist() == [1500.0]


@pytest.mark.parametrize("text, words", [
    ("0:200:41 um", "ambiguous"),  # an integer step that misses the stop: maybe a count without its '#'
    ("0:2:41 rpm", "'0:2:#41 rpm'"),
    ("0:1:1.5 um", "ambiguous"),
    ("1 rpm, 2 um", "one unit"),
    ("1,2 rpm,3", "unit at the end"),
    ("a:b:c", "allowed"),
    ("1:2", "allowed"),
    ("2:1:0.5", "sign of stop - start"),
    ("0:1:#0", "an integer from 1"),
    ("", "allowed"),
])
def test_bad_or_ambiguous_ranges_are_refused_naming_the_field(text, words):
    with pytest.raises(ParameterError) as err:
        parse_values(text, "speeds")
    assert err.value.field == "speeds" and words in str(err.value)


def test_without_a_unit_the_old_step_form_keeps_its_meaning():
    assert parse_values("2.5:8:1", "speeds").magnitudes.tolist() == [2.5, 3.5, 4.5, 5.5, 6.5, 7.5]
    assert parse_values("2.5:3:10", "speeds").magnitudes.tolist() == [2.5]  # campbell --speeds always gave this


def test_study_tables_with_one_unit():
    v = parse_table({"start": "500 rpm", "stop": "2500 rpm", "step": "50 rpm"}, "grid.speed")
    assert v.unit == "rpm" and len(v) == 41 and v.magnitudes[-1] == 2500.0
    assert parse_table({"start": 1.0, "stop": 8.0, "step": 0.05}, "grid.speed").magnitudes[9] == 1.45
    with pytest.raises(ParameterError, match="one unit"):
        parse_table({"start": "500 rpm", "stop": 2500, "step": "50 rpm"}, "grid.speed")


def test_basin_axes_old_form_is_a_count_new_form_the_one_syntax():
    names = ("phi_x", "r0")
    name, v = parse_axis("phi_x:-2:2:5", names, "x")
    assert name == "phi_x" and v.magnitudes.tolist() == [-2.0, -1.0, 0.0, 1.0, 2.0]
    assert parse_axis("r0=0:2:#5", names, "x")[1].magnitudes.tolist() == [0.0, 0.5, 1.0, 1.5, 2.0]
    assert parse_axis("r0=0:2:0.5", names, "x")[1].magnitudes.tolist() == [0.0, 0.5, 1.0, 1.5, 2.0]
    with pytest.raises(ParameterError, match="ambiguous"):  # the old form with a unit: a count or a step?
        parse_axis("r0:0:200:41 um", names, "x")
    with pytest.raises(ParameterError, match="allowed: phi_x, r0"):
        parse_axis("zz=1:2:#3", names, "y")
