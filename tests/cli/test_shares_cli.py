"""`rotorrub shares` as a user calls it: a real subprocess, its exit code and output."""

import json
import subprocess
import sys

from pathlib import Path

import pytest

MATRICES = Path(__file__).resolve().parents[2] / "examples" / "overhung-as-matrices.toml"


def rotorrub(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


def test_shares_json_plot_and_netcdf(tmp_path):
    import xarray as xr

    png, nc = tmp_path / "shares.png", tmp_path / "shares.nc"
    out = rotorrub("shares", "--along", "speed=3:3.39:0.39", "--e", "0.353", "--mu", "0.1", "--n", "30",
                   "--seed", "4", "--workers", "0", "--json", "--plot", str(png), "--out", str(nc))
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["values"] == pytest.approx([3.0, 3.39]) and report["n"] == 30 and report["seed"] == 4
    assert report["disturbance"] == "box:phi_x=-2:2,phi_y=-2:2"
    for a in report["attractors"]:
        assert {"label", "motion", "whirl", "share", "share_low", "share_high", "count", "exists"} <= set(a)
        for s, lo, hi, there in zip(a["share"], a["share_low"], a["share_high"], a["exists"]):
            assert lo <= s <= hi and (there or s == 0.0)
    for j in range(2):
        assert sum(a["share"][j] for a in report["attractors"]) == pytest.approx(1.0)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ds = xr.open_dataset(nc, engine="scipy")
    assert ds.attrs["kind"] == "attractor_shares" and ds["share"].shape == (2, len(report["attractors"]))
    assert ds["count"].values.tolist() == [list(c) for c in zip(*[a["count"] for a in report["attractors"]])]


def test_shares_summary_along_friction_with_a_ball(tmp_path):
    js = tmp_path / "s.json"
    out = rotorrub("shares", "--along", "mu=0.1", "--speed", "3.39", "--e", "0.353", "--n", "12",
                   "--disturbance", "ball:1.5:phi_x,phi_y", "--workers", "0", "--out", str(js))
    assert out.returncode == 0, out.stderr
    assert "along mu" in out.stdout and "ball:1.5:phi_x,phi_y" in out.stdout and "%" in out.stdout
    assert json.loads(js.read_text())["along"] == "mu"


@pytest.mark.parametrize("args, field", [
    (["--along", "psi=1:2:0.5"], "along:"),
    (["--along", "speed=2:1:0.5"], "along:"),
    (["--along", "speed=3:4:0.5", "--speed", "3"], "speed:"),
    (["--along", "mu=0:0.2:0.1"], "speed:"),
    (["--along", "speed=3:4:0.5", "--n", "0"], "n:"),
    (["--along", "speed=3:4:0.5", "--seed", "-2"], "seed:"),
    (["--along", "speed=3:4:0.5", "--disturbance", "box:phi_z=0:1"], "disturbance:"),
    (["--along", "speed=3:4:0.5", "--match-tol", "-1"], "match_tol:"),
    (["--along", "speed=3:4:0.5", "--out", "s.zarr"], "out:"),
    (["--along", "speed=3:4:0.5", "--plot", "s.txt"], "plot:"),
    (["--along", "speed=3:4:0.5", "--model", "m.toml"], "model:"),
    (["--along", "speed=3:4:0.5", "--value", "e=1"], "value:"),
    (["--along", "e=0.3:0.4:0.1", "--model", str(MATRICES)], "along:"),
    (["--along", "speed=3:4:0.5", "--model", str(MATRICES), "--disturbance", "box:phi_x=0:1"], "disturbance:"),
    (["--along", "speed=-1:1:1"], "speed:"),
    (["--along", "speed=3:4:0.5", "--e", "-1"], "e:"),
])
def test_bad_input_exits_2_naming_the_option(args, field, tmp_path):
    out = subprocess.run([sys.executable, "-m", "rotorrub", "shares", *args], capture_output=True, text=True,
                         timeout=120, cwd=tmp_path)
    assert out.returncode == 2, out.stderr
    assert field in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert "Traceback" not in out.stderr


def test_shares_of_a_model_file():
    out = rotorrub("shares", "--model", str(MATRICES), "--along", "speed=3.39", "--n", "6", "--periods", "300",
                   "--workers", "0", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["disturbance"] == "box:q1=-2:2,q2=-2:2" and report["params"]["name"] == "overhung-as-matrices"
    assert sum(a["share"][0] for a in report["attractors"]) == pytest.approx(1.0)


MACHINE = MATRICES.parent / "machine.toml"


def test_shares_along_speed_in_rpm_with_a_machine():
    from rotorrub.model.machine import load_machine, machine_parameters

    out = rotorrub("shares", "--machine", str(MACHINE), "--along", "speed=6000:6500:500 rpm", "--mu", "0.1",
                   "--n", "6", "--periods", "300", "--workers", "0", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["values_typed"] == {"unit": "rpm", "values": [6000.0, 6500.0]}
    assert report["values"][1] / report["values"][0] == pytest.approx(6500 / 6000, rel=1e-12)
    assert report["values"][0] == pytest.approx(machine_parameters(load_machine(MACHINE), speed="6000 rpm").speed)
    assert report["params"]["e"] == pytest.approx(0.494, abs=1e-3)  # the machine's ê (docs/units.md)


@pytest.mark.parametrize("args, field", [
    (["--along", "speed=6000:6500:500"], "along:"),
    (["--along", "e=0.3:0.4:0.1", "--speed", "6000 rpm"], "along:"),
    (["--along", "speed=6000:6500:500 furlongs"], "speed:"),
    (["--along", "speed=6000:6500:500 rpm", "--model", str(MATRICES)], "machine:"),
])
def test_bad_machine_input_exits_2(args, field):
    out = rotorrub("shares", "--machine", str(MACHINE), *args)
    assert out.returncode == 2 and field in out.stderr and "Traceback" not in out.stderr, out.stderr
