"""SI in every command that offers it: branch, basin, runup take --machine and --units si; info shows rpm grids.

The SI numbers are checked against the machine's scales computed here (Ω = Ω̂ ωn with ωn² = kφ/Js,
r in µm = r̂ c), not against the code's own conversion.
"""

import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MACHINE = ROOT / "examples" / "machine.toml"


def rotorrub(*args, timeout=300, cwd=None):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout,
                          cwd=cwd)


@pytest.fixture(scope="module")
def scales():
    m = tomllib.loads(MACHINE.read_text())["machine"]
    num = lambda text: float(text.split()[0])  # noqa: E731 - the example's quantities are in SI base units
    js = num(m["Jt"]) + num(m["a"]) ** 2 * num(m["m"])
    wn = math.sqrt(num(m["k_phi"]) / js)
    c_um = 1e3 * num(m["c"]) if m["c"].endswith("mm") else 1e6 * num(m["c"])
    return {"rpm": wn * 60 / (2 * math.pi), "um": c_um}


def test_branch_with_a_machine_gives_rpm_and_um_beside_the_nondimensional_values(scales):
    out = rotorrub("branch", "--machine", str(MACHINE), "--speed", "7632 rpm", "--from", "orbit", "--to", "6000 rpm",
                   "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    si = report["si"]
    for p, q in zip(report["points"], si["points"]):
        assert q["speed_rpm"] == pytest.approx(p["speed"] * scales["rpm"], rel=1e-9)
        assert q["r_max_um"] == pytest.approx(p["r_max"] * scales["um"], rel=1e-9)
    assert si["stable_intervals"][0]["to"] == pytest.approx(7632.0, rel=1e-6)
    text = rotorrub("branch", "--machine", str(MACHINE), "--speed", "7632 rpm", "--from", "orbit", "--to", "6000 rpm",
                    "--units", "si")
    assert text.returncode == 0, text.stderr
    assert "stable (SI)      full-annular backward whirl 6000..7632 rpm" in text.stdout


def test_basin_with_a_machine(scales):
    out = rotorrub("basin", "--machine", str(MACHINE), "--speed", "7632 rpm", "--x", "phi_x:-1:1:3",
                   "--y", "phi_y:-1:1:3", "--periods", "200", "--json", "--workers", "0")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["si"]["speed_rpm"] == pytest.approx(7632.0, rel=1e-9)
    for a, b in zip(report["attractors"], report["si"]["attractors"]):
        assert b["r_max_um"] == pytest.approx(a["r_max"] * scales["um"], rel=1e-9)


def test_runup_with_a_machine_takes_quantities(scales):
    out = rotorrub("runup", "--machine", str(MACHINE), "--from", "3000 rpm", "--to", "4000 rpm", "--rate", "500 rpm/s",
                   "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    rpm = report["si"]["speed_rpm"]
    assert rpm[0] == pytest.approx(3000.0, rel=0.01) and rpm[-1] == pytest.approx(4000.0, rel=0.01)
    assert rpm == pytest.approx([v * scales["rpm"] for v in report["speed"]], rel=1e-9)
    bad = rotorrub("runup", "--machine", str(MACHINE), "--from", "3000 rpm", "--to", "4000 rpm", "--rate", "5 kg")
    assert bad.returncode == 2 and "rate" in bad.stderr and "Traceback" not in bad.stderr


def test_info_shows_the_rpm_grid_of_a_machine_study(tmp_path):
    text = (ROOT / "examples" / "machine_study.toml").read_text()
    text = text.replace('speed = { start = "2000 rpm", stop = "15000 rpm", step = "250 rpm" }',
                        'speed = ["3000 rpm", "3500 rpm"]')
    study = tmp_path / "m.toml"
    study.write_text(text.replace("periods = 1000", "periods = 100").replace("keep = 200", "keep = 50"))
    run = rotorrub("sweep", str(study), "--out", str(tmp_path / "m.zarr"), "--workers", "1", "-q")
    assert run.returncode == 0, run.stderr
    info = rotorrub("info", str(tmp_path / "m.zarr"))
    assert "(3000 … 3500 rpm)" in info.stdout, info.stdout
