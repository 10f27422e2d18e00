"""A model study's speed grid in rpm, swept: the store carries ``speed_rpm`` beside the model speed and the model's
units in its attributes; ``info`` shows the grid in rpm; ``plot --kind bifurcation`` draws rpm and µm by default
(docs/units.md, "Models"; issue 23)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

M, K = 12.0, 4.0e6
T = 1.0 / math.sqrt(K / M)


def _cli(*args, cwd):
    out = subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=600,
                         cwd=cwd)
    assert out.returncode == 0, out.stderr
    return out


def test_sweep_in_rpm_store_info_and_plot(tmp_path):
    import xarray as xr

    np.savez(tmp_path / "disc.npz", M=M * np.eye(2), C=2 * 0.02 * math.sqrt(K * M) * np.eye(2),
             G=np.zeros((2, 2)), K=K * np.eye(2))
    (tmp_path / "disc.toml").write_text(
        '[model]\nkind = "matrices"\nfile = "disc.npz"\nspeed = "3000 rpm"\n'
        '[[contact]]\ndofs = [0, 1]\nclearance = "100 um"\nstiffness = "2e6 N/m"\nmu = 0.1\nradius = "50 mm"\n'
        'v_min = "0.01 m/s"\n[[unbalance]]\ndofs = [0, 1]\nvalue = "1e-4 kg*m"\nphase = "0 deg"\n')
    (tmp_path / "study.toml").write_text(
        '[model]\nfile = "disc.toml"\n[grid]\nspeed = { start = "500 rpm", stop = "1500 rpm", step = "500 rpm" }\n'
        '[settings]\nperiods = 40\nkeep = 10\n[analysis]\nspectrum = false\n')
    _cli("sweep", "study.toml", "--out", "s.zarr", "--workers", "0", "-q", cwd=tmp_path)
    ds = xr.open_zarr(tmp_path / "s.zarr")
    assert ds["speed_rpm"].attrs["units"] == "rpm"
    np.testing.assert_allclose(ds["speed_rpm"].values, [500.0, 1000.0, 1500.0], rtol=1e-14)
    time_s = ds.attrs["model_scales"]["time_s"]
    assert time_s == pytest.approx(T, rel=1e-12)
    assert ds["speed"].values[2] == 1500.0 * 2.0 * math.pi / 60.0 * time_s  # the model speed, to the last bit
    assert "length" in ds.attrs["model_units"]
    info = json.loads(_cli("info", "s.zarr", "--json", cwd=tmp_path).stdout)
    speed = next(a for a in info["grid"] if a["name"] == "speed")
    assert speed["first_rpm"] == pytest.approx(500.0, rel=1e-14) and speed["last_rpm"] == pytest.approx(1500.0)
    assert "500 … 1500 rpm" in _cli("info", "s.zarr", cwd=tmp_path).stdout
    # the default figure is the SI one (rpm, µm), not the model-unit one
    for name, extra in (("default", ()), ("si", ("--units", "si")), ("nd", ("--units", "nd"))):
        _cli("plot", "s.zarr", "--kind", "bifurcation", "--out", f"{name}.png", *extra, cwd=tmp_path)
    default, si, nd = ((tmp_path / f"{n}.png").read_bytes() for n in ("default", "si", "nd"))
    assert default == si and default != nd

