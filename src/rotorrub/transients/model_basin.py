"""Basin maps of any model over two of its state coordinates (docs/models.md).

A grid of initial states — two state entries of a
:class:`~rotorrub.model.interface.Model` on the axes (by their names in
``model.state_names``), the others fixed (default: ``model.x0()``) — each run
for the full ``settings.periods`` (:func:`rotorrub.solver.simulate.run_point`;
no early stopping, unlike the built-in rotor's :mod:`.basins`) and analysed at
the first contact (motion, radius range, periodicity). Starts share an
attractor when their motion class agrees and their ``r_min``
and ``r_max`` agree within ``attractor_tol·max(1, r)`` (the rule of the
sweeps' multi-start, :func:`rotorrub.study.segment.label_attractors`);
attractors are numbered in the grid's row-major order, so the map is the same
whatever the worker count. Shares carry their Wilson 95 % interval.
"""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from ..model.parameters import ParameterError, SimulationSettings
from ..vocabulary import PointStatus
from .basins import wilson_interval


def parse_axis(text: str, model, option: str) -> tuple[str, np.ndarray]:
    """``"NAME:START:STOP:NUM"`` over a state of ``model`` → ``(name, values)``."""
    parts = str(text).split(":")
    allowed = f"NAME:START:STOP:NUM with NAME one of {', '.join(model.state_names)}"
    if len(parts) != 4 or parts[0].strip() not in model.state_names:
        raise ParameterError(option, f"got {text!r}; allowed: {allowed}")
    try:
        start, stop, num = float(parts[1]), float(parts[2]), int(parts[3])
    except ValueError:
        raise ParameterError(option, f"got {text!r}; allowed: {allowed} (numbers, NUM an integer >= 1)") from None
    if not (math.isfinite(start) and math.isfinite(stop)) or num < 1:
        raise ParameterError(option, f"got {text!r}; allowed: {allowed} (finite, NUM >= 1)")
    return parts[0].strip(), np.linspace(start, stop, num)


def slice_states(model, x: tuple[str, np.ndarray], y: tuple[str, np.ndarray], fixed: dict[str, float]) -> np.ndarray:
    """``(nx, ny, n_states)`` initial states: ``model.x0()`` with the fixed entries and the two axes set."""
    if x[0] == y[0]:
        raise ParameterError("y", f"got {y[0]!r} twice; allowed: two different states")
    base = model.x0()
    for name, value in fixed.items():
        if name not in model.state_names:
            raise ParameterError("fix", f"got state {name!r}; allowed: {', '.join(model.state_names)}")
        if name in (x[0], y[0]):
            raise ParameterError(name, "is an axis of the slice; allowed: a state not on --x/--y")
        base[model.state_names.index(name)] = float(value)
    xs, ys = np.meshgrid(x[1], y[1], indexing="ij")
    out = np.broadcast_to(base, xs.shape + base.shape).copy()
    out[..., model.state_names.index(x[0])] = xs
    out[..., model.state_names.index(y[0])] = ys
    return out


def _one(task) -> dict[str, Any]:
    """One start: its motion class, periodicity and radius range at the first contact."""
    from ..analysis.motion import classify_motion, periodicity_details
    from ..solver.simulate import run_point

    model, settings, x0 = task
    res = run_point(model, settings, x0)
    if not res.ok:
        return {"status": PointStatus.FAILED, "motion": None, "periodicity": None, "r_min": math.nan,
                "r_max": math.nan}
    motion = classify_motion(res)
    return {"status": PointStatus.OK, "motion": motion["motion"],
            "periodicity": periodicity_details(res)["periodicity"], "r_min": motion["r_min"],
            "r_max": motion["r_max"]}


def model_basin(model, x: str, y: str, fixed: dict[str, float] | None = None,
                settings: SimulationSettings | None = None, attractor_tol: float = 0.01,
                workers: int | None = 0) -> dict[str, Any]:
    """The basin map of ``model`` over the states named in ``x`` and ``y`` (``"NAME:START:STOP:NUM"``; module docstring).

    Returns ``{"model", "x", "y", "shape", "labels" (nx × ny, −1 failed), "attractors": [{"label", "motion",
    "periodicity", "r_min", "r_max", "share", "share_low", "share_high"}], "failed"}``. ``workers``: 0 computes
    in this process, ``None`` or N > 0 in a pool of processes (the model is pickled to them).
    """
    settings = SimulationSettings() if settings is None else settings
    if model.speed_rate != 0.0:
        raise ParameterError("speed_rate", "allowed: 0 (a basin map is taken at a steady operating point)")
    if not (isinstance(attractor_tol, (int, float)) and math.isfinite(attractor_tol) and attractor_tol > 0.0):
        raise ParameterError("attractor_tol", f"got {attractor_tol!r}; allowed: a finite number > 0")
    # an axis is "NAME:START:STOP:NUM", or (name, values) already in model units (rotorrub.model.conversion)
    ax = (x[0], np.asarray(x[1], dtype=np.float64)) if isinstance(x, tuple) else parse_axis(x, model, "x")
    ay = (y[0], np.asarray(y[1], dtype=np.float64)) if isinstance(y, tuple) else parse_axis(y, model, "y")
    states = slice_states(model, ax, ay, dict(fixed or {}))
    flat = states.reshape(-1, model.n_states)
    tasks = [(model, settings, s) for s in flat]
    if workers == 0:
        results = [_one(t) for t in tasks]
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            results = list(pool.map(_one, tasks, chunksize=max(1, len(tasks) // 32)))
    labels = np.full(len(results), -1, dtype=np.int16)
    reps: list[dict[str, Any]] = []
    for i, res in enumerate(results):
        if res["status"] != PointStatus.OK:
            continue
        for k, rep in enumerate(reps):
            if (res["motion"] == rep["motion"]
                    and abs(res["r_max"] - rep["r_max"]) <= attractor_tol * max(1.0, abs(rep["r_max"]))
                    and abs(res["r_min"] - rep["r_min"]) <= attractor_tol * max(1.0, abs(rep["r_min"]))):
                labels[i] = k
                break
        else:
            labels[i] = len(reps)
            reps.append(res)
    total = len(results)
    attractors = []
    for k, rep in enumerate(reps):
        count = int(np.sum(labels == k))
        low, high = wilson_interval(count, total)
        attractors.append({"label": k, "motion": rep["motion"], "periodicity": rep["periodicity"],
                           "r_min": rep["r_min"], "r_max": rep["r_max"], "share": count / total,
                           "share_low": low, "share_high": high})
    return {"model": model.name, "x": {"name": ax[0], "values": ax[1].tolist()},
            "y": {"name": ay[0], "values": ay[1].tolist()}, "shape": list(states.shape[:2]),
            "labels": labels.reshape(states.shape[:2]).tolist(), "attractors": attractors,
            "failed": int(np.sum(labels < 0))}


__all__ = ["model_basin", "parse_axis", "slice_states"]
