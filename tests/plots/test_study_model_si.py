"""``plot --kind bifurcation --units si`` of a [model] store: rpm and µm at the contact from the model's scales.

The model is a Jeffcott rotor written as matrices (M = m I, C = c I, K = k I,
no gyroscopic term) with a clearance far above its unbalance response, so the
steady orbit at the contact is the circle of the linear closed form
r = U Ω² / |k − m Ω² + i c Ω| (SI), and the model's units are known by hand:
length L = the clearance, time T = 1/ω1 = sqrt(m/k) (docs/ndof.md §1).
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from rotorrub.plots.study import model_physical_dataset, plot_bifurcation
from rotorrub.study.store import open_results

MASS, STIFF, DAMP = 2.0, 800.0, 8.0           # kg, N/m, N s/m: ω1 = 20 rad/s, ζ = 0.1
CLEARANCE, UNBALANCE = 1e-3, 1e-5            # m, kg m
T = math.sqrt(MASS / STIFF)                  # 0.05 s, the model's time unit
SPEEDS = (0.5, 0.8)                          # Ω T: 10 and 16 rad/s

MODEL = """
[model]
kind = "matrices"
file = "jeffcott.npz"
speed = "100 rpm"
[[contact]]
dofs = [0, 1]
clearance = "1 mm"
stiffness = "1e5 N/m"
mu = 0.0
[[unbalance]]
dofs = [0, 1]
value = "1e-5 kg*m"
"""

STUDY = """
[model]
file = "jeffcott.toml"
[grid]
speed = [0.5, 0.8]
[settings]
periods = 150
keep = 20
"""


def rotorrub(*args):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("model_si")
    eye = np.eye(2)
    np.savez(tmp / "jeffcott.npz", M=MASS * eye, C=DAMP * eye, G=0.0 * eye, K=STIFF * eye)
    (tmp / "jeffcott.toml").write_text(MODEL)
    (tmp / "study.toml").write_text(STUDY)
    out = tmp / "s.zarr"
    proc = rotorrub("sweep", str(tmp / "study.toml"), "--out", str(out), "--workers", "1")
    assert proc.returncode == 0, proc.stderr
    return out


def closed_form_um(speed_model: float) -> float:
    w = speed_model / T
    return UNBALANCE * w**2 / abs(STIFF - MASS * w**2 + 1j * DAMP * w) * 1e6


def test_the_store_records_the_model_scales(store):
    sc = open_results(store).attrs["model_scales"]
    assert sc["length_m"] == pytest.approx(CLEARANCE, rel=1e-12)
    assert sc["time_s"] == pytest.approx(T, rel=1e-9)


def test_si_speed_is_rpm_and_r_at_the_contact_is_um(store):
    ds = open_results(store)
    si = model_physical_dataset(ds)
    assert si["speed"].attrs["units"] == "rpm"
    np.testing.assert_allclose(si["speed"].values, np.array(SPEEDS) / T * 60 / (2 * math.pi), rtol=1e-9)
    for i, s in enumerate(SPEEDS):
        r_model = float(ds["contact_r_max"].isel(speed=i, contact=0))
        r_um = float(si["contact_r_max"].isel(speed=i, contact=0))
        assert r_um == pytest.approx(r_model * CLEARANCE * 1e6, rel=1e-12)   # the scale, by hand
        for name in ("contact_r_max", "contact_r_min"):                      # the physics, closed form
            assert float(si[name].isel(speed=i, contact=0)) == pytest.approx(closed_form_um(s), rel=2e-3)
    assert si.attrs["contact_clearance"] == pytest.approx([1000.0])


def test_the_figure_draws_the_range_and_the_dashed_clearance(store):
    fig = plot_bifurcation(model_physical_dataset(open_results(store)))
    ax = fig.axes[0]
    assert "rpm" in ax.get_xlabel() and "µm" in ax.get_ylabel()
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert [tuple(ln.get_ydata()) for ln in dashed] == [(1000.0, 1000.0)]
    segments = np.concatenate([c.get_segments() for c in ax.collections])
    tops = sorted(float(seg[:, 1].max()) for seg in segments)
    np.testing.assert_allclose(tops, [closed_form_um(s) for s in SPEEDS], rtol=2e-3)


def test_plot_cli_si_on_a_model_store(store, tmp_path):
    proc = rotorrub("plot", str(store), "--kind", "bifurcation", "--units", "si", "--out", str(tmp_path / "b.png"))
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "b.png").stat().st_size > 0
    proc = rotorrub("plot", str(store), "--kind", "waterfall", "--units", "si", "--out", str(tmp_path / "w.png"))
    assert proc.returncode == 2 and "units" in proc.stderr and "Traceback" not in proc.stderr
