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
    assert set(out["summary"]["by_start"]) == {"family 1", "rest"}
    assert out["summary"]["by_start"]["rest"]["speeds"] == [6.9]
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


def test_a_rolling_whirl_slips_as_mu_needed_says():
    """An isotropic rotor on a stiff stator, R = 20: the run from the seed rolls, and its mean slip is the slip
    v = v_min μ_needed/μ at which the ramp law gives μ_needed: the friction the simulation uses is μ_needed."""
    from rotorrub.model.ndof import ContactSpec, UnbalanceSpec, build

    k, R, spin, mu, v_min = 50.0, 20.0, 1.0, 0.3, 0.01
    spec = ContactSpec((0, 1), clearance=1.0, stiffness=k, mu=mu, radius=R, v_min=v_min)
    G = 0.1 * np.array([[0.0, 1.0], [-1.0, 0.0]])
    model = build(np.eye(2), 0.04 * np.eye(2), G, np.eye(2), [spec], [UnbalanceSpec((0, 1), 0.05)], speed=spin)
    # closed form: (1 − w² − 0.1 Ω w) r + k (r − 1) = 0 with w = RΩ/r; μ_needed = 0.04 w r / (k (r − 1))
    from scipy.optimize import brentq

    r = brentq(lambda rr: (1 - (R * spin / rr) ** 2 - 0.1 * spin * R * spin / rr) * rr + k * (rr - 1), 1 + 1e-9, 1e3)
    need = 0.04 * (R * spin / r) * r / (k * (r - 1))
    out = ws.existence_scan(model, [spin], from_rest=True)
    seed, rest = out["rows"]
    assert seed["family"]["radius"] == pytest.approx(r, rel=1e-10)
    assert seed["family"]["mu_needed"] == pytest.approx(need, rel=1e-8)
    end = seed["end"]
    assert seed["settled"] and end["class"] == "backward_rolling"
    assert end["whirl_frequency"] == pytest.approx(-R * spin / r, rel=1e-3)
    assert end["r_min"] < r < end["r_max"] and end["r_max"] - end["r_min"] < 0.01 * r
    assert end["mean_slip"] == pytest.approx(v_min * need / mu, rel=1e-3)
    assert rest["end"]["class"] == "no_contact"  # from rest it never finds it


def test_bad_scan_input():
    model = OverhungRotor.from_values(speed=6.9)
    with pytest.raises(ParameterError, match="speeds"):
        ws.existence_scan(model, [-1.0])
    with pytest.raises(ParameterError, match="families"):
        ws.existence_scan(model, [6.9], families="some")
    assert np.isfinite(ws.ScanSettings().simulation(100).rtol)


# ---------------------------------------------------------------- the case (ROSS, ~20 s to load)


@pytest.fixture(scope="module")
def ross_800():
    pytest.importorskip("ross")
    model = load_model(ROOT / "examples" / "ross-rub-node12-mu03.toml")
    return model.replace(speed="800 rpm")


def _near(found, hz, scales):
    return min(found, key=lambda f: abs(f.frequency / (2 * math.pi * scales.time_s) - hz))


@pytest.mark.ross
def test_ross_family_against_the_full_matrices(ross_800):
    """The −113 Hz family of the 6-mode model against h_d of the full (M, C + ΩG, K) in SI, solved here."""
    from scipy.optimize import brentq

    from rotorrub.analysis import dry_whip as dw

    m = ross_800
    sc = m.scales
    fam = _near(dw.families(m), -113.0, sc)
    M, C, G, K = m.full
    ix, iy = m.contact_dofs[0]
    spin, R, k, c = 800 * math.pi / 30, 9.5e-3, 1.1e6, 79.5e-6
    E = np.zeros((M.shape[0], 2))
    E[ix, 0] = E[iy, 1] = 1.0

    def direct(w):
        H = E.T @ np.linalg.solve(K - w * w * M + 1j * w * (C + spin * G), E)
        return 1.0 / (0.5 * (H[0, 0] + H[1, 1] + 1j * (H[1, 0] - H[0, 1])))

    r_model = fam.radius * sc.length_m
    r = brentq(lambda rr: direct(-R * spin / rr).real * rr + k * (rr - c), 0.9 * r_model, 1.1 * r_model)
    w = -R * spin / r
    mu = -direct(w).imag * r / (k * (r - c))
    # six kept modes against all 204 dofs: the truncation error
    assert fam.frequency / sc.time_s == pytest.approx(w, rel=2e-3)
    assert r_model == pytest.approx(r, rel=2e-3)
    assert fam.normal_force * sc.force_N == pytest.approx(k * (r - c), rel=3e-3)
    assert fam.mu_needed == pytest.approx(mu, rel=0.05) and fam.rolls
    # the families whirling near the top of the six kept modes are flagged as truncation-sensitive
    top_hz = m.basis.omega.max() / (2 * math.pi)
    near = [f.number for f in dw.families(m) if abs(f.frequency) / (2 * math.pi * sc.time_s) > 0.8 * top_hz]
    caveats = dw.dry_whip_report(m)["caveats"]
    assert near and any(f"{', '.join(map(str, near))} whirl above 0.8" in c for c in caveats)
    assert fam.number not in near


@pytest.mark.ross
def test_ross_800_rpm_rest_never_touches_the_seed_ends_in_backward_whirl(ross_800):
    """The issue's target: at 800 rpm from rest no contact; from the dry-whip seed a backward whirl in full contact."""
    from rotorrub.analysis import dry_whip as dw

    m = ross_800
    sc = m.scales
    fam = _near(dw.families(m), -113.0, sc)
    out = ws.existence_scan(m, [m.speed], families=[fam.number], from_rest=True)
    seed, rest = out["rows"]
    assert rest["end"]["class"] == "no_contact" and rest["end"]["r_max_um"] < 79.5
    end = seed["end"]
    assert seed["settled"] and end["class"] == "backward_rolling" and end["contact_share"] == 1.0
    assert end["whirl_frequency_hz"] == pytest.approx(fam.frequency / (2 * math.pi * sc.time_s), rel=0.01)
    assert end["r_min_um"] < fam.radius * sc.length_m * 1e6 < end["r_max_um"]
    assert end["force_mean_N"] == pytest.approx(fam.normal_force * sc.force_N, rel=0.05)
    # rolling in the ramp law's band: the mean slip is v_min μ_needed/μ, the friction rolling needs
    assert end["mean_slip"] == pytest.approx(fam.slip, rel=0.1)  # 4.6 % measured: the orbit is an ellipse
    # with μ = 0.1 (μ_needed 0.027 < μ: it could roll) the seed still ends in a backward whirl
    low = ws.existence_scan(m.replace(mu=0.1), [m.speed], families=[fam.number])
    assert low["rows"][0]["end"]["class"].startswith("backward")
