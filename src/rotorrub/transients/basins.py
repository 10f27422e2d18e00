"""Basins of attraction: which attractor each start of a 2-D slice of the state space reaches.

A **basin map** is a grid of initial states ``x0 = (φx, φy, φx', φy')`` over
two of its coordinates (:data:`STATE_NAMES`: ``phi_x``, ``phi_y``,
``dphi_x``, ``dphi_y``, or the polar displacement ``r0`` / ``phase`` with
``φx = r0 cos(phase)``, ``φy = r0 sin(phase)``), the others fixed, at one
constant-speed operating point (docs/model.md §2). Each start is labelled by the
attractor it reaches, in three steps:

1. **Reference attractors** (:func:`reference_attractors`): the rest state
   (``x0``), the synchronous no-contact state when that solution exists
   (``|A| + |Z_g| < 1``, :func:`rotorrub.transients.early_stop.synchronous_state`:
   its basin may be a small island the sub-grid misses), and
   an ``n × n`` sub-grid of the map (evenly spaced grid indices, corners
   included) are run for the full ``periods`` and grouped with the
   multi-start rule (:func:`rotorrub.study.sweep.label_attractors`: same motion
   class, ``r_min`` and ``r_max`` within ``attractor_tol·max(1, r)``). This
   set is fixed before any other start runs, so every start's result depends
   only on the start itself: the map is identical for any number of workers.
2. **Every start** is integrated by :func:`rotorrub.transients.early_stop.settle`,
   which stops it as soon as it has settled on a reference attractor
   (``early_stop=False`` runs every start for the full ``periods``).
3. **Labels**: an early-stopped start takes its attractor's label; a start
   run to the end is matched against the reference attractors and then against
   the new ones found so far, **in grid order** (flat C index), with the same
   rule, so a new attractor gets the same label whatever finished first.

The **share** of attractor ``k`` is ``n_k / n`` over the successful starts,
with a Wilson score interval at 95 % (``z = 1.96``): the probability that a
start drawn uniformly from the slice reaches it, and how well the grid pins it
down (:func:`wilson_interval`; the grid is not a random sample, so the interval
is the binomial one a random sample of the same size would have).
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from ..model.parameters import ParameterError, RotorParameters, SimulationSettings, as_parameters, as_settings
from ..solver.simulate import run_point
from ..vocabulary import Motion, PointStatus
from .early_stop import Attractor, References, linear_modes, synchronous_state
from .basin_map import BasinMap, wilson_interval  # noqa: F401 - re-exported: the result of a map
from .execute import execute_starts
from .starts import _summary, run_starts  # noqa: F401 - re-exported: one block of starts
from .slice import _LONG_NAMES, STATE_NAMES, BasinAxis, BasinSlice, parse_fixed  # noqa: F401



# ---------------------------------------------------------------- one start


def reference_attractors(params: RotorParameters, settings: SimulationSettings, slice_: BasinSlice,
                         n: int = 5, attractor_tol: float = 0.01) -> tuple[list[Attractor], np.ndarray]:
    """The reference attractors (module docstring, step 1) and the reference starts ``(m, 4)`` that found them."""
    from ..study.sweep import label_attractors

    states = slice_.states()
    ix = np.unique(np.round(np.linspace(0, slice_.x.num - 1, min(n, slice_.x.num))).astype(int))
    iy = np.unique(np.round(np.linspace(0, slice_.y.num - 1, min(n, slice_.y.num))).astype(int))
    starts = [np.asarray(settings.x0, dtype=float)]
    a, zg, _, _ = linear_modes(params)
    if abs(a) + abs(zg) < 1.0 and params.zeta > 0.0:
        starts.append(np.asarray(synchronous_state(params)))  # the no-contact attractor exists: start on it
    starts += [states[i, j] for i in ix for j in iy]
    runs = [run_point(params, settings, x0) for x0 in starts]
    summaries = [_summary(res) for res in runs]
    labels, count = label_attractors(summaries, attractor_tol)
    attractors = []
    for k in range(count):
        i = int(np.nonzero(labels == k)[0][0])
        s = summaries[i]
        attractors.append(Attractor(k, Motion(s["motion"]), s["periodicity"], s["r_min"], s["r_max"],
                                    np.array(runs[i].poincare, dtype=np.float64)))
    return attractors, np.array(starts)


def assign_labels(results: dict[str, np.ndarray], attractors: list[Attractor], tol: float):
    """Labels in grid order (module docstring, step 3); returns ``(labels, attractors)`` with new ones appended.

    The reference attractors go first into :func:`rotorrub.study.sweep.label_attractors`
    (they are distinct under its rule, so they keep labels ``0 … K−1``), then
    every start in grid order: an early-stopped start carries its attractor's
    summary and so gets its label; a start run to the end gets the first
    attractor it matches, or a new label.
    """
    from ..study.sweep import label_attractors

    n = results["status"].shape[0]
    starts = [{"status": int(PointStatus.OK), "motion": int(a.motion), "r_min": a.r_min, "r_max": a.r_max}
              for a in attractors]
    starts += [{"status": int(results["status"][i]), "motion": int(results["motion"][i]),
                "r_min": float(results["r_min"][i]), "r_max": float(results["r_max"][i])} for i in range(n)]
    all_labels, count = label_attractors(starts, tol)
    if not np.array_equal(all_labels[: len(attractors)], np.arange(len(attractors))):
        raise RuntimeError("reference attractors are not distinct under the labelling rule")  # pragma: no cover
    labels = all_labels[len(attractors):]
    early = results["settled"] >= 0
    if np.any(labels[early] != results["settled"][early]):
        bad = int(np.nonzero(labels[early] != results["settled"][early])[0][0])
        raise RuntimeError(f"early-stopped start {bad} relabelled")  # pragma: no cover
    out = list(attractors)
    for k in range(len(attractors), count):
        i = int(np.nonzero(labels == k)[0][0])
        out.append(Attractor(k, Motion(int(results["motion"][i])), str(results["periodicity"][i]),
                             float(results["r_min"][i]), float(results["r_max"][i]), np.zeros((0, 4))))
    return labels.astype(np.int16), out


def basin_map(
    params: RotorParameters,
    slice_: BasinSlice,
    settings: SimulationSettings | None = None,
    *,
    early_stop: bool = True,
    attractor_tol: float = 0.01,
    capture_tol: float = 0.05,
    block: int = 25,
    settle_periods: int = 100,
    reference_grid: int = 5,
    workers: int | None = None,
    scheduler: str | None = None,
    chunk: int = 64,
    progress: bool = False,
    out=None,
    resume: bool = False,
) -> BasinMap:
    """Compute the basin map of ``slice_`` at the operating point ``params`` (module docstring).

    ``early_stop``: stop each start once it has settled (default) or run all
    for ``settings.periods``. ``workers``: local processes (default: every
    core; 0: in this process); ``scheduler``: a Dask scheduler address.
    ``out``: a Zarr store written row by row as the starts finish
    (:mod:`rotorrub.transients.basin_store`); ``resume`` continues the map a
    killed run left there, from the reference attractors stored with it.

    >>> from rotorrub.model.parameters import RotorParameters
    >>> sl = BasinSlice(BasinAxis("phi_x", -2, 2, 21), BasinAxis("phi_y", -2, 2, 21))
    >>> bm = basin_map(RotorParameters(speed=3.39, e=0.353, mu=0.1), sl)   # doctest: +SKIP
    >>> [a["motion"] for a in bm.shares()]                                  # doctest: +SKIP
    ['no_contact', 'full_rub_backward', 'bouncing']
    """
    params = as_parameters(params)  # the Python API's arguments are of their types (ParameterError otherwise)
    settings = SimulationSettings() if settings is None else as_settings(settings)
    if not isinstance(slice_, BasinSlice):
        raise ParameterError("slice", f"got a {type(slice_).__name__}; allowed: a BasinSlice, e.g. "
                                      "BasinSlice(BasinAxis('phi_x', -2, 2, 21), BasinAxis('phi_y', -2, 2, 21))")
    if params.speed_rate != 0.0:
        raise ParameterError("speed_rate", f"got {params.speed_rate!r}; allowed: 0 (a basin map is taken at a "
                                           "constant speed; use `rotorrub runup` for a ramp)")
    for name, value, low in (("attractor_tol", attractor_tol, 0.0), ("capture_tol", capture_tol, 0.0)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > low):
            raise ParameterError(name, f"got {value!r}; allowed: a finite number > 0")
    for name, value in (("block", block), ("settle_periods", settle_periods), ("reference_grid", reference_grid),
                        ("chunk", chunk)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ParameterError(name, f"got {value!r}; allowed: an integer >= 1")
    request = {"params": params.to_dict(), "settings": settings.to_dict(),
               "slice": {"x": vars(slice_.x), "y": vars(slice_.y), "fixed": dict(slice_.fixed)},
               "early_stop": bool(early_stop), "attractor_tol": float(attractor_tol),
               "capture_tol": float(capture_tol), "block": int(block), "settle_periods": int(settle_periods),
               "reference_grid": int(reference_grid)}
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 0):
        raise ParameterError("workers", f"got {workers!r}; allowed: an integer >= 0 (0: in this process)")
    client = None
    if scheduler is not None:  # reached before any work and before the store is made (as a sweep's)
        from ..study.backends import connect_scheduler

        client = connect_scheduler(scheduler)
    try:
        return _basin_map(params, slice_, settings, request, early_stop, attractor_tol, block, settle_periods,
                          reference_grid, workers, client, chunk, progress, out, resume)
    finally:
        if client is not None:
            client.close()


def _basin_map(params, slice_, settings, request, early_stop, attractor_tol, block, settle_periods, reference_grid,
               workers, scheduler, chunk, progress, out, resume) -> BasinMap:
    capture_tol = request["capture_tol"]
    store, attractors = (None, None)
    if out is not None:
        from .basin_store import BasinStore

        store, attractors = BasinStore.open(out, request, slice_, resume)
    try:
        return _map_into(store, attractors, params, slice_, settings, request, early_stop, attractor_tol, block,
                         settle_periods, reference_grid, workers, scheduler, chunk, progress, capture_tol)
    finally:
        if store is not None:
            store.release()


def _map_into(store, attractors, params, slice_, settings, request, early_stop, attractor_tol, block, settle_periods,
              reference_grid, workers, scheduler, chunk, progress, capture_tol) -> BasinMap:
    t0 = time.perf_counter()
    if attractors is None:
        attractors, ref_starts = reference_attractors(params, settings, slice_, reference_grid, attractor_tol)
        if store is not None:
            store.create(attractors, ref_starts)
            store.acquire()
    else:
        ref_starts = store.reference_starts()
    references = References.build(attractors, capture_tol)
    t_ref = time.perf_counter() - t0
    states = slice_.states()
    flat = states.reshape(-1, 4)
    task = {"params": params, "settings": settings, "references": references, "early_stop": bool(early_stop),
            "block": int(block), "settle_periods": int(settle_periods)}
    if store is None:
        res, info = execute_starts(task, flat, workers, scheduler, int(chunk), progress)
    else:
        ny = slice_.shape[1]
        done = store.done_rows()
        rows_per_piece = max(1, int(chunk) // ny)
        pending = [i for i in range(slice_.shape[0]) if not done[i]]
        pieces, i = [], 0
        while i < len(pending):  # consecutive pending rows, a few per task
            j = i
            while j + 1 < len(pending) and pending[j + 1] == pending[j] + 1 and j + 1 - i < rows_per_piece:
                j += 1
            pieces.append((pending[i] * ny, (pending[j] + 1) * ny))
            i = j + 1
        _, info = execute_starts(task, flat, workers, scheduler, int(chunk), progress, pieces=pieces,
                                 on_result=lambda a, b, part: store.write_rows(a // ny, b // ny, part),
                                 initial=int(np.sum(done)) * ny)
        res = store.read_results()
    labels, all_attractors = assign_labels(res, attractors, attractor_tol)
    shape = slice_.shape
    basin = BasinMap(
        params=params, settings=settings, slice=slice_,
        labels=labels.reshape(shape), attractors=all_attractors,
        early_stopped=(res["settled"] >= 0).reshape(shape), periods=res["periods"].reshape(shape),
        motion=res["motion"].reshape(shape), r_min=res["r_min"].reshape(shape), r_max=res["r_max"].reshape(shape),
        status=np.where(res["status"] == PointStatus.OK, int(PointStatus.OK), int(PointStatus.FAILED))
        .astype(np.int8).reshape(shape),
        reason=res["reason"].reshape(shape), states=states, reference_starts=ref_starts,
        attractor_tol=float(attractor_tol), capture_tol=float(capture_tol),
        timing={"reference_s": t_ref, **info,
                "points_per_s": (sum(b - a for a, b in pieces) if store is not None else flat.shape[0])
                / info["compute_s"] if info["compute_s"] > 0 else math.nan},
    )
    if store is not None:
        store.finish(basin)
    return basin


def run_basin(options: dict[str, Any], x_axis: str, y_axis: str, fixed=(), *, attractor_tol: float = 0.01,
              capture_tol: float = 0.05, early_stop: bool = True, out=None, resume: bool = False, plot_path=None, workers=None,
              scheduler=None, progress: bool = False, figure=None) -> dict[str, Any]:
    """The one library call behind ``rotorrub basin``: validate, map, save; the JSON-ready report.

    ``plot_path``: where ``figure(basin, plot_path)`` — the plot layer's saver, given by the caller above
    (:func:`rotorrub.plots.basin.save_basin_figure`) — saves the map.
    """
    from ..solver.simulate import split_options

    model_opts, settings_opts = split_options(options)
    if "speed" not in model_opts:
        raise ParameterError("speed", "required; allowed: a finite number > 0")
    params = RotorParameters(**model_opts)
    settings = SimulationSettings(**settings_opts)
    slice_ = BasinSlice(BasinAxis.parse(x_axis, "x"), BasinAxis.parse(y_axis, "y"), parse_fixed(fixed))
    if workers is not None and (isinstance(workers, bool) or int(workers) < 0):
        raise ParameterError("workers", f"got {workers!r}; allowed: an integer >= 0 (0: in this process)")
    if resume and out is None:
        raise ParameterError("resume", "needs --out STORE.zarr (the store to continue)")
    bm = basin_map(params, slice_, settings, early_stop=early_stop, attractor_tol=attractor_tol,
                   capture_tol=capture_tol,
                   workers=workers, scheduler=scheduler, progress=progress, out=out, resume=resume)
    report = bm.to_dict()
    if out is not None:
        report["out"] = str(out)
    if plot_path is not None:
        if figure is None:
            raise TypeError("plot_path needs figure=, the function that saves it (rotorrub.plots.basin.save_basin_figure)")
        figure(bm, plot_path)
        report["plot"] = str(plot_path)
    return report


__all__ = ["BasinAxis", "BasinMap", "BasinSlice", "STATE_NAMES", "assign_labels", "basin_map",
           "parse_fixed", "reference_attractors", "run_basin", "run_starts", "wilson_interval"]
