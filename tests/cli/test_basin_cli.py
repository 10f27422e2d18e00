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


def test_plot_kind_basin_draws_a_stored_map_with_the_clearance_and_shares(tmp_path):
    import numpy as np

    from rotorrub.plots.basin import basin_figure
    from rotorrub.transients.basin_store import load_basin

    store, png = tmp_path / "b.zarr", tmp_path / "b.png"
    made = subprocess.run([sys.executable, "-m", "rotorrub", "basin", "--speed", "3.39", "--e", "0.353", "--mu", "0.1",
                           "--x", "phi_x:-2:2:5", "--y", "phi_y:-2:2:5", "--periods", "300", "--out", str(store),
                           "-q", "--workers", "0"], capture_output=True, text=True, timeout=600)
    assert made.returncode == 0, made.stderr
    out = subprocess.run([sys.executable, "-m", "rotorrub", "plot", str(store), "--kind", "basin", "--out", str(png)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ax = basin_figure(load_basin(store)).axes[0]
    assert ax.get_aspect() == 1.0  # φx and φy on the same scale
    circle = [line for line in ax.get_lines() if len(line.get_xdata()) > 100]
    assert circle and np.allclose(np.hypot(circle[0].get_xdata(), circle[0].get_ydata()), 1.0)
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("%" in t for t in texts) and any("clearance" in t for t in texts)
