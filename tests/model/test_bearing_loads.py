"""Bearing loads during rub (issue 23): ``F = K_b u + C_b u̇`` at each bearing of a ROSS rotor, checked against the
displacement at the bearing node read independently by a ``[[probe]]`` there (and its finite-difference rate).

examples/ross-rub-node12.toml (μ = 0, 1500 rpm: forward full rub at 85.5–86.8 µm): ROSS's
``rotor_example_with_damping()`` has a bearing at node 4 (kxx 4.4e5, kyy 4.6114e5 N/m, cxx 27.4, cyy 2.505 N s/m)
and one at node 31 (kxx 9.5e5, kyy 1.09e8 N/m, cxx 50.4, cyy 100.4553 N s/m).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ross = pytest.importorskip("ross")
pytestmark = pytest.mark.ross

from rotorrub.analysis.pipeline import compute_point  # noqa: E402
from rotorrub.cli import main  # noqa: E402
from rotorrub.model.files import load_model  # noqa: E402
from rotorrub.model.parameters import SimulationSettings  # noqa: E402
from rotorrub.study.store import open_results  # noqa: E402

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "ross-rub-node12.toml"
BEARINGS = {"bearing at node 4": (4, 4.4e5, 4.6114e5, 27.4, 2.505),
            "bearing at node 31": (31, 9.5e5, 1.09e8, 50.4, 100.4553)}


def _model_file(tmp_path: Path) -> Path:
    text = EXAMPLE.read_text().replace('rotor = "ross-rotor-example-with-damping.toml"',
                                       f'rotor = "{(EXAMPLE.parent / "ross-rotor-example-with-damping.toml").as_posix()}"')
    text += '\n[[probe]]\nnode = 4\nname = "at bearing 4"\n[[probe]]\nnode = 31\nname = "at bearing 31"\n'
    path = tmp_path / "rub.toml"
    path.write_text(text)
    return path


def test_bearing_loads_are_k_u_plus_c_du_at_the_bearing_nodes(tmp_path):
    model = load_model(_model_file(tmp_path))
    point = compute_point(model, SimulationSettings(periods=100, keep=20))
    assert point.ok
    res = point.response
    probes = {p.name: p for p in model.probe(res.t, res.y)}
    loads = {name: (fx, fy) for name, fx, fy in model.bearing_loads(res.t, res.y)}
    assert set(loads) == set(BEARINGS)
    L = model.scales.length_m
    for name, (node, kxx, kyy, cxx, cyy) in BEARINGS.items():
        p = probes[f"at bearing {node}"]
        x, y = p.x * L, p.y * L
        vx, vy = np.gradient(x, res.t * model.scales.time_s), np.gradient(y, res.t * model.scales.time_s)
        fx, fy = loads[name]
        inner = slice(2, -2)  # central differences away from the ends
        scale = np.abs(np.hypot(fx, fy)).max()
        assert np.abs(fx - (kxx * x + cxx * vx))[inner].max() < 1e-3 * scale
        assert np.abs(fy - (kyy * y + cyy * vy))[inner].max() < 1e-3 * scale
        report = next(b for b in point.analysis["bearings"] if b["name"] == name)
        assert report["load_max"] == pytest.approx(float(np.hypot(fx, fy).max()), rel=1e-12)
    assert point.analysis["contacts"][0]["outside_validity"] is False  # 7.3 µm deep in a 79.5 µm clearance


def test_a_ross_model_store_has_bearing_loads_and_probes(tmp_path):
    model = load_model(_model_file(tmp_path))
    study = tmp_path / "study.toml"
    study.write_text(f'[model]\nfile = "rub.toml"\n[grid]\nspeed = [{model.speed!r}]\n'
                     "[settings]\nperiods = 100\nkeep = 20\n[execution]\nbatch = 1\n")
    with pytest.raises(SystemExit) as done:
        main(["sweep", str(study), "--out", str(tmp_path / "s.zarr"), "--workers", "0", "--quiet"])
    assert done.value.code == 0
    ds = open_results(tmp_path / "s.zarr").load()
    assert list(ds["bearing"].values) == list(BEARINGS)
    point = compute_point(model, SimulationSettings(periods=100, keep=20))
    expected = [b["load_max"] for b in point.analysis["bearings"]]
    assert ds["bearing_load_max"].values[0] == pytest.approx(expected, rel=1e-12)
    assert list(ds["probe"].values) == ["at bearing 4", "at bearing 31"]
