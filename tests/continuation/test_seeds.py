"""Branches started from a dry-whip seed, and the names of special points (docs/continuation.md §4.4, docs/dry-whip.md)."""

import math

import numpy as np
import pytest

from rotorrub import RotorParameters
from rotorrub.continuation import continue_branch
from rotorrub.continuation.api import branch_from_options
from rotorrub.continuation.branch import Branch, BranchPoint, SpecialPoint, name_special_points
from rotorrub.continuation.seeds import builtin_seed, is_dry_whip, parse_start
from rotorrub.model.parameters import ParameterError
from rotorrub.vocabulary import Motion


def test_parse_start():
    assert parse_start("orbit") == ("orbit", None)
    assert parse_start("dry-whip") == ("dry-whip", None)
    assert parse_start("dry-whip:3") == ("dry-whip", 3)
    for bad in ("hopf", "dry-whip:0", "dry-whip:x"):
        with pytest.raises(ParameterError) as exc:
            parse_start(bad)
        assert exc.value.field == "from"
    assert is_dry_whip(" dry-whip:2") and not is_dry_whip("0,0,0,0") and not is_dry_whip(None)


def test_builtin_dry_whip_branch_is_the_known_backward_whirl():
    """ê = 0.353, μ = 0.1, Ω = 6.9: from Black's seed to the full-annular backward whirl, with its stability.

    Independent of the seed: the orbit the run from rest lands on (docs/continuation.md §4.5) is the same
    orbit (r_min, r_max to 1e-6), and its Floquet exponents are the fixed-frame Lyapunov exponents
    (0, −0.0578, −0.0691, −0.0691) of docs/continuation.md §4.2.
    """
    params = RotorParameters(speed=6.9, e=0.353, mu=0.1)
    seed = np.array(builtin_seed(params))
    assert np.hypot(seed[0], seed[1]) == pytest.approx(6.609, abs=1e-3)  # the family's rolling radius (docs/dry-whip.md)
    bw = branch_from_options({"speed": 6.9, "e": 0.353, "mu": 0.1, "start": "dry-whip", "to": 6.8, "max_points": 30})
    rest = continue_branch(params, start="orbit", vary="speed", to=6.8, max_points=30)
    assert bw.status == "ok" and bw.kind == "periodic_orbit"
    first = bw.points[0]
    assert first.motion is Motion.FULL_RUB_BACKWARD and first.stable and first.whirl_speed < 0
    assert first.r_min == pytest.approx(rest.points[0].r_min, rel=1e-6)
    assert first.r_max == pytest.approx(rest.points[0].r_max, rel=1e-6)
    assert first.exponents == pytest.approx((0.0, -0.0578, -0.0691, -0.0691), abs=1e-3)
    assert [iv.stable for iv in bw.intervals()] == [True]


def test_dry_whip_start_and_x0_together_is_refused():
    with pytest.raises(ParameterError) as exc:
        branch_from_options({"speed": 6.9, "e": 0.353, "mu": 0.1, "start": "dry-whip", "x0": "1,0,0,0"})
    assert exc.value.field == "x0"


def _pt(value, r_min, r_max, stable, rho):
    return BranchPoint(value=value, state=(0.0,) * 4, r_min=r_min, r_max=r_max, stable=stable, exponents=(0.0,) * 4,
                       period=1.0, motion=Motion.NO_CONTACT if r_max <= 1 else Motion.BOUNCING if r_min <= 1
                       else Motion.FULL_RUB_FORWARD, whirl_speed=1.0, frequencies=(), multipliers=(rho, 0.1))


def _sp(kind, value):
    return SpecialPoint(kind, value, 1.0, 0.5, (0.0,) * 4, 1.0, "")


def test_a_stability_jump_at_contact_is_nonsmooth_not_neimark_sacker():
    """The issue's case: |ρ| 0.952 → 1.676 between two points that bracket r_max = clearance."""
    b = Branch(parameter="speed", kind="periodic_orbit", params=None)
    b.points = [_pt(1.0, 0.5, 0.9, True, 0.95), _pt(1.1, 0.5, 0.99, True, 0.952), _pt(1.2, 0.6, 1.1, False, 1.676),
                _pt(1.3, 1.05, 1.2, False, 1.7)]
    b.special = [_sp("contact", 1.15), _sp("neimark_sacker", 1.1500001), _sp("grazing", 1.25)]
    b.special = name_special_points(b, 1.0)
    kinds = [s.type for s in b.special]
    assert kinds == ["contact", "nonsmooth", "grazing"]
    ns = b.special[1]
    assert ns.value == 1.15 and "0.952" in ns.detail and "1.676" in ns.detail and "loss" in ns.detail
    assert b.special[0].detail.startswith("contact onset")
    assert b.special[2].detail.startswith("grazing: r_min reaches the clearance, bouncing becomes full annular rub")
    ivs = b.intervals()
    assert [(iv.low, iv.high, iv.stable, iv.motion) for iv in ivs] == [
        (1.0, 1.15, True, Motion.NO_CONTACT), (1.15, 1.25, False, Motion.BOUNCING),
        (1.25, 1.3, False, Motion.FULL_RUB_FORWARD)]


