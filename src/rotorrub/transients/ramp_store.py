"""A run-up or coast-down on disk: ``rotorrub runup --out RAMP.zarr`` writes it, ``plot --kind spectrogram`` reads it.

The store holds the ramp's samples (``t``, the four states ``y``) and its
per-revolution summary (``speed``, ``r_max``, ``r_min``, ``motion``), with the
parameters, settings, rate and status as attributes (``kind = "ramp"``), so that
:func:`load_ramp` gives back the :class:`~rotorrub.transients.runup.RampResponse`
the figures (:func:`rotorrub.plots.runup.ramp_figure`: trace and spectrogram) need.
"""

from __future__ import annotations

import json
from dataclasses import fields
from pathlib import Path

import numpy as np

from ..model.parameters import ParameterError, RotorParameters, SimulationSettings
from .runup import RampResponse

KIND = "ramp"


def save_ramp(response: RampResponse, path) -> Path:
    """Write ``response`` to the Zarr store ``path`` (a new folder)."""
    import xarray as xr

    ds = xr.Dataset(
        {
            "y": (("sample", "state"), np.asarray(response.y, dtype=np.float64),
                  {"long_name": "state (phi_x, phi_y, phi_x', phi_y') of the ramp's samples", "units": "1"}),
            "r_max": ("revolution", np.asarray(response.r_max, dtype=np.float64), {"long_name": "largest r of a revolution"}),
            "r_min": ("revolution", np.asarray(response.r_min, dtype=np.float64), {"long_name": "smallest r of a revolution"}),
            "motion": ("revolution", np.asarray(response.motion, dtype=np.int8), {"long_name": "motion class code"}),
        },
        coords={
            "t": ("sample", np.asarray(response.t, dtype=np.float64), {"long_name": "tau from the start of the ramp"}),
            "speed": ("revolution", np.asarray(response.speed, dtype=np.float64), {"long_name": "mean spin speed"}),
        },
        attrs={"kind": KIND, "params": json.dumps(response.params.to_dict()),
               "settings": json.dumps(response.settings.to_dict()), "speed_from": response.speed_from,
               "speed_to": response.speed_to, "rate": response.rate, "status": response.status,
               "lead_in": response.lead_in},
    )
    path = Path(path)
    ds.to_zarr(path, mode="w-", consolidated=False)
    return path


def load_ramp(path) -> RampResponse:
    """The :class:`RampResponse` a ramp store holds; a ParameterError naming ``store`` for anything else."""
    import xarray as xr

    try:
        ds = xr.open_zarr(str(path), consolidated=False)
    except Exception as exc:  # noqa: BLE001
        raise ParameterError("store", f"{str(path)!r} is not a readable Zarr store ({exc})") from None
    if ds.attrs.get("kind") != KIND:
        raise ParameterError("store", f"{str(path)!r} is not a ramp store; allowed: a store `rotorrub runup --out` wrote")
    init = {f.name for f in fields(RotorParameters) if f.init}
    params = RotorParameters(**{k: v for k, v in json.loads(ds.attrs["params"]).items() if k in init})
    sinit = {f.name for f in fields(SimulationSettings) if f.init}
    settings = SimulationSettings(**{k: v for k, v in json.loads(ds.attrs["settings"]).items() if k in sinit})
    return RampResponse(params=params, settings=settings, speed_from=float(ds.attrs["speed_from"]),
                        speed_to=float(ds.attrs["speed_to"]), rate=float(ds.attrs["rate"]),
                        t=np.asarray(ds["t"].values), y=np.asarray(ds["y"].values), speed=np.asarray(ds["speed"].values),
                        r_max=np.asarray(ds["r_max"].values), r_min=np.asarray(ds["r_min"].values),
                        motion=np.asarray(ds["motion"].values), status=str(ds.attrs["status"]),
                        lead_in=int(ds.attrs["lead_in"]), elapsed_s=0.0)


__all__ = ["load_ramp", "save_ramp"]
