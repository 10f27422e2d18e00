"""The existence scan of the backward whirl (transients/whirl_scan.py, docs/dry-whip.md)."""

import math
from pathlib import Path

import numpy as np
import pytest

from rotorrub.model import OverhungRotor, load_model
from rotorrub.model.parameters import ParameterError
from rotorrub.transients import whirl_scan as ws

ROOT = Path(__file__).resolve().parents[2]


def test_end_classes():
    assert ws.end_class({"motion": "full_rub_backward", "backward_kind": "rolling"}) == "backward_rolling"
    assert ws.end_class({"motion": "full_rub_backward", "backward_kind": "sliding"}) == "backward_slipping"
    assert ws.end_class({"motion": "full_rub_forward"}) == "forward_rub"
    assert ws.end_class({"motion": "bouncing"}) == "bouncing"
    assert ws.end_class({"motion": "no_contact"}) == "no_contact"
    assert ws.end_class({"motion": None}) == "failed"


def test_settled_means_two_blocks_agree():
    a = {"motion": "full_rub_backward", "r_min": 5.80, "r_max": 6.60, "whirl_speed": -1.04}
    assert ws._same(a, dict(a, r_max=6.65), 1.0, 6.9, 0.02)  # 0.05 < 0.02 × 6.65
    assert not ws._same(a, dict(a, r_max=6.80), 1.0, 6.9, 0.02)
    assert not ws._same(a, dict(a, motion="bouncing"), 1.0, 6.9, 0.02)
    assert not ws._same(a, dict(a, whirl_speed=-1.10), 1.0, 6.9, 0.02)
    with pytest.raises(ParameterError, match="max_periods"):
        ws.ScanSettings(first=100, block=50, max_periods=120)
    with pytest.raises(ParameterError, match="tol"):
        ws.ScanSettings(tol=0.0)
    with pytest.raises(ParameterError, match="block"):
        ws.ScanSettings(block=0)


def test_builtin_scan_finds_the_backward_whirl_that_rest_also_reaches():
    """Ω = 6.9, ê = 0.353, μ = 0.1: from the seed and from rest the full annular backward rub (README: r 5.83–6.64)."""
    model = OverhungRotor.from_values(speed=6.9, e=0.353, mu=0.1)
    out = ws.existence_scan(model, [6.9], from_rest=True, settings=ws.ScanSettings(max_periods=1000))
    seed, rest = out["rows"]
    assert seed["start"] == "family 1" and rest["start"] == "rest"
    for row in (seed, rest):
        assert row["settled"] and row["end"]["class"].startswith("backward")
        assert row["end"]["whirl_frequency"] == pytest.approx(-1.04, abs=0.02)
        assert 5.7 < row["end"]["r_min"] < row["end"]["r_max"] < 6.8
    # the force is β × penetration; the whirl speed is the mean of the backward whirl
    assert seed["end"]["force_max"] == pytest.approx(1.32 * seed["end"]["penetration_max"], rel=1e-6)
    assert out["summary"]["backward_speeds"] == [6.9]
    assert "blocks of 50" in out["criterion"]


def test_without_friction_no_backward_whirl_persists():
    """μ = 0: rolling needs μ_needed = 2ζ|ω|/(β(1 − 1/r)) > 0, so no seed survives (docs/model.md §4)."""
    model = OverhungRotor.from_values(speed=6.9, e=0.353, mu=0.0)
    empty = ws.existence_scan(model, [6.9])  # default: families that roll — none
    assert empty["rows"][0]["start"] is None and "no family rolls" in empty["rows"][0]["end"]["status"]
    out = ws.existence_scan(model, [6.9], families="all", settings=ws.ScanSettings(max_periods=1500))
    (row,) = out["rows"]
    assert row["family"]["mu_needed"] > 0.0 and not row["family"]["rolls"]
    assert not row["end"]["class"].startswith("backward")
    assert out["summary"]["backward_speeds"] == []


def test_scan_in_si_on_the_matrices_model():
    """The built-in as matrices, read as SI: rpm, Hz, µm and N are the model units times the scales."""
    model = load_model(ROOT / "examples" / "overhung-as-matrices.toml")
    rows = []
    out = ws.existence_scan(model, [6.9], progress=rows.append)
    assert rows == out["rows"]
    (row,) = out["rows"]
    end = row["end"]
    assert row["speed_rpm"] == pytest.approx(6.9 * 30 / math.pi)
    assert end["class"].startswith("backward") and row["settled"]
    assert end["whirl_frequency_hz"] == pytest.approx(end["whirl_frequency"] / (2 * math.pi))
    assert end["r_max_um"] == pytest.approx(end["r_max"] * 1e6)
    assert end["force_mean_N"] == pytest.approx(end["force_mean"])
    assert out["summary"]["backward_rpm"] == [row["speed_rpm"]]


def test_bad_scan_input():
    model = OverhungRotor.from_values(speed=6.9)
    with pytest.raises(ParameterError, match="speeds"):
        ws.existence_scan(model, [-1.0])
    with pytest.raises(ParameterError, match="families"):
        ws.existence_scan(model, [6.9], families="some")
    assert np.isfinite(ws.ScanSettings().simulation(100).rtol)
