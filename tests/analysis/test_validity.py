"""Validity said (issue 23): per contact the largest penetration and force, one ``max_penetration`` rule, flagged.

The rotor is a disc on a shaft in SI (m = 12 kg, k = 4e6 N/m, ζ = 0.02; T = 1/ω1 = 1.73 ms), rubbing on a linear
stator k_s = 2e6 N/m at a 100 µm clearance, μ = 0. Its steady orbit in full rub is a circle of radius r that solves
the harmonic balance |(k − mΩ² + k_s(1 − δ/r)) + i cΩ| r = m_e Ω² (no friction); the penetration is r − δ and the
force k_s (r − δ). At 4500 rpm the rub is 0.26 clearance deep (inside the default rule of one clearance), at
5200 rpm 1.03 clearances (outside).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rotorrub.analysis.pipeline import compute_point
from rotorrub.analysis.validity import OUTSIDE, contact_extremes
from rotorrub.model.interface import ContactObservables
from rotorrub.model.ndof import from_table
from rotorrub.model.overhung import OverhungRotor
from rotorrub.model.parameters import ParameterError, SimulationSettings

M, K, ZETA = 12.0, 4.0e6, 0.02
C = 2.0 * ZETA * math.sqrt(K * M)
KS, DELTA, ME = 2.0e6, 100e-6, 1e-3
SETTINGS = SimulationSettings(periods=200, keep=50)


def _table(rpm: float, **contact) -> dict:
    return {"model": {"kind": "matrices", "file": "disc.npz", "speed": f"{rpm} rpm"},
            "contact": [{"dofs": [0, 1], "clearance": "100 um", "stiffness": "2e6 N/m", **contact}],
            "unbalance": [{"dofs": [0, 1], "value": f"{ME} kg*m"}],
            "probe": [{"dofs": [0, 1], "name": "disc"}]}


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("disc")
    np.savez(d / "disc.npz", M=M * np.eye(2), C=C * np.eye(2), G=np.zeros((2, 2)), K=K * np.eye(2))
    return d


def _balance(r: float, omega: float) -> float:
    """The harmonic balance's residual for a circular synchronous orbit of radius r in full rub, relative."""
    stiff = K - M * omega**2 + KS * (1.0 - DELTA / r)
    return (math.hypot(stiff, C * omega) * r - ME * omega**2) / (ME * omega**2)


@pytest.mark.parametrize("rpm, outside", [(4500.0, False), (5200.0, True)])
def test_penetration_and_force_against_the_orbit_and_the_harmonic_balance(folder, rpm, outside):
    model = from_table(_table(rpm), folder)
    point = compute_point(model, SETTINGS)
    assert point.ok
    orbit = point.response.contacts()[0]
    r_max = float(orbit.r.max()) * model.scales.length_m  # m, from the orbit itself
    assert abs(_balance(r_max, rpm * 2 * math.pi / 60)) < 1e-4  # the circle the physics gives
    c = point.analysis["contacts"][0]
    assert c["penetration_max"] * 1e6 == pytest.approx((r_max - DELTA) * 1e6, rel=1e-12)
    assert c["penetration_clearances"] == pytest.approx((r_max - DELTA) / DELTA, rel=1e-9)
    assert c["force_max"] == pytest.approx(KS * (r_max - DELTA), rel=1e-9)  # linear stator, no damping
    assert c["max_penetration"] == pytest.approx(DELTA, rel=1e-12)  # the default: one clearance
    assert c["outside_validity"] is outside
    v = point.analysis["validity"]
    assert v["status"] == ("outside" if outside else "inside")
    if outside:
        assert v["reason"].startswith(OUTSIDE) and "dofs [0, 1]" in v["reason"]
        assert f"{(r_max - DELTA) * 1e6:.4g} µm" in v["reason"]
    else:
        assert v["reason"] is None


def test_max_penetration_in_clearances_or_as_a_length_moves_the_limit(folder):
    r = {}
    for key, value in (("two", 2), ("length", "150 um")):
        point = compute_point(from_table(_table(5200.0, max_penetration=value), folder), SETTINGS)
        r[key] = point.analysis["contacts"][0]
    assert r["two"]["max_penetration"] == pytest.approx(2 * DELTA, rel=1e-12)
    assert r["length"]["max_penetration"] == pytest.approx(150e-6, rel=1e-12)
    assert r["two"]["outside_validity"] is False and r["length"]["outside_validity"] is False
    for bad in (0, -1, "0 um", "3 s", True):
        with pytest.raises(ParameterError) as err:
            from_table(_table(5200.0, max_penetration=bad), folder)
        assert err.value.field == "contact[0].max_penetration"


