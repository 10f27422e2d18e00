"""Engineering units out (docs/units.md, "Models"): SI by default where a model has SI scales, model units with
``--units nd``, and ``--units`` never silently ignored (issue 23)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
M, K = 12.0, 4.0e6
T = 1.0 / math.sqrt(K / M)


@pytest.fixture(scope="module")
def disc(tmp_path_factory) -> str:
    folder = tmp_path_factory.mktemp("disc")
    np.savez(folder / "disc.npz", M=M * np.eye(2), C=2 * 0.02 * math.sqrt(K * M) * np.eye(2), G=np.zeros((2, 2)),
             K=K * np.eye(2))
    (folder / "disc.toml").write_text(
        '[model]\nkind = "matrices"\nfile = "disc.npz"\nspeed = "3000 rpm"\n'
        '[[contact]]\ndofs = [0, 1]\nclearance = "100 um"\nstiffness = "2e6 N/m"\nmu = 0.1\nradius = "50 mm"\n'
        'v_min = "0.01 m/s"\n[[unbalance]]\ndofs = [0, 1]\nvalue = "1e-4 kg*m"\nphase = "0 deg"\n')
    return str(folder / "disc.toml")


def _cli(*args, code=0):
    out = subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=600)
    assert out.returncode == code, out.stderr
    return out


RUN = ("--periods", "200", "--keep", "50")


def test_run_model_si_by_default_and_model_units_on_request(disc):
    si = _cli("run", "--model", disc, "--speed", "1500 rpm", *RUN)
    assert "1500.0 rpm" in si.stdout and "µm" in si.stdout and " Hz" in si.stdout
    nd = _cli("run", "--model", disc, "--speed", "1500 rpm", *RUN, "--units", "nd")
    assert "µm" not in nd.stdout and "rpm" not in nd.stdout and "rad/unit time" in nd.stdout
    a = json.loads(_cli("run", "--model", disc, "--speed", "1500 rpm", *RUN, "--json").stdout)
    b = json.loads(_cli("run", "--model", disc, "--speed", "1500 rpm", *RUN, "--json", "--units", "nd").stdout)
    assert a["units"] == "si" and b["units"] == "nd"
    assert a["speed_rpm"] == pytest.approx(1500.0, rel=1e-12)
    L = 100e-6  # the first clearance
    assert b["contacts"][0]["r_max"] == pytest.approx(a["contacts"][0]["r_max"] / L, rel=1e-12)
    assert b["contacts"][0]["r_max"] == pytest.approx(b["r_max"], rel=1e-12)  # model units, as the top level


def test_units_si_without_scales_is_refused_not_ignored():
    jeffcott = str(ROOT / "examples" / "jeffcott.toml")  # a Python model that declares no scales
    out = _cli("run", "--model", jeffcott, "--units", "si", "--periods", "20", "--keep", "10", code=2)
    assert "units: si needs a --model with SI scales" in out.stderr
    out = _cli("campbell", "--units", "si", code=2)
    assert "units" in out.stderr


def test_branch_and_basin_on_a_model_print_si(disc):
    branch = _cli("branch", "--model", disc, "--speed", "1500 rpm", "--to", "1600 rpm", "--max-points", "4",
                  "--periods", "100")
    assert "stable (SI)" in branch.stdout and "1500.0..1600.0 rpm" in branch.stdout
    nd = _cli("branch", "--model", disc, "--speed", "1500 rpm", "--to", "1600 rpm", "--max-points", "4",
              "--periods", "100", "--units", "nd")
    assert "(SI)" not in nd.stdout
    basin = _cli("basin", "--model", disc, "--speed", "1500 rpm", "--x", "q1=0:50:#2 um", "--y", "q2:0:1:2",
                 "--periods", "60", "--keep", "20")
    assert "speed (SI)  1500.0 rpm" in basin.stdout and "µm" in basin.stdout


def test_branch_model_from_synchronous_is_refused_not_ignored(disc):
    out = _cli("branch", "--model", disc, "--from", "synchronous", "--to", "1", code=2)
    assert "from: got 'synchronous'" in out.stderr and "Traceback" not in out.stderr
