"""`rotorrub branch` as a user calls it: a real subprocess, its exit code and output."""

import json
import math
import subprocess
import sys

import pytest


def rotorrub(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


POINT_KEYS = {"speed", "r_min", "r_max", "stable", "exponents", "period", "motion"}


def test_branch_json_has_exactly_the_documented_shape(tmp_path):
    png = tmp_path / "branch.png"
    out = rotorrub("branch", "--speed", "0.5", "--e", "0.494", "--mu", "0.1", "--vary", "speed", "--to", "8",
                   "--max-points", "400", "--json", "--plot", str(png))
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert set(report) == {"parameter", "kind", "points", "special", "status", "reason", "stable_intervals",
                           "intervals"}
    assert report["parameter"] == "speed" and report["kind"] == "equilibrium" and report["status"] == "ok"
    for point in report["points"]:
        assert set(point) == POINT_KEYS
        assert len(point["exponents"]) == 4 and point["exponents"] == sorted(point["exponents"], reverse=True)
        assert point["period"] is None and isinstance(point["stable"], bool)
        assert point["motion"] in ("no_contact", "full_rub_forward")
    assert report["points"][0]["speed"] == 0.5 and report["points"][-1]["speed"] == 8.0
    types = [s["type"] for s in report["special"]]
    assert types.count("contact") == 2 and types.count("fold") == 1
    for s in report["special"]:
        assert set(s) == {"type", "speed", "r_max"}
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_branch_from_an_orbit_summary():
    out = rotorrub("branch", "--from", "orbit", "--speed", "6.9", "--e", "0.353", "--x0", "0,6,0,0", "--to", "6.0")
    assert out.returncode == 0, out.stderr
    assert "periodic_orbit in speed" in out.stdout and "status           ok: reached speed = 6" in out.stdout


def test_a_failed_start_is_a_result_not_a_traceback():
    out = rotorrub("branch", "--from", "orbit", "--speed", "3.0", "--json")
    assert out.returncode == 1, out.stderr  # a failed computation: exit 1, its report printed all the same
    report = json.loads(out.stdout)
    assert report["status"] == "failed" and "synchronous" in report["reason"] and report["points"] == []
    assert "Traceback" not in out.stderr


@pytest.mark.parametrize(
    "args, field",
    [
        ([], "speed"),
        (["--speed", "abc"], "speed"),
        (["--speed", "1", "--vary", "friction"], "vary"),
        (["--speed", "1", "--from", "chaos"], "from"),
        (["--speed", "1", "--to", "abc"], "to"),
        (["--speed", "1", "--to", "-3"], "to"),
        (["--speed", "1", "--max-points", "1"], "max_points"),
        (["--speed", "1", "--max-points", "x"], "max_points"),
        (["--speed", "1", "--speed-rate", "0.1"], "speed_rate"),
        (["--speed", "1", "--x0", "1,2"], "x0"),
        (["--speed", "1", "--plot", "out.txt"], "plot"),
        (["--speed", "1", "--mu", "-0.1"], "mu"),
    ],
)
def test_bad_input_exits_2_naming_the_field(args, field, capsys):
    """In-process (the console entry point itself), so the dozen cases cost no interpreter start each."""
    from rotorrub.cli import main

    with pytest.raises(SystemExit) as exit_info:
        main(["branch", *args])
    err = capsys.readouterr().err
    assert exit_info.value.code == 2, err
    assert err.startswith(f"Error: {field}: "), err


def test_bad_input_from_a_real_process_has_no_traceback():
    out = rotorrub("branch", "--speed", "1", "--vary", "friction")
    assert out.returncode == 2 and out.stderr.startswith("Error: vary: ") and "Traceback" not in out.stderr


def test_the_docs_backward_whirl_with_the_default_max_points_reaches_grazing_and_splits_its_stability():
    """docs/continuation.md's example: full-annular backward whirl stable down to grazing, bouncing apart."""
    args = ("branch", "--from", "orbit", "--speed", "8", "--e", "0.353", "--mu", "0.1", "--vary", "speed", "--to", "1")
    report = json.loads(rotorrub(*args, "--json").stdout)
    assert report["status"] == "ok" and report["reason"] == "reached speed = 1"
    (grazing,) = [s for s in report["special"] if s["type"] == "grazing"]
    assert grazing["speed"] == pytest.approx(1.4453, abs=1e-4)
    full, bouncing = report["stable_intervals"]
    assert (full["motion"], full["from"], full["to"]) == ("full_rub_backward", grazing["speed"], 8.0)
    assert (bouncing["motion"], bouncing["from"], bouncing["to"]) == ("bouncing", 1.0, grazing["speed"])
    text = rotorrub(*args).stdout
    assert "stable           full-annular backward whirl 1.4453..8; bouncing backward whirl 1..1.4453" in text


def test_a_branch_stopped_by_max_points_says_so():
    out = rotorrub("branch", "--from", "orbit", "--speed", "8", "--e", "0.353", "--mu", "0.1", "--to", "1",
                   "--max-points", "20", "--json")
    report = json.loads(out.stdout)
    assert report["status"] == "stopped" and report["reason"].startswith("reached max_points = 20 before speed = 1")


@pytest.mark.ross
def test_ross_model_branch_below_the_neimark_sacker_point_is_stable():
    """A ROSS rotor's forward orbit below its Neimark–Sacker point (0.694): stable, every multiplier inside.

    The axial and torsional dofs are exactly decoupled from the bending ones
    and left out of the basis: with them, their rigid modes' multipliers sat at
    1 (exponent ≈ 6.6e-11 > 0) and every point read unstable.
    """
    pytest.importorskip("ross")
    from pathlib import Path

    example = Path(__file__).resolve().parents[2] / "examples" / "ross-rub-node12-mu03.toml"
    out = rotorrub("branch", "--model", str(example), "--speed", "0.62", "--to", "0.65", "--json", timeout=600)
    assert out.returncode == 0, out.stderr
    text = out.stdout[out.stdout.index("{"):]  # ROSS's import may print first
    report = json.loads(text)
    assert report["status"] == "ok" and report["points"][-1]["speed"] == pytest.approx(0.65)
    assert [(iv["from"], iv["to"], iv["stable"]) for iv in report["intervals"]] == [(0.62, pytest.approx(0.65), True)]
    for point in report["points"]:
        assert point["stable"] and point["motion"] == "no_contact"
        assert len(point["exponents"]) == 12  # 6 bending modes, no rigid axial or torsional mode
        rho = [math.exp(x * point["period"]) for x in point["exponents"]]  # |multiplier| = e^(λ T)
        assert max(rho) < 1.0 - 1e-4, rho