def test_the_built_in_rule_is_r_5_in_the_same_terms():
    contact = OverhungRotor.from_values(speed=2.0).contacts[0]
    assert contact.penetration_limit == 4.0  # r − 1 ≤ 4 clearances: r ≤ 5

    class Disc:
        contacts = (contact,)

    def at(r):
        n = np.array([0.0, 3.0])
        return ContactObservables(x=np.array([0.0, r]), y=np.zeros(2), vx=n, vy=n, normal_force=n, slip_speed=n)

    assert contact_extremes(Disc, [at(4.99)])[0]["outside"] is False
    assert contact_extremes(Disc, [at(5.01)])[0]["outside"] is True
    assert contact_extremes(Disc, [at(0.5)])[0]["penetration"] == 0.0


def test_probe_displacement_is_the_linear_unbalance_response_out_of_contact(folder):
    rpm = 2000.0
    omega = rpm * 2 * math.pi / 60
    point = compute_point(from_table(_table(rpm), folder), SETTINGS)
    probe = point.analysis["probes"][0]
    amplitude = ME * omega**2 / abs(K - M * omega**2 + 1j * C * omega)  # 12.6 µm, < clearance
    assert amplitude < DELTA
    assert probe["name"] == "disc"
    assert probe["r_max"] == pytest.approx(amplitude, rel=1e-4)
    assert probe["r_min"] == pytest.approx(amplitude, rel=1e-4)
    assert probe["peaks"][0]["frequency"] == pytest.approx(rpm / 60, rel=1e-6)  # Hz, forward
    assert point.analysis["validity"]["status"] == "inside"
    assert point.analysis["bearings"] == []  # a matrices model knows no bearings apart from its K


def test_probe_tables_are_checked_by_key(folder):
    for probe, key in (({"dofs": [0, 9]}, "probe[0].dofs"), ({"node": 3}, "probe[0].node"),
                       ({"dofs": [0, 1], "gain": 2}, "probe[0].gain"), ({"dofs": [0, 1], "name": 3}, "probe[0].name")):
        table = dict(_table(3000.0), probe=[probe])
        with pytest.raises(ParameterError) as err:
            from_table(table, folder)
        assert err.value.field == key


def _write(table: dict, path: Path) -> Path:
    lines = []
    for name, body in table.items():
        for row in body if isinstance(body, list) else [body]:
            lines.append(f"[[{name}]]" if isinstance(body, list) else f"[{name}]")
            lines += [f"{k} = {json.dumps(v)}" for k, v in row.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_cli_summary_and_json_say_outside(folder):
    toml = _write(_table(5200.0), folder / "disc.toml")
    base = [sys.executable, "-m", "rotorrub", "run", "--model", str(toml), "--periods", "200", "--keep", "50"]
    text = subprocess.run(base, capture_output=True, text=True, timeout=600)
    assert text.returncode == 0, text.stderr
    assert "penetration max 102.7 µm = 1.03 clearances (valid up to 100 µm)" in text.stdout
    assert f"validity      {OUTSIDE}: contact dofs [0, 1]" in text.stdout
    assert "probe disc: r 202.7 .. 202.7 µm" in text.stdout
    report = json.loads(subprocess.run(base + ["--json"], capture_output=True, text=True, timeout=600).stdout)
    assert report["validity"]["status"] == "outside"
    assert report["contacts"][0]["penetration_max"] == pytest.approx(102.7e-6, rel=1e-3)
    inside = subprocess.run(base + ["--speed", "4500 rpm"], capture_output=True, text=True, timeout=600)
    assert inside.returncode == 0 and "validity" not in inside.stdout


def test_the_built_in_report_carries_the_same_rule():
    """The built-in rotor out of contact (Ω = 0.5, ê = 0.1: r ≈ ê Ω²/|1 − Ω²| = 0.033): inside, limit 4 clearances."""
    from rotorrub.model.parameters import RotorParameters

    point = compute_point(RotorParameters(speed=0.5, e=0.1), SimulationSettings(periods=100, keep=20))
    (disc,) = point.analysis["contacts"]
    assert disc["max_penetration"] == 4.0 and disc["penetration_max"] == 0.0
    assert disc["outside_validity"] is False and point.analysis["validity"]["status"] == "inside"
    assert point.analysis["probes"] == [] and point.analysis["bearings"] == []


def test_the_built_in_backward_whirl_beyond_r_5_is_flagged():
    """ê = 0.353, μ = 0.1, Ω = 6.9 (docs/dry-whip.md: the backward whirl near r = 6.6): r_max 6.64 > 5."""
    base = [sys.executable, "-m", "rotorrub", "run", "--speed", "6.9", "--e", "0.353", "--mu", "0.1",
            "--x0", "6.6,0,0,-40"]
    text = subprocess.run(base, capture_output=True, text=True, timeout=600)
    assert text.returncode == 0, text.stderr
    assert "full_rub_backward" in text.stdout
    assert f"validity      {OUTSIDE}: contact disc: penetration" in text.stdout
    report = json.loads(subprocess.run(base + ["--json"], capture_output=True, text=True, timeout=600).stdout)
    (disc,) = report["contacts"]
    assert report["r_max"] > 5.0 and disc["penetration_max"] == pytest.approx(report["r_max"] - 1.0, rel=1e-12)
    assert report["validity"]["status"] == "outside" and disc["outside_validity"] is True