def test_lift_off_and_intervals_without_gaps():
    b = Branch(parameter="speed", kind="periodic_orbit", params=None)
    b.points = [_pt(2.0, 0.5, 1.2, True, 0.9), _pt(1.9, 0.5, 0.9, True, 0.9), _pt(1.8, 0.5, 0.8, False, 1.2)]
    b.special = [_sp("contact", 1.95)]
    b.special = name_special_points(b, 1.0)
    assert [s.type for s in b.special] == ["contact"]
    assert b.special[0].detail.startswith("lift-off")
    ivs = b.intervals()  # no located point for the last change: cut at the middle of the step, no gap
    assert [(iv.low, iv.high) for iv in ivs] == [(1.95, 2.0), (pytest.approx(1.85), 1.95), (1.8, pytest.approx(1.85))]


def _contact_speed(e=0.353, m=0.9285, zeta=0.01, jp=0.143):
    """Where the no-contact synchronous whirl reaches r = 1 (docs/model.md §4): m e Ω² = |1 − (1 − Jp)Ω² + 2iζΩ|."""
    from scipy.optimize import brentq

    return brentq(lambda w: m * e * w * w - abs(1 - (1 - jp) * w * w + 2j * zeta * w), 0.5, 1.0, xtol=1e-14)


def test_matrices_model_branch_names_its_nonsmooth_loss_of_stability():
    """The overhung rotor as matrices, Ω 0.85 → 1: the synchronous circle touches the stator and loses stability there.

    The contact is the closed form's (0.91900), the largest multiplier jumps across 1 between the two points
    around it, and the change is a ``nonsmooth`` point, with no Neimark–Sacker point and no gap in the intervals.
    """
    from pathlib import Path

    from rotorrub.continuation.stroboscopic import model_branch
    from rotorrub.model.files import load_model

    model = load_model(Path(__file__).resolve().parents[2] / "examples" / "overhung-as-matrices.toml")
    b = model_branch(model.replace(speed=0.85), vary="speed", to=1.0, max_points=40)
    assert b.status == "ok"
    kinds = [s.type for s in b.special]
    assert "nonsmooth" in kinds and "contact" in kinds and "neimark_sacker" not in kinds
    contact = b.special_of("contact")[0]
    assert contact.value == pytest.approx(_contact_speed(), abs=1e-5)
    assert b.special_of("nonsmooth")[0].value == contact.value
    below = [p for p in b.points if p.value < contact.value]
    above = [p for p in b.points if p.value > contact.value]
    assert all(p.stable and max(abs(m) for m in p.multipliers) < 1 for p in below)
    assert all(not p.stable and max(abs(m) for m in p.multipliers) > 1 for p in above)
    ivs = b.intervals()
    assert all(math.isclose(a.high, c.low) for a, c in zip(ivs, ivs[1:]))
    assert [(iv.stable, iv.motion) for iv in ivs] == [(True, Motion.NO_CONTACT), (False, Motion.FULL_RUB_FORWARD)]


@pytest.mark.ross
def test_ross_forward_orbit_loses_stability_at_contact_nonsmooth():
    """Issue 23: on examples/ross-rub-node12.toml's forward orbit the largest multiplier jumps from 0.952
    (1203 rpm) to 1.676 (1204.5 rpm) where r_max reaches the clearance: a ``nonsmooth`` point there, not
    Neimark–Sacker, and the intervals meet at it."""
    pytest.importorskip("ross")
    from pathlib import Path

    from rotorrub.continuation.palc import ContinuationSettings
    from rotorrub.continuation.stroboscopic import model_branch
    from rotorrub.model.files import load_model

    model = load_model(Path(__file__).resolve().parents[2] / "examples" / "ross-rub-node12.toml")
    start, to = model.replace(speed="1200 rpm"), model.replace(speed="1206 rpm").speed
    rpm = 60.0 / (2.0 * math.pi * model.scales.time_s)
    step = ContinuationSettings(ds=5e-4, ds_min=1e-7, ds_max=5e-4, tol=1e-8, max_iter=8, locate_tol=1e-7, max_locate=40)
    b = model_branch(start, vary="speed", to=to, max_points=80, settings=step)
    assert b.status == "ok"
    assert [s.type for s in b.special] == ["contact", "nonsmooth"]
    contact = b.special[0].value * rpm
    assert 1203.0 < contact < 1204.5
    c = float(model.contacts[0].clearance)
    for p in b.points:
        rho = max(abs(m) for m in p.multipliers)
        if p.value * rpm < contact:
            assert p.r_max < c and p.stable and rho < 0.96
        else:
            assert p.r_max > c and not p.stable and rho > 1.3
    ivs = b.intervals()
    assert [(iv.stable, iv.name) for iv in ivs] == [(True, "forward whirl without contact"),
                                                    (False, "bouncing forward whirl")]
    assert ivs[0].high == ivs[1].low == b.special[0].value
