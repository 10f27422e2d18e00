"""Codim-2 curves (docs/maps.md) against closed forms and against one-parameter branches.

Closed forms are written here from /work/shared/MODEL.md (§2, §4), not taken from the code:
the rotating-frame equilibrium with contact satisfies |(k0 + β g + i(2ζΩ + β μ g))| r = m e Ω²,
g = 1 − 1/r, k0 = 1 − (1 − Jp)Ω²; without contact r = m e Ω² / |k0 + 2iζΩ|.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from rotorrub import RotorParameters
from rotorrub.continuation import continue_branch
from rotorrub.continuation.codim2 import both_ways, continue_special
from rotorrub.continuation.frame import to_fixed
from rotorrub.model.parameters import ParameterError

M, JP, BETA, ZETA = 0.9285, 0.143, 1.32, 0.01  # MODEL.md §2 defaults


def contact_e(speed):
    """ê at which the no-contact synchronous response reaches the clearance: m ê Ω² = |1 − (1 − Jp)Ω² + 2iζΩ|."""
    return abs(complex(1.0 - (1.0 - JP) * speed ** 2, 2.0 * ZETA * speed)) / (M * speed ** 2)


def e_of_radius(r, speed, mu):
    """ê of the synchronous full-rub equilibrium of radius r (the modulus of the equilibrium equation)."""
    g = 1.0 - 1.0 / r
    k0 = 1.0 - (1.0 - JP) * speed ** 2
    return r * math.hypot(k0 + BETA * g, 2.0 * ZETA * speed + BETA * mu * g) / (M * speed ** 2)


def fold_e(speed, mu=0.0):
    """The fold: the smallest ê over r > 1 of the equilibrium family at this speed (a numerical minimum)."""
    res = minimize_scalar(lambda r: e_of_radius(r, speed, mu), bounds=(1.0, 50.0), method="bounded",
                          options={"xatol": 1e-12})
    return res.fun


@pytest.fixture(scope="module")
def sync_mu0():
    return continue_branch(RotorParameters(speed=0.5, e=0.353, mu=0.0), vary="speed", to=2.0)


def test_contact_curve_closed_form_at_ten_speeds():
    branch = continue_branch(RotorParameters(speed=3.0, e=0.1, mu=0.0), vary="e", to=1.0)
    contact = branch.special_of("contact")[0]
    for speed in np.linspace(1.0, 8.0, 10):
        curve = continue_special(branch, contact, "speed", to=float(speed))
        assert curve.status == "ok", curve.reason
        end = curve.points[-1]
        assert end.second == pytest.approx(speed, abs=1e-12)
        assert abs(end.first - contact_e(speed)) < 1e-6
        assert end.r == pytest.approx(1.0, abs=1e-10)


@pytest.mark.parametrize("e", [0.05, 0.1, 0.2, 0.353, 0.5])
def test_fold_curve_against_the_scalar_fold_equation(sync_mu0, e):
    fold = sync_mu0.special_of("fold")[0]
    start = e == sync_mu0.params.e
    curve = continue_special(sync_mu0, fold, "e", to=0.4 if start else e)
    assert curve.status == "ok", curve.reason
    end = curve.points[0] if start else curve.points[-1]
    assert end.second == pytest.approx(e, abs=1e-12)
    speed = brentq(lambda om: fold_e(om) - e, 1.0815, 1.6449, xtol=1e-13)
    assert abs(end.first - speed) < 1e-6
    assert abs(fold_e(end.first) - e) < 1e-6


def test_fold_curve_exists_from_1_08_to_1_645_and_ends_on_the_contact_curve(sync_mu0):
    curve = both_ways(sync_mu0, sync_mu0.special_of("fold")[0], "e", 0.0, 1.0)
    ends = [s for s in curve.special if s.type == "end_at_boundary"]
    assert len(ends) == 2 and curve.status == "ok"
    low, high = sorted(s.first for s in ends)
    assert 1.07 < low < 1.09 and 1.64 < high < 1.65
    # the ends are where the contact curve's contact side has a zero eigenvalue (boundary_fold)
    branch = continue_branch(RotorParameters(speed=3.0, e=0.1, mu=0.0), vary="e", to=1.0)
    contact = both_ways(branch, branch.special_of("contact")[0], "speed", 0.5, 8.0)
    bf = sorted((s.second, s.first) for s in contact.special if s.type == "boundary_fold")
    assert len(bf) == 2
    for (om, e), end in zip(bf, sorted(ends, key=lambda s: s.first)):
        assert abs(om - end.first) < 1e-6 and abs(e - end.second) < 1e-6
        assert contact_e(om) == pytest.approx(e, abs=1e-9)


def test_hopf_curve_through_branch_hopf_points_and_its_codim2_points():
    b12 = continue_branch(RotorParameters(speed=1.2, e=0.494, mu=0.0), vary="mu", to=0.3)
    b13 = continue_branch(RotorParameters(speed=1.3, e=0.494, mu=0.0), vary="mu", to=0.3)
    hopf = b12.special_of("hopf")[0]
    curve = continue_special(b12, hopf, "speed", to=1.3)
    assert abs(curve.points[-1].first - b13.special_of("hopf")[0].value) < 1e-8
    whole = both_ways(b12, hopf, "speed", 0.5, 3.0)
    types = [s.type for s in whole.special]
    assert types.count("end_at_boundary") == 2 and "fold_hopf" in types
    # it ends where the synchronous whirl touches the stator at this ê (μ-independent): the contact speeds
    ends = sorted(s.second for s in whole.special if s.type == "end_at_boundary")
    e = 0.494
    for om in ends:
        assert contact_e(om) == pytest.approx(e, abs=1e-7)
    # fold–Hopf: the Hopf curve meets the fold curve of the same ê (in (speed, mu))
    fh = next(s for s in whole.special if s.type == "fold_hopf")
    bmu = continue_branch(RotorParameters(speed=0.5, e=e, mu=fh.first), vary="speed", to=2.0)
    assert abs(bmu.special_of("fold")[0].value - fh.second) < 1e-5


@pytest.fixture(scope="module")
def bw_01():
    return continue_branch(RotorParameters(speed=8.0, e=0.353, mu=0.1), start="orbit", vary="speed", to=1.0)


def test_grazing_curve_passes_through_branch_grazing_points(bw_01):
    grazing = bw_01.special_of("grazing")[0]
    x0 = to_fixed(0.0, np.array(bw_01.points[0].state), 8.0)  # a backward-whirl start for the other μ
    for mu in (0.05, 0.1, 0.2):
        branch = continue_branch(RotorParameters(speed=8.0, e=0.353, mu=mu), start="orbit", vary="speed", to=1.0,
                                 x0=x0)
        assert branch.status == "ok", branch.reason
        expected = branch.special_of("grazing")[0].value
        curve = continue_special(bw_01, grazing, "mu", to=mu) if mu != 0.1 else \
            continue_special(bw_01, grazing, "mu", to=0.11)
        assert curve.status == "ok", curve.reason
        point = curve.points[-1] if mu != 0.1 else curve.points[0]
        assert point.second == pytest.approx(mu, abs=1e-12)
        assert abs(point.first - expected) < 1e-5


def test_bad_input_names_the_field(sync_mu0):
    fold = sync_mu0.special_of("fold")[0]
    with pytest.raises(ParameterError, match="^and: "):
        continue_special(sync_mu0, fold, "speed")
    with pytest.raises(ParameterError, match="^vary: "):
        continue_special(sync_mu0, fold, "friction")
    with pytest.raises(ParameterError, match="^to: "):
        continue_special(sync_mu0, fold, "e", to=0.353)
    with pytest.raises(ParameterError, match="^special: "):
        continue_special(sync_mu0, "fold", "e")


def test_hopf_curve_ends_where_the_contact_curve_has_its_boundary_hopf():
    """(Ω, μ0) at ê = 0.353: the synchronous Hopf curve ends on r = 1 at the contact curve's boundary_hopf point."""
    column = continue_branch(RotorParameters(speed=1.2, e=0.353, mu=0.0), vary="mu", to=0.3)
    hopf = column.special_of("hopf")[0]
    curve = both_ways(column, hopf, "speed", 1.0, 8.0)
    ends = [s for s in curve.special if s.type == "end_at_boundary"]
    row = continue_branch(RotorParameters(speed=0.5, e=0.353, mu=0.01), vary="speed", to=2.0)
    upper = max(row.special_of("contact"), key=lambda s: s.value)
    contact = both_ways(row, upper, "mu", 0.0, 0.3)
    bh = [s for s in contact.special if s.type == "boundary_hopf"]
    assert len(bh) == 1
    assert any(abs(e.first - bh[0].second) < 1e-8 and abs(e.second - bh[0].first) < 1e-8 for e in ends)
    assert contact_e(bh[0].first) == pytest.approx(0.353, abs=1e-9)  # on the no-contact closed form


