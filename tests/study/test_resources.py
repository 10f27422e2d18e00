"""Sizes refused before work (issue 24): the bounds of study/resources.py at their edges, by hand."""

from __future__ import annotations

import pytest

from rotorrub.model.parameters import ParameterError
from rotorrub.study.resources import (
    MAX_BASIN_STARTS,
    MAX_BRANCHES,
    MAX_TANGENT,
    check_basin_size,
    check_branch_count,
    check_tangent,
    tangent_entries,
)


def test_the_tangent_system_of_n_states_is_n_plus_n_squared_plus_one():
    assert tangent_entries(4) == 21 and tangent_entries(8) == 73  # the built-in, examples/jeffcott.py


def test_a_full_spectrum_is_bounded_by_states_times_exponents():
    assert MAX_TANGENT == 500 * 500
    assert check_tangent(500) == 500
    with pytest.raises(ParameterError, match=r"^lyapunov: a model of 501 states has 501 exponents: its tangent "
                                             r"system holds 251,503 entries"):
        check_tangent(501)
    with pytest.raises(ParameterError, match=r"^analysis\.lyapunov: a model of 4,000 states"):
        check_tangent(4000, "analysis.lyapunov")


def test_a_basin_is_bounded_by_its_starts_before_any_axis_is_made():
    assert check_basin_size("x:-1:1:2000", "y:-1:1:2000", 8) == MAX_BASIN_STARTS
    with pytest.raises(ParameterError, match=r"^y: got a 2001 x 2000 grid \(4,002,000 starts\)"):
        check_basin_size("x:-1:1:2001", "y:-1:1:2000", 8)
    with pytest.raises(ParameterError, match=r"^y: got a 1000000000000 x 2 grid"):
        check_basin_size("x:-1:1:1e12", "y:-1:1:2", 8)  # would be a 8 TB linspace
    assert check_basin_size("x:-1:1", "y:-1:1:3", 8) == 0  # not the axis form: its parser says why


def test_a_continuation_study_is_bounded_by_its_branches():
    assert check_branch_count([100, 50], 2) == MAX_BRANCHES
    assert check_branch_count([], 3) == 3
    with pytest.raises(ParameterError, match=r"^grid: got 10,002 branches \(3334 x 3 grid points × 1 continuation"):
        check_branch_count([3334, 3], 1)
