"""One block of starts of a basin map: each run until it settles on a reference attractor, or for the full periods.

:func:`run_starts` is what a worker computes (:mod:`rotorrub.transients.execute`
sends it blocks of starts); :func:`_summary` the multi-start summary of a
full-length run (status, motion code, periodicity, envelope), the one the
labelling rule compares (:mod:`rotorrub.transients.basins`, step 3).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..analysis.motion import classify_motion, periodicity_details
from ..model.parameters import RotorParameters, SimulationSettings
from ..solver.simulate import run_point
from ..vocabulary import Motion, PointStatus
from .early_stop import References, settle


def _summary(res) -> dict[str, Any]:
    """The multi-start summary of a full-length response (status, motion code, periodicity, envelope)."""
    if not res.ok:
        return {"status": PointStatus.FAILED, "motion": int(Motion.NOT_ANALYSED), "periodicity": "",
                "r_min": math.nan, "r_max": math.nan, "reason": res.status}
    motion = Motion.from_label(classify_motion(res)["motion"])
    per = periodicity_details(res)["periodicity"] or ""
    return {"status": PointStatus.OK, "motion": int(motion), "periodicity": per,
            "r_min": res.r_min, "r_max": res.r_max, "reason": ""}


def run_starts(params: RotorParameters, settings: SimulationSettings, states: np.ndarray, references: References,
               early_stop: bool = True, block: int = 25, settle_periods: int = 100) -> dict[str, np.ndarray]:
    """Run the starts ``states`` ``(k, 4)``: per start the reference index it settled on (−1: none) and its summary."""
    k = states.shape[0]
    out = {
        "settled": np.full(k, -1, dtype=np.int16),
        "periods": np.zeros(k, dtype=np.int32),
        "status": np.full(k, int(PointStatus.FAILED), dtype=np.int8),
        "motion": np.zeros(k, dtype=np.int8),
        "r_min": np.full(k, np.nan),
        "r_max": np.full(k, np.nan),
        "periodicity": np.full(k, "", dtype=object),
        "reason": np.full(k, "", dtype=object),
        "steps": np.zeros(k, dtype=np.int64),
    }
    for i in range(k):
        x0 = states[i]
        if early_stop:
            res = settle(params, settings, x0, references, block=block, settle_periods=settle_periods)
            out["periods"][i], out["steps"][i] = res.periods, res.steps
            if res.early_stopped:
                a = references.attractors[res.attractor]
                out["settled"][i] = res.attractor
                out["status"][i] = int(PointStatus.OK)
                out["motion"][i] = int(a.motion)
                out["r_min"][i], out["r_max"][i] = a.r_min, a.r_max
                out["periodicity"][i] = a.periodicity
                continue
            if res.response is None:
                out["reason"][i] = res.status
                continue
            s = _summary(res.response)
        else:
            resp = run_point(params, settings, x0)
            out["periods"][i], out["steps"][i] = settings.periods, resp.steps
            s = _summary(resp)
        out["status"][i] = int(s["status"])
        out["motion"][i] = s["motion"]
        out["r_min"][i], out["r_max"][i] = s["r_min"], s["r_max"]
        out["periodicity"][i] = s["periodicity"]
        out["reason"][i] = s["reason"]
    return out


__all__ = ["run_starts"]
