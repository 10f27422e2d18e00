"""The transient figures draw from real results (a ramp pair, a steady sweep-like Dataset)."""

import numpy as np
import xarray as xr

from rotorrub.model.parameters import RotorParameters
from rotorrub.plots.runup import hysteresis_figure, save_hysteresis_figure, save_ramp_figure
from rotorrub.transients.runup import runup_coastdown, synchronous_amplitude, synchronous_state


def test_ramp_and_hysteresis_figures(tmp_path):
    p = RotorParameters(speed=2.5, e=0.353, mu=0.1)
    up, down = runup_coastdown(p, 2.5, 3.5, 2e-2, lead_in=0, x0=synchronous_state(p))
    speeds = np.linspace(2.5, 3.5, 5)
    amp = synchronous_amplitude(p, speeds)
    steady = xr.Dataset({"r_max": ("speed", amp), "r_min": ("speed", amp)}, coords={"speed": speeds})
    fig = hysteresis_figure(up, down, steady)
    ax = fig.axes[0]
    assert ax.get_xlabel().startswith("instantaneous speed")
    assert len(ax.collections) == 1  # the steady bars
    for path in (save_ramp_figure(up, tmp_path / "up.png"), save_hysteresis_figure(up, down, tmp_path / "h.svg")):
        assert path.stat().st_size > 1000
