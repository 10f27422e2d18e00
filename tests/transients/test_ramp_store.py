"""A ramp on disk (rotorrub.transients.ramp_store): runup --out, load_ramp, plot --kind spectrogram."""

import subprocess
import sys

import numpy as np
import pytest

from rotorrub.model.parameters import ParameterError, RotorParameters, SimulationSettings
from rotorrub.transients.ramp_store import load_ramp, save_ramp
from rotorrub.transients.runup import ramp


def test_a_ramp_round_trips_through_its_store(tmp_path):
    up = ramp(RotorParameters(speed=3.0, e=0.353, mu=0.1), 3.0, 3.6, 1e-2, SimulationSettings(samples_per_period=16),
              lead_in=20)
    back = load_ramp(save_ramp(up, tmp_path / "r.zarr"))
    for name in ("t", "y", "speed", "r_max", "r_min", "motion"):
        np.testing.assert_array_equal(getattr(back, name), getattr(up, name))
    assert (back.params, back.rate, back.status, back.lead_in) == (up.params, up.rate, up.status, up.lead_in)
    with pytest.raises(ParameterError, match="^store: .*not a ramp store"):
        load_ramp(_basin_like(tmp_path))


def _basin_like(tmp_path):
    import xarray as xr

    xr.Dataset(attrs={"kind": "basin"}).to_zarr(tmp_path / "other.zarr", consolidated=False)
    return tmp_path / "other.zarr"


def test_plot_kind_spectrogram_draws_a_stored_ramp_with_a_colour_bar(tmp_path):
    store, png = tmp_path / "up.zarr", tmp_path / "up.png"
    run = subprocess.run([sys.executable, "-m", "rotorrub", "runup", "--from", "3", "--to", "3.6", "--rate", "1e-2",
                          "--e", "0.353", "--mu", "0.1", "--out", str(store)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    again = subprocess.run([sys.executable, "-m", "rotorrub", "runup", "--from", "3", "--to", "3.6", "--rate", "1e-2",
                            "--out", str(store)], capture_output=True, text=True, timeout=300)
    assert again.returncode == 2 and "out" in again.stderr  # refused before any work: the store exists
    out = subprocess.run([sys.executable, "-m", "rotorrub", "plot", str(store), "--kind", "spectrogram", "--out", str(png)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    from rotorrub.plots.runup import ramp_figure

    fig = ramp_figure(load_ramp(store))
    assert len(fig.axes) == 3 and "log10" in fig.axes[2].get_ylabel()  # trace, spectrogram, its colour bar
