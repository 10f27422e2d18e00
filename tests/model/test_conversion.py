"""One conversion of units for every entry point of a model (rotorrub.model.conversion, docs/units.md "Models").

On a matrices model with a physical time scale far from 1 s (T = 1/ω1 = 1.732 ms), the number
1500·2π/60·T typed in model units and "1500 rpm" must give the same result to the last bit, through
every entry point: a study file's grid, ``branch --to``, ``basin``, ``campbell --speeds``, run-up rates;
``run --model --speed`` is tests/model/test_speed_units.py. A wrong factor (1/T for T) cannot pass.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rotorrub.model.conversion import rate_to_model, speed_to_model, state_to_model, to_model, values_to_model
from rotorrub.model.ndof import from_table
from rotorrub.model.parameters import ParameterError

M, K = 12.0, 4.0e6  # ω1 = 577.35 rad/s


def _table() -> dict:
    return {
        "model": {"kind": "matrices", "file": "disc.npz", "speed": "3000 rpm"},
        "contact": [{"dofs": [0, 1], "clearance": "100 um", "stiffness": "2e6 N/m", "mu": 0.1, "radius": "50 mm",
                     "v_min": "0.01 m/s"}],
        "unbalance": [{"dofs": [0, 1], "value": "1e-4 kg*m", "phase": "0 deg"}],
    }


@pytest.fixture()
def disc(tmp_path: Path):
    np.savez(tmp_path / "disc.npz", M=M * np.eye(2), C=2 * 0.02 * math.sqrt(K * M) * np.eye(2),
             G=np.zeros((2, 2)), K=K * np.eye(2))
    lines = []
    for name, body in _table().items():
        for row in body if isinstance(body, list) else [body]:
            lines.append(f"[[{name}]]" if isinstance(body, list) else f"[{name}]")
            lines += [f"{k} = {json.dumps(v)}" for k, v in row.items()]
    (tmp_path / "disc.toml").write_text("\n".join(lines) + "\n")
    return from_table(_table(), tmp_path), tmp_path


def _rpm(model, rpm: float) -> float:
    return rpm * 2.0 * math.pi / 60.0 * model.scales.time_s


def test_speed_rate_and_lists_by_the_time_scale(disc):
    model, _ = disc
    T = model.scales.time_s
    assert T == pytest.approx(1.0 / math.sqrt(K / M), rel=1e-12)
    assert speed_to_model(model, "1500 rpm") == _rpm(model, 1500.0)
    assert speed_to_model(model, repr(_rpm(model, 1500.0))) == _rpm(model, 1500.0)  # a number: model units
    assert rate_to_model(model, "100 rpm/s") == pytest.approx(100.0 * 2.0 * math.pi / 60.0 * T**2, rel=1e-15)
    np.testing.assert_array_equal(values_to_model(model, "speed", "1000:2000:500 rpm"),
                                  [_rpm(model, v) for v in (1000.0, 1500.0, 2000.0)])
    assert to_model(model, "clearance", "50 um") == pytest.approx(0.5, rel=1e-15)  # L = the first clearance
    with pytest.raises(ParameterError, match="speeds"):
        to_model(model, "speed", "50 kg", "speeds")


def test_state_axes_by_the_length_and_time_scales(disc):
    model, _ = disc
    L, T = model.scales.length_m, model.scales.time_s
    np.testing.assert_allclose(state_to_model(model, "q1", "0:50:#3 um", "x"), [0.0, 25e-6 / L, 50e-6 / L],
                               rtol=1e-15)
    np.testing.assert_allclose(state_to_model(model, "q1'", "1 mm/s", "x"), [1e-3 * T / L], rtol=1e-15)
    assert state_to_model(model, "q1", "0:1:#3", "x").tolist() == [0.0, 0.5, 1.0]


def test_study_grid_in_rpm_same_as_model_numbers(disc):
    from rotorrub.study.spec import parse_study

    model, folder = disc
    base = {"model": {"file": "disc.toml"}, "settings": {"periods": 20, "keep": 10}}
    in_rpm = parse_study({**base, "grid": {"speed": {"start": "500 rpm", "stop": "2500 rpm", "step": "50 rpm"}}},
                         base_dir=folder)
    as_string = parse_study({**base, "grid": {"speed": "500:2500:50 rpm"}}, base_dir=folder)
    # each grid value is what --speed "700 rpm" gives (one conversion), within 1 ulp of 700·2π/60·T
    numbers = [speed_to_model(model, f"{500 + 50 * i} rpm") for i in range(41)]
    np.testing.assert_allclose(numbers, [_rpm(model, 500.0 + 50.0 * i) for i in range(41)], rtol=2.3e-16, atol=0)
    in_numbers = parse_study({**base, "grid": {"speed": numbers}}, base_dir=folder)
    assert in_rpm.axis("speed").values == tuple(numbers) == as_string.axis("speed").values
    assert in_rpm.point_parameters((20,)).pack().tobytes() == in_numbers.point_parameters((20,)).pack().tobytes()
    assert in_rpm.axis("speed").values[20] == _rpm(model, 1500.0)
    fixed = parse_study({**base, "parameters": {"speed": "1500 rpm"}}, base_dir=folder)
    assert fixed.model.speed == _rpm(model, 1500.0)


def test_study_grid_with_units_on_the_builtin_rotor_is_refused():
    from rotorrub.study.spec import parse_study

    with pytest.raises(ParameterError, match="grid.speed"):
        parse_study({"parameters": {"e": 0.3}, "grid": {"speed": {"start": "500 rpm", "stop": "600 rpm",
                                                                   "step": "50 rpm"}}})


def _cli(*args, code=0) -> dict:
    out = subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=600)
    assert out.returncode == code, out.stderr
    return json.loads(out.stdout) if "--json" in args else out


def test_branch_to_in_rpm_same_as_model_number(disc):
    model, folder = disc
    toml = str(folder / "disc.toml")
    common = ["branch", "--model", toml, "--max-points", "4", "--periods", "100", "--json"]
    a = _cli(*common, "--speed", "1500 rpm", "--to", "1600 rpm")
    to = speed_to_model(model, "1600 rpm")
    assert to == pytest.approx(_rpm(model, 1600.0), rel=2.3e-16, abs=0)  # 1 ulp: pint's factor order
    b = _cli(*common, "--speed", repr(_rpm(model, 1500.0)), "--to", repr(to))
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    assert a["points"][0]["speed"] == _rpm(model, 1500.0)
    assert a["points"][-1]["speed"] == to
    assert a["si"]["points"][-1]["speed_rpm"] == pytest.approx(1600.0, rel=1e-12)
    assert a["units"] == "si"


def test_basin_speed_and_axes_in_units_same_as_model_numbers(disc):
    model, folder = disc
    toml = str(folder / "disc.toml")
    L = model.scales.length_m
    common = ["basin", "--model", toml, "--periods", "60", "--keep", "20", "--json"]
    a = _cli(*common, "--speed", "1500 rpm", "--x", "q1=0:50:#2 um", "--y", "q2=0:1:#2")
    q1 = float(state_to_model(model, "q1", "50 um", "x")[0])  # 50e-6 / L to 1 ulp (test_state_axes_...)
    b = _cli(*common, "--speed", repr(_rpm(model, 1500.0)), "--x", f"q1:0:{q1!r}:2", "--y", "q2:0:1:2")
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    assert a["si"]["speed_rpm"] == pytest.approx(1500.0, rel=1e-12)


def test_campbell_speeds_in_rpm_same_as_model_numbers(disc):
    model, folder = disc
    toml = str(folder / "disc.toml")
    a = _cli("campbell", "--model", toml, "--speeds", "1000,1500 rpm", "--json")
    b = _cli("campbell", "--model", toml, "--speeds", f"{_rpm(model, 1000.0)!r},{_rpm(model, 1500.0)!r}", "--json")
    assert a == b
    assert a["speeds"] == [_rpm(model, 1000.0), _rpm(model, 1500.0)]
    assert a["si"]["speeds_rpm"] == pytest.approx([1000.0, 1500.0], rel=1e-12)


def test_machine_study_grid_as_a_range_string():
    from rotorrub.model.machine import load_machine, speed_ratio
    from rotorrub.study.spec import load_study

    root = Path(__file__).resolve().parents[2] / "examples"
    text = (root / "machine_study.toml").read_text()
    table = 'speed = { start = "2000 rpm", stop = "15000 rpm", step = "250 rpm" }'
    assert table in text
    ranged = load_study(text.replace(table, 'speed = "2000:15000:250 rpm"'))
    rotor = load_machine(root / "machine.toml")
    assert ranged.axis("speed").values == tuple(speed_ratio(rotor, f"{2000.0 + 250.0 * i!r} rpm", "s")
                                                for i in range(53))
    np.testing.assert_allclose(ranged.axis("speed").values, load_study(text).axis("speed").values, rtol=1e-15)
