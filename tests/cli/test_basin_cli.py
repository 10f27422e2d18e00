"""`rotorrub basin` as a user calls it: a real subprocess, its exit code and output."""

import json
import subprocess
import sys

import pytest


def rotorrub(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


def test_basin_json_has_the_documented_keys(tmp_path):
    png, store = tmp_path / "basin.png", tmp_path / "basin.zarr"
    out = rotorrub("basin", "--speed", "3.39", "--e", "0.353", "--mu", "0.1", "--x", "phi_x:-2:2:5",
                   "--y", "phi_y:-2:2:4", "--workers", "0", "--json", "--plot", str(png), "--out", str(store))
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["shape"] == [5, 4]
    assert 0.0 <= report["early_stopped"] <= 1.0
    for a in report["attractors"]:
        assert {"label", "motion", "periodicity", "r_min", "r_max", "share"} <= set(a)
    assert sum(a["share"] for a in report["attractors"]) == pytest.approx(1.0)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (store / "zarr.json").exists()
    again = rotorrub("basin", "--speed", "3.39", "--e", "0.353", "--mu", "0.1", "--x", "phi_x:-2:2:5",
                     "--y", "phi_y:-2:2:4", "--workers", "0", "--out", str(store))
    assert again.returncode == 2 and "out:" in again.stderr and "--resume" in again.stderr
    resumed = rotorrub("basin", "--speed", "3.39", "--e", "0.353", "--mu", "0.1", "--x", "phi_x:-2:2:5",
                       "--y", "phi_y:-2:2:4", "--workers", "0", "--out", str(store), "--resume", "--json")
    assert resumed.returncode == 0, resumed.stderr
    assert json.loads(resumed.stdout)["attractors"] == report["attractors"]


@pytest.mark.parametrize("args, field", [
    (["--x", "psi:0:1:3", "--y", "phi_y:0:1:3"], "x:"),
    (["--x", "phi_x:0:1:3", "--y", "phi_y:0:1"], "y:"),
    (["--x", "phi_x:0:1:3", "--y", "phi_y:0:1:3", "--fix", "dphi_x=abc"], "dphi_x:"),
    (["--x", "phi_x:0:1:3", "--y", "phi_y:0:1:3", "--speed-rate", "0.01"], "speed_rate:"),
    (["--x", "phi_x:0:1:3", "--y", "phi_y:0:1:3", "--e", "-1"], "e:"),
    (["--x", "phi_x:0:1:3", "--y", "phi_y:0:1:3", "--plot", "map.txt"], "plot:"),
])
def test_bad_input_exits_2_naming_the_field(args, field):
    out = rotorrub("basin", "--speed", "3.39", *args)
    assert out.returncode == 2, out.stderr
    assert field in out.stderr
    assert "Traceback" not in out.stderr
