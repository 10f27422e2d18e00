"""A computed basin map as data: labels, attractors and their shares with Wilson intervals (docs/transients.md).

:class:`BasinMap` is what :func:`rotorrub.transients.basins.basin_map` returns
and :func:`rotorrub.transients.basin_store.load_basin` reads back; the share of
attractor ``k`` is ``n_k / n`` over the successful starts with a Wilson score
interval at 95 % (:func:`wilson_interval`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.parameters import RotorParameters, SimulationSettings
from ..vocabulary import Motion, PointStatus
from .slice import _LONG_NAMES, BasinSlice

# variable-length strings in the store (Zarr's "string" data type), as in rotorrub.study.layout
_STRING = np.dtypes.StringDType() if hasattr(np.dtypes, "StringDType") else np.dtype(object)


def wilson_interval(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval of a binomial share ``k/n``: ``(p̂ + z²/2n ± z·sqrt(p̂(1−p̂)/n + z²/4n²)) / (1 + z²/n)``."""
    if n <= 0:
        return (math.nan, math.nan)
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def _json_ready(value):
    if isinstance(value, dict):
        return {k: _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


@dataclass
class BasinMap:
    """A computed basin map.

    ``labels`` ``(nx, ny)`` (−1: the start failed), ``attractors`` (reference
    ones first, then new ones in grid order), ``early_stopped`` and ``periods``
    per start, ``states`` the initial states ``(nx, ny, 4)``; ``timing``
    ``{"reference_s", "startup_s", "compute_s", "backend", "workers", "points_per_s"}``
    (the reference runs, starting the workers, and the starts, measured apart).
    """

    params: RotorParameters
    settings: SimulationSettings
    slice: BasinSlice
    labels: np.ndarray
    attractors: list
    early_stopped: np.ndarray
    periods: np.ndarray
    motion: np.ndarray
    r_min: np.ndarray
    r_max: np.ndarray
    status: np.ndarray
    reason: np.ndarray
    states: np.ndarray
    reference_starts: np.ndarray
    attractor_tol: float
    capture_tol: float
    timing: dict

    @property
    def shape(self) -> tuple[int, int]:
        return self.slice.shape

    def shares(self) -> list[dict[str, Any]]:
        """Per attractor ``{"label", "motion", "periodicity", "r_min", "r_max", "share", "share_low", "share_high", "count"}``."""
        ok = self.labels >= 0
        n = int(np.sum(ok))
        out = []
        for a in self.attractors:
            k = int(np.sum(self.labels == a.label))
            lo, hi = wilson_interval(k, n)
            d = a.to_dict()
            d.update(share=k / n if n else math.nan, share_low=lo, share_high=hi, count=k)
            out.append(d)
        return out

    @property
    def early_stopped_share(self) -> float:
        return float(np.mean(self.early_stopped))

    @property
    def failed(self) -> int:
        return int(np.sum(self.labels < 0))

    def to_dict(self) -> dict[str, Any]:
        """The JSON form of ``rotorrub basin --json`` (non-finite numbers as ``None``)."""
        return _json_ready({
            "attractors": self.shares(),
            "shape": list(self.shape),
            "early_stopped": self.early_stopped_share,
            "failed": self.failed,
            "mean_periods": float(np.mean(self.periods)),
            "params": self.params.to_dict(),
            "timing": self.timing,
        })

    def to_dataset(self):
        """The map as an :class:`xarray.Dataset` (the two slice states as coordinates)."""
        import json

        import xarray as xr

        xn, yn = self.slice.x.name, self.slice.y.name
        coords = {xn: (xn, self.slice.x.values, {"long_name": _LONG_NAMES[xn], "units": "1"}),
                  yn: (yn, self.slice.y.values, {"long_name": _LONG_NAMES[yn], "units": "1"}),
                  "attractor": ("attractor", np.arange(len(self.attractors)))}
        dims = (xn, yn)
        shares = self.shares()
        ds = xr.Dataset(
            {
                "label": (dims, self.labels, {"long_name": "attractor reached", "flag_note": "-1: failed start"}),
                "early_stopped": (dims, self.early_stopped, {"long_name": "stopped once settled on an attractor"}),
                "periods": (dims, self.periods, {"long_name": "forcing periods integrated", "units": "1"}),
                "motion": (dims, self.motion, {"long_name": "motion class",
                                               "flag_values": [int(m) for m in Motion],
                                               "flag_meanings": " ".join(Motion.labels())}),
                "r_min": (dims, self.r_min, {"long_name": "smallest r over the kept window", "units": "1"}),
                "r_max": (dims, self.r_max, {"long_name": "largest r over the kept window", "units": "1"}),
                "status": (dims, self.status, {"long_name": "point status",
                                               "flag_values": [int(s) for s in PointStatus],
                                               "flag_meanings": " ".join(s.label for s in PointStatus)}),
                "reason": (dims, np.asarray(self.reason, dtype=str).astype(_STRING), {"long_name": "why a start failed"}),
                "initial_state": (dims + ("state",), self.states, {"long_name": "initial state (phi_x, phi_y, phi_x', phi_y')"}),
                "attractor_motion": ("attractor", np.array([int(a.motion) for a in self.attractors], dtype=np.int8),
                                     {"flag_values": [int(m) for m in Motion],
                                      "flag_meanings": " ".join(Motion.labels())}),
                "attractor_periodicity": ("attractor", np.array([a.periodicity for a in self.attractors],
                                                                dtype=str).astype(_STRING)),
                "attractor_r_min": ("attractor", [a.r_min for a in self.attractors]),
                "attractor_r_max": ("attractor", [a.r_max for a in self.attractors]),
                "share": ("attractor", [s["share"] for s in shares], {"long_name": "share of the slice"}),
                "share_low": ("attractor", [s["share_low"] for s in shares], {"long_name": "Wilson 95% lower bound"}),
                "share_high": ("attractor", [s["share_high"] for s in shares], {"long_name": "Wilson 95% upper bound"}),
            },
            coords=coords,
            attrs={
                "kind": "basin",
                "params": json.dumps(self.params.to_dict()),
                "settings": json.dumps(self.settings.to_dict()),
                "fixed_states": json.dumps(self.slice.fixed),
                "attractor_tol": self.attractor_tol,
                "capture_tol": self.capture_tol,
                "early_stopped_share": self.early_stopped_share,
            },
        )
        return ds

    def save(self, path) -> None:
        """Write :meth:`to_dataset` to a Zarr store (replaced if it exists)."""
        import warnings

        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Consolidated metadata", category=UserWarning)
            self.to_dataset().to_zarr(str(path), mode="w", consolidated=False)


__all__ = ["BasinMap", "wilson_interval"]
