"""Attractor shares along a parameter for any model (docs/shares.md, docs/models.md).

The same draws, features, matching and intervals as
:mod:`rotorrub.transients.shares`, for a :class:`~rotorrub.model.interface.Model`:
the disturbance set names the model's ``state_names`` (the other states at
``model.x0()``), the parameter is one of ``model.parameters()``, and every
start runs the full ``settings.periods`` (no early stopping: the capture test
and the no-contact certificate are the built-in rotor's), analysed at the
model's first contact (motion class, ``r_min``/``r_max``, whirl direction,
dominant frequency of the contact's whirl). Starts share an attractor under the
multi-start rule (:func:`rotorrub.study.segment.label_attractors`), labelled
in draw order, so the numbers are the same for any number of workers.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from ..model.parameters import ParameterError, SimulationSettings
from ..vocabulary import Motion, PointStatus
from .disturbance import Disturbance
from .shares import OUT_SUFFIXES, AttractorShares, _check_count, _check_number, _features, track_attractors


def _model_start(model, settings, x0) -> dict[str, Any]:
    """One start of a model: its summary and features (a worker's task)."""
    from ..analysis.motion import classify_motion, periodicity_details
    from ..solver.simulate import run_point
    from ..study.sweep import single_threaded_blas

    with single_threaded_blas():
        res = run_point(model, settings, x0)
        if not res.ok:
            return {"status": int(PointStatus.FAILED), "motion": int(Motion.NOT_ANALYSED), "periodicity": "",
                    "r_min": math.nan, "r_max": math.nan, "whirl": 0, "frequency": math.nan,
                    "point": np.zeros(len(x0))}
        c = classify_motion(res)
        motion = Motion.from_label(c["motion"])
        out = {"status": int(PointStatus.OK), "periodicity": periodicity_details(res)["periodicity"] or "",
               "r_min": float(c["r_min"]), "r_max": float(c["r_max"]), "point": res.poincare[-1].copy()}
        out.update(_features(res, motion))
        return out


def _map(starts, model, settings, workers) -> list[dict]:
    """:func:`_model_start` of every start, in order: on the shared worker processes or here (``workers=0``)."""
    from ..study.backends import shared_pool
    from .execute import _default_workers

    pool = shared_pool(_default_workers() if workers is None else int(workers)) if workers != 0 else None
    if pool is None:
        return [_model_start(model, settings, x0) for x0 in starts]
    n = len(starts)
    return list(pool.map(_model_start, [model] * n, [settings] * n, list(starts), chunksize=max(1, n // 32)))


def model_shares(model, along: str, values, n: int = 200, disturbance: str | None = None, seed: int = 1,
                 settings: SimulationSettings | None = None, *, match_tol: float = 0.5,
                 attractor_tol: float = 0.01, workers: int | None = None) -> AttractorShares:
    """Attractor shares of ``model`` at each of ``values`` of its parameter ``along`` (module docstring).

    ``disturbance``: a box or ball over ``model.state_names`` (default: the
    first two states in ``[−2, 2]``).
    """
    from ..study.backends import shared_workers
    from ..study.segment import label_attractors

    settings = SimulationSettings() if settings is None else settings
    names = [k for k in model.parameters() if k != "speed_rate"]
    if along not in names:
        raise ParameterError("along", f"got {along!r}; allowed: one of the model's values {', '.join(names)}")
    if model.speed_rate != 0.0:
        raise ParameterError("speed_rate", "allowed: 0 (shares are taken at a steady operating point)")
    values = np.asarray(values, dtype=float).ravel()
    if values.size < 1 or not np.all(np.isfinite(values)):
        raise ParameterError("values", f"got {values.size} values; allowed: one or more finite numbers")
    models = [model.replace(**{along: float(v)}) for v in values]  # every value checked before any work
    for name, value in (("match_tol", match_tol), ("attractor_tol", attractor_tol)):
        _check_number(name, value)
    _check_count("n", n)
    _check_count("seed", seed, 0, 2**63 - 1)
    if workers is not None:
        _check_count("workers", workers, 0, 4096)
    states = tuple(model.state_names)
    if disturbance is None:
        disturbance = f"box:{states[0]}=-2:2,{states[1]}=-2:2"
    disturbance = disturbance if isinstance(disturbance, Disturbance) else Disturbance.parse(disturbance, states)
    draws = disturbance.draw(int(n), int(seed), base=model.x0())

    def compute(j, seeds):
        t0 = time.perf_counter()
        results = _map(draws, models[j], settings, workers)
        labels, count = label_attractors(results, attractor_tol)
        features, points = [], []
        for k in range(count):
            r = results[int(np.nonzero(labels == k)[0][0])]
            features.append({key: r[key] for key in ("motion", "whirl", "frequency", "r_min", "r_max",
                                                     "periodicity")} | {"speed": float(models[j].speed)})
            points.append(r["point"])
        return {"labels": labels, "features": features, "points": points,
                "early_stopped": np.zeros(draws.shape[0], dtype=bool),
                "periods": np.full(draws.shape[0], settings.periods, dtype=np.int32),
                "reference_s": 0.0, "compute_s": time.perf_counter() - t0, "startup_s": 0.0,
                "backend": "inline" if workers == 0 else "processes",
                "workers": 1 if workers == 0 else (workers or 0)}

    t0 = time.perf_counter()
    with shared_workers():
        labels, early, periods, tracks, timing = track_attractors(values, draws.shape[0], compute, match_tol)
    timing["total_s"] = time.perf_counter() - t0
    return AttractorShares(params=model, settings=settings, along=along, values=values, disturbance=disturbance,
                           seed=int(seed), draws=draws, labels=labels, tracks=tracks, early_stopped=early,
                           periods=periods, match_tol=float(match_tol), attractor_tol=float(attractor_tol),
                           capture_tol=math.nan, timing=timing)


def run_model_shares(model, settings_opts: dict, along: str, *, n: int = 200, disturbance: str | None = None,
                     seed: int = 1, match_tol: float = 0.5, workers=None, out=None) -> AttractorShares:
    """``rotorrub shares --model FILE``: validate everything (``out`` included), then compute."""
    from .disturbance import parse_along

    name, values = parse_along(along, list(model.parameters()))
    if out is not None and not str(out).endswith(OUT_SUFFIXES):
        raise ParameterError("out", f"got {str(out)!r}; allowed: a file ending in {', '.join(OUT_SUFFIXES)}")
    return model_shares(model, name, values, n=n, disturbance=disturbance, seed=seed,
                        settings=SimulationSettings(**settings_opts), match_tol=match_tol, workers=workers)


__all__ = ["model_shares", "run_model_shares"]