def test_curve_to_dataset_and_dict(sync_mu0):
    curve = continue_special(sync_mu0, sync_mu0.special_of("fold")[0], "e", to=0.4)
    ds = curve.to_dataset()
    assert ds["speed"].attrs["long_name"] and ds["e"].attrs["symbol"]
    assert ds.sizes["point"] == len(curve.points) and float(ds["e"][-1]) == pytest.approx(0.4, abs=1e-12)
    d = curve.to_dict()
    assert d["kind"] == "fold" and d["first"] == "speed" and d["second"] == "e" and len(d["points"]) == len(curve.points)


def test_backward_whirl_fold_curve_through_branch_folds_and_meets_the_grazing_curve(bw_01):
    """The existence boundary of the backward whirl in (Ω, μ0) at ê = 0.353: located folds pass through the fold
    of a one-parameter branch in μ0 at Ω = 7, and its grazing_fold is the grazing curve's (two computations)."""
    from rotorrub.continuation.codim2.orbit_fold import fold_orbit_curve

    column = continue_branch(RotorParameters(speed=8.0, e=0.353, mu=0.1), start="orbit", vary="mu", to=0.0,
                             max_points=200)
    fold = column.special_of("fold")[0]
    curve = fold_orbit_curve(column, fold, "speed", 2.0, 8.0, 0.5, box=(0.0, 0.3))
    at7 = next(p for p in curve.points if abs(p.second - 7.0) < 1e-12)
    b7 = continue_branch(RotorParameters(speed=7.0, e=0.353, mu=0.1), start="orbit", vary="mu", to=0.0,
                         max_points=200)
    assert abs(at7.first - b7.special_of("fold")[0].value) < 1e-5
    gf = [s for s in curve.special if s.type == "grazing_fold"]
    grazing = continue_special(bw_01, bw_01.special_of("grazing")[0], "mu", to=0.0, box=(1.0, 8.0))
    gg = [s for s in grazing.special if s.type == "grazing_fold"]
    assert len(gf) == 1 and len(gg) == 1
    assert abs(gf[0].second - gg[0].first) < 1e-3 and abs(gf[0].first - gg[0].second) < 1e-5
