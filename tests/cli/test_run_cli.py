"""`rotorrub run` as a user calls it: a real subprocess, its exit code and output."""

import json
import subprocess
import sys

import pytest


def rotorrub(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


def test_run_json_has_the_documented_keys(tmp_path):
    png = tmp_path / "point.png"
    out = rotorrub("run", "--speed", "6.9", "--e", "0.353", "--mu", "0.1", "--json", "--plot", str(png))
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    for key in ("params", "speed", "r_max", "r_min", "contact_fraction", "poincare", "status", "stats",
                "motion", "periodicity", "peaks", "lyapunov"):
        assert key in report, key
    for key in ("m", "Jp", "beta", "e", "mu", "zeta", "g", "R", "friction", "v_min", "speed"):
        assert key in report["params"], key
    assert report["status"] == "ok"
    assert len(report["poincare"]) == 200 and len(report["poincare"][0]) == 4
    assert set(report["stats"]) >= {"steps", "rejected", "elapsed_s"}
    assert report["r_min"] > 1.0
    assert report["lyapunov"] is None
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_run_summary_is_human_readable():
    out = rotorrub("run", "--speed", "3.0", "--e", "0.494", "--keep", "50")
    assert out.returncode == 0, out.stderr
    assert "status        ok" in out.stdout and "r_max 0.6149" in out.stdout


@pytest.mark.parametrize(
    "args, field",
    [
        (["--speed", "abc"], "speed"),
        (["--speed", "nan"], "speed"),
        (["--speed", "0"], "speed"),
        (["--speed", "-2"], "speed"),
        (["--speed", "3", "--keep", "300", "--periods", "200"], "keep"),
        (["--speed", "3", "--rtol", "-1e-8"], "rtol"),
        (["--speed", "3", "--atol", "-1"], "atol"),
        (["--speed", "3", "--friction", "viscous"], "friction"),
        (["--speed", "3", "--x0", "1,2"], "x0"),
        (["--speed", "3", "--x0", "1,2,x,4"], "x0"),
        (["--e", "0.3"], "speed"),
    ],
)
def test_bad_input_exit_code_2_names_the_field(args, field):
    out = rotorrub("run", *args)
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert field in out.stderr and "allowed" in out.stderr
    assert "Traceback" not in out.stderr and out.stdout == ""
