"""A spin speed given with units to a model is converted by its time scale (issue 23: `1500 rpm` was divided by
``scales.time_s`` instead of multiplied, and the run said ok).

Ω_model = Ω[rad/s] · T and Ω̇_model = Ω̇[rad/s²] · T², T = ``scales.time_s`` (docs/ndof.md, model units).  The
model here has a physical time scale far from 1 s, so a wrong factor cannot pass by accident.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rotorrub.model.ndof import from_table


def _rotor(tmp_path: Path) -> tuple[dict, Path]:
    # 2-dof disc on a shaft: m = 12 kg, k = 4e6 N/m, so ω1 = 577.35 rad/s, T = 1/ω1 = 1.732e-3 s
    m, k = 12.0, 4.0e6
    np.savez(tmp_path / "disc.npz", M=m * np.eye(2), C=2 * 0.02 * math.sqrt(k * m) * np.eye(2),
             G=np.zeros((2, 2)), K=k * np.eye(2))
    table = {
        "model": {"kind": "matrices", "file": "disc.npz", "speed": "3000 rpm"},
        "contact": [{"dofs": [0, 1], "clearance": "100 um", "stiffness": "2e6 N/m", "mu": 0.1, "radius": "50 mm",
                     "v_min": "0.01 m/s"}],
        "unbalance": [{"dofs": [0, 1], "value": "1e-4 kg*m", "phase": "0 deg"}],
    }
    return table, tmp_path


def test_replace_speed_in_rpm_multiplies_by_the_time_scale(tmp_path):
    table, folder = _rotor(tmp_path)
    model = from_table(table, folder)
    T = model.scales.time_s
    assert T == pytest.approx(1.0 / math.sqrt(4.0e6 / 12.0), rel=1e-12)
    # the file's own speed (3000 rpm) and replace("1500 rpm") use one conversion
    assert model.speed == 3000.0 * 2.0 * math.pi / 60.0 * T
    fast = model.replace(speed="1500 rpm")
    assert fast.speed == 1500.0 * 2.0 * math.pi / 60.0 * T
    assert fast.speed == model.replace(speed=1500.0 * 2.0 * math.pi / 60.0 * T).speed
    # the physical forcing frequency is the speed: Ω_model / (2π T) Hz = 25 Hz
    assert fast.speed / (2.0 * math.pi * T) == pytest.approx(25.0, rel=1e-14)
    ramp = model.replace(speed_rate="100 rpm/s")
    assert ramp.speed_rate_value == pytest.approx(100.0 * 2.0 * math.pi / 60.0 * T**2, rel=1e-15)



def _write_toml(table: dict, path: Path) -> None:
    lines = []
    for name, body in table.items():
        rows = body if isinstance(body, list) else [body]
        for row in rows:
            lines.append(f"[[{name}]]" if isinstance(body, list) else f"[{name}]")
            for k, v in row.items():
                lines.append(f"{k} = {json.dumps(v)}")
    path.write_text("\n".join(lines) + "\n")


def test_cli_run_speed_rpm_same_as_model_number(tmp_path):
    table, folder = _rotor(tmp_path)
    toml = folder / "disc.toml"
    _write_toml(table, toml)
    model = from_table(table, folder)
    number = 1500.0 * 2.0 * math.pi / 60.0 * model.scales.time_s

    def run(speed: str) -> dict:
        out = subprocess.run([sys.executable, "-m", "rotorrub", "run", "--model", str(toml), "--speed", speed,
                              "--periods", "200", "--keep", "50", "--json"],
                             capture_output=True, text=True, timeout=600)
        assert out.returncode == 0, out.stderr
        report = json.loads(out.stdout)
        report["stats"].pop("elapsed_s")  # wall time, the one field that is not a result
        return report

    a, b = run("1500 rpm"), run(repr(number))
    assert a["status"] == "ok"
    assert a["speed"] == number
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
