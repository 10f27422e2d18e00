"""`rotorrub runup` as a user calls it, and `rotorrub run` refusing to summarise a ramp as a steady point."""

import json
import subprocess
import sys

import pytest


def rotorrub(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


def test_runup_json_has_one_entry_per_revolution(tmp_path):
    png = tmp_path / "ramp.png"
    out = rotorrub("runup", "--from", "2.5", "--to", "3.0", "--rate", "0.01", "--e", "0.353", "--lead-in", "20",
                   "--json", "--plot", str(png))
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    n = len(report["speed"])
    assert n == 21  # floor((3² − 2.5²) / (2·0.01) / 2π)
    assert len(report["r_max"]) == len(report["r_min"]) == len(report["motion"]) == n
    assert all(a < b for a, b in zip(report["speed"], report["speed"][1:]))
    assert set(report["motion"]) <= {"no_contact", "bouncing", "full_rub_forward", "full_rub_backward"}
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_coast_down_summary():
    out = rotorrub("runup", "--from", "3.0", "--to", "2.5", "--rate", "0.02", "--lead-in", "0")
    assert out.returncode == 0, out.stderr
    assert "coast-down" in out.stdout


@pytest.mark.parametrize("args, field", [
    (["--from", "3", "--to", "2", "--rate", "0"], "rate:"),
    (["--from", "3", "--to", "3", "--rate", "0.1"], "to:"),
    (["--from", "x", "--to", "3", "--rate", "0.1"], "from:"),
    (["--from", "2", "--to", "3", "--rate", "0.1", "--lead-in", "-3"], "lead_in:"),
    (["--from", "2", "--to", "3", "--rate", "0.1", "--mu", "-1"], "mu:"),
])
def test_bad_input_exits_2_naming_the_field(args, field):
    out = rotorrub("runup", *args)
    assert out.returncode == 2, out.stderr
    assert field in out.stderr
    assert "Traceback" not in out.stderr


def test_run_refuses_a_ramp_and_points_to_runup():
    out = rotorrub("run", "--speed", "3", "--speed-rate", "0.01")
    assert out.returncode == 2
    assert "speed_rate:" in out.stderr and "rotorrub runup" in out.stderr
    assert "Traceback" not in out.stderr
