"""Two-parameter motion maps from branches, with the continued boundary curves over them (docs/maps.md §4).

``motion_map(params, first, first_values, second, second_values)`` charts which
steady states exist and are stable over a grid: at each value of the second
parameter (a *row*) it continues, in the first parameter over the whole row,

* the synchronous whirl (rotating-frame equilibria; start at the row's low end,
  for ``speed`` from at most 0.5 so that it starts without contact), and
* the backward whirl: the periodic orbit a run from rest at the row's high end
  lands on at one reference value of the second parameter, continued in the
  second parameter there, then started on each row from the nearest stable point
  of that branch (a 20-period run from its state, Newton, continuation);

and marks each cell with the motion classes of the solutions whose stable (and
existing) intervals contain it. A cell's region is its one stable class, or
``coexistence`` where several are stable, or ``partial_rub`` *without a stable
steady state* (``unsteady``: the synchronous whirl is in contact and unstable
and no stable orbit was found — a torus or chaos with contact, which no branch
vouches for). The special points of the rows (contact, fold, Hopf of the
synchronous whirl; grazing of the backward whirl) are continued in the second
parameter (:mod:`rotorrub.continuation.codim2`), each curve once, within the box,
and the folds of the backward whirl's branch in the second parameter are
followed along the first axis (its existence boundary, :func:`existence_curves`).
The result is data (:class:`MotionMap`: ``to_dataset``, ``to_dict``); nothing
is written here.
"""

from __future__ import annotations

import contextlib
import os
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..continuation import continue_branch
from ..continuation.codim2 import Curve, both_ways
from ..continuation.frame import to_fixed
from ..model.parameters import MODEL_FIELDS, ParameterError, RotorParameters, SimulationSettings
from ..vocabulary import Motion

REGIONS = ("none_found", "no_contact", "partial_rub", "full_forward_rub", "backward_whirl", "coexistence")
#: the map region of one stable motion class
REGION_OF = {Motion.NO_CONTACT: 1, Motion.BOUNCING: 2, Motion.FULL_RUB_FORWARD: 3, Motion.FULL_RUB_BACKWARD: 4}
CURVE_SOURCES = (("equilibrium", "contact"), ("equilibrium", "fold"), ("equilibrium", "hopf"),
                 ("periodic_orbit", "grazing"))
START_PERIODS = 20  # the run that starts a row's backward whirl from a neighbouring orbit's state
#: the most cells a map may have (each row of the second parameter is one pair of continuations)
MAX_CELLS = 1_000_000


def bit(motion: Motion) -> int:
    return 1 << (int(motion) - 1)


@dataclass
class MotionMap:
    """The chart: ``stable`` / ``exists`` bitmasks (bit ``k − 1`` for :class:`Motion` ``k``) over
    ``(second, first)``, the region codes (:data:`REGIONS`), the continued curves and how it was made."""

    params: RotorParameters
    first: str
    second: str
    first_values: np.ndarray
    second_values: np.ndarray
    stable: np.ndarray
    exists: np.ndarray
    sync_contact: np.ndarray
    curves: list[Curve] = field(default_factory=list)
    #: the special points the rows' branches located: ``{"type", "solution", first, second}``
    row_points: list[dict[str, Any]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    timing: dict[str, float] = field(default_factory=dict)
    #: how an axis is shown in a machine's unit: ``{name: {"unit": "rpm", "factor": …}}`` (value = nd × factor)
    scales: dict[str, dict[str, Any]] = field(default_factory=dict)

    @property
    def unsteady(self) -> np.ndarray:
        """Cells without a stable steady state among those found (drawn as partial rub)."""
        return self.stable == 0

    @property
    def regions(self) -> np.ndarray:
        """Region codes over ``(second, first)`` (indices into :data:`REGIONS`)."""
        out = np.zeros(self.stable.shape, dtype=np.int8)
        count = np.zeros(self.stable.shape, dtype=int)
        for motion, code in REGION_OF.items():
            has = (self.stable & bit(motion)) != 0
            out[has] = code
            count += has
        out[count > 1] = REGIONS.index("coexistence")
        out[(count == 0) & self.sync_contact] = REGIONS.index("partial_rub")
        return out

    def classes_at(self, i2: int, i1: int) -> set[str]:
        """The motion labels stable at a cell (``{"bouncing"}`` for a cell without a stable steady state in contact)."""
        labels = {m.label for m in REGION_OF if self.stable[i2, i1] & bit(m)}
        if not labels and self.sync_contact[i2, i1]:
            labels = {Motion.BOUNCING.label}
        return labels

    def special_points(self) -> list[dict[str, Any]]:
        """The codim-2 points of all curves (``type``, both parameter values, the curve's kind)."""
        return [{"type": s.type, self.first: _first_of(c, s, self.first), self.second: _second_of(c, s, self.second),
                 "curve": f"{c.kind} of {c.solution}"} for c in self.curves for s in c.special]

    def to_dataset(self):
        """The map as an :class:`xarray.Dataset`: coordinates the two parameters, the masks and regions, attributes."""
        import xarray as xr

        def meta(name):
            spec = MODEL_FIELDS[name]
            return {"long_name": spec.long_name, "symbol": spec.symbol, "units": spec.units}

        dims = (self.second, self.first)
        flags = {"flag_masks": [bit(m) for m in REGION_OF], "flag_meanings": " ".join(m.label for m in REGION_OF)}
        return xr.Dataset(
            {
                "region": (dims, self.regions, {"long_name": "map region", "flag_values": list(range(len(REGIONS))),
                                               "flag_meanings": " ".join(REGIONS)}),
                "stable": (dims, self.stable, {"long_name": "motion classes of the stable steady states", **flags}),
                "exists": (dims, self.exists, {"long_name": "motion classes of the steady states found", **flags}),
                "unsteady": (dims, self.unsteady, {"long_name": "no stable steady state found"}),
            },
            coords={self.first: (self.first, self.first_values, meta(self.first)),
                    self.second: (self.second, self.second_values, meta(self.second))},
            attrs={"notes": "; ".join(self.notes), **{f"timing_{k}": v for k, v in self.timing.items()},
                   **{f"param_{k}": v for k, v in self.params.to_dict().items()}},
        )

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``rotorrub map --json``."""
        regions = self.regions
        counts = {name: int(np.sum(regions == k)) for k, name in enumerate(REGIONS)}
        return {
            "first": self.first, "second": self.second,
            self.first: [float(v) for v in self.first_values], self.second: [float(v) for v in self.second_values],
            "regions": REGIONS, "region": regions.tolist(), "counts": counts,
            "unsteady": int(np.sum(self.unsteady)),
            "curves": [c.to_dict() for c in self.curves], "special": self.special_points(),
            "row_points": self.row_points,
            "notes": self.notes, "timing": self.timing, "scales": self.scales,
        }


def _first_of(curve: Curve, s, name):
    return s.first if curve.first == name else s.second


def _second_of(curve: Curve, s, name):
    return s.second if curve.second == name else s.first


def _mark(branch, values, stable, exists, row):
    """Set the bits of each interval's motion on the cells it covers (``stable`` for the stable ones)."""
    tol = 1e-9 * (1.0 + np.max(np.abs(values)))
    for iv in branch.intervals():
        inside = (values >= iv.low - tol) & (values <= iv.high + tol)
        exists[row, inside] |= bit(iv.motion)
        if iv.stable:
            stable[row, inside] |= bit(iv.motion)


def _sync_contact(branch, values, row, out):
    """Cells where the row's synchronous whirl (on some branch point of it) is in contact and none is free."""
    free = np.zeros(len(values), dtype=bool)
    tol = 1e-9 * (1.0 + np.max(np.abs(values)))
    for iv in branch.intervals():
        if iv.motion is Motion.NO_CONTACT:
            free |= (values >= iv.low - tol) & (values <= iv.high + tol)
    out[row] = ~free


def _bw_starts(params, first, second, high1, second_values, simulation, notes):
    """States of the backward whirl at ``first = high1`` along the second parameter (a branch in it).

    The run from rest is tried at the second parameter's value in ``params`` (if on the axis), then at the axis's
    top and middle values; the first that lands on a periodic orbit starts the branch.
    """
    lo2, hi2 = float(second_values[0]), float(second_values[-1])
    own = float(getattr(params, second))
    refs = ([own] if lo2 < own <= hi2 else []) + [hi2, float(second_values[len(second_values) // 2])]
    why = ""
    for ref in dict.fromkeys(refs):
        base = params.replace(**{first: high1, second: ref})
        pts, branches = [], []
        for to in (lo2, hi2):
            if to == ref:
                continue
            b = continue_branch(base, start="orbit", vary=second, to=to, simulation=simulation)
            if not b.ok:
                why = b.reason
                break
            pts += [(p.value, p.state) for p in b.points if p.stable]
            branches.append(b)
        else:
            return pts, branches
    notes.append(f"no backward whirl from rest at {first} = {high1:g} ({second} = "
                 f"{', '.join(f'{r:g}' for r in dict.fromkeys(refs))}): {why}")
    return [], []


def _row_values(params, first, second, v, values):
    start = float(values[0])
    if first == "speed":
        start = min(start, 0.5)
    return params.replace(**{first: start, second: float(v)})


def check_axes(first: str, first_values, second: str, second_values) -> tuple[np.ndarray, np.ndarray]:
    """The two axes as arrays, checked: two different names, at least two increasing values each, at most
    :data:`MAX_CELLS` cells (a ParameterError naming the field, before any work)."""
    if first == second:
        raise ParameterError("and", f"got {second!r} twice; allowed: a parameter other than {first!r}")
    x1 = np.asarray(first_values, dtype=float)
    x2 = np.asarray(second_values, dtype=float)
    for name, x in ((first, x1), (second, x2)):
        if x.ndim != 1 or len(x) < 2 or not np.all(np.isfinite(x)) or not np.all(np.diff(x) > 0):
            raise ParameterError(name, "allowed: at least two increasing finite values")
    if x1.size * x2.size > MAX_CELLS:
        raise ParameterError(second, f"got a {x1.size} x {x2.size} grid ({x1.size * x2.size} cells); allowed: at most "
                                     f"{MAX_CELLS} cells (each row of {second} is one continuation)")
    return x1, x2


def short_settings(simulation: SimulationSettings) -> SimulationSettings:
    """The settings of the 20-period run that starts a row's backward whirl."""
    return simulation.replace(periods=START_PERIODS)


def map_starts(params, first, second, x1, x2, simulation, notes):
    """``(starts, columns)``: the stable backward-whirl states ``(value, state)`` along the second parameter at
    the first axis's high end, and the branches they come from (:func:`_bw_starts`)."""
    return _bw_starts(params, first, second, float(x1[-1]), x2, simulation, notes)


def map_row(params: RotorParameters, first: str, second: str, value: float, x1, starts, span: float,
            simulation: SimulationSettings) -> dict[str, Any]:
    """One row of the map (``second = value``): what a worker computes; it depends on nothing else.

    Returns plain data: the row's ``stable`` / ``exists`` bitmasks and ``contact`` over ``x1``, the special
    points of its branches (``branches``: what the boundary curves start from, exact floats), ``notes``.
    """
    cpu = time.process_time()
    x1 = np.asarray(x1, dtype=float)
    n = len(x1)
    stable = np.zeros((1, n), dtype=np.uint8)
    exists = np.zeros((1, n), dtype=np.uint8)
    contact = np.zeros((1, n), dtype=bool)
    notes: list[str] = []
    sync = continue_branch(_row_values(params, first, second, value, x1), vary=first, to=float(x1[-1]))
    if sync.ok:
        _mark(sync, x1, stable, exists, 0)
        _sync_contact(sync, x1, 0, contact)
    else:
        notes.append(f"synchronous row {second} = {value:g}: {sync.reason}")
    bw = None
    if starts:
        near, state = min(starts, key=lambda s: abs(s[0] - value))
        if abs(near - value) <= span:
            x0 = to_fixed(0.0, np.array(state), float(x1[-1]))
            bw = continue_branch(params.replace(**{first: float(x1[-1]), second: float(value)}), start="orbit",
                                 vary=first, to=float(x1[0]), x0=x0, simulation=short_settings(simulation))
            if bw.ok:
                _mark(bw, x1, stable, exists, 0)
            else:
                notes.append(f"backward-whirl row {second} = {value:g}: {bw.reason}")
                bw = None
    branches = [branch_record(b, solution) for b, solution in ((sync, "synchronous whirl"), (bw, "backward whirl"))
                if b is not None and b.ok]
    return {"value": float(value), "stable": stable[0], "exists": exists[0], "contact": contact[0],
            "branches": branches, "notes": notes, "cpu_s": time.process_time() - cpu}


def branch_record(branch, solution: str) -> dict[str, Any]:
    """What the map keeps of a row's branch: its kind, parameter, parameters and special points (JSON-ready,
    floats exact), enough for :func:`boundary_curves` (:func:`record_branch` gives the branch back)."""
    return {"solution": solution, "kind": branch.kind, "parameter": branch.parameter,
            "params": branch.params.to_dict(),
            "special": [{"type": s.type, "value": float(s.value), "r_max": float(s.r_max), "r_min": float(s.r_min),
                         "state": [float(v) for v in s.state], "period": None if s.period is None else float(s.period),
                         "detail": s.detail} for s in branch.special]}


def record_branch(record: dict[str, Any]):
    """The :class:`~rotorrub.continuation.branch.Branch` (special points only, no points) of a :func:`branch_record`."""
    from dataclasses import fields

    from ..continuation.branch import Branch, SpecialPoint

    init = {f.name for f in fields(RotorParameters) if f.init}
    params = RotorParameters(**{k: v for k, v in record["params"].items() if k in init})
    special = [SpecialPoint(s["type"], s["value"], s["r_max"], s["r_min"], tuple(s["state"]), s["period"], s["detail"])
               for s in record["special"]]
    return Branch(record["parameter"], record["kind"], params, special=special)


def rows_of(records) -> list[tuple[float, Any, Any]]:
    """``(value, synchronous branch, backward-whirl branch)`` per row from :func:`map_row` results."""
    out = []
    for rec in records:
        by = {b["solution"]: record_branch(b) for b in rec["branches"]}
        out.append((float(rec["value"]), by.get("synchronous whirl"), by.get("backward whirl")))
    return out


def assemble(params, first, second, x1, x2, records, notes) -> MotionMap:
    """The :class:`MotionMap` of the rows' :func:`map_row` results (in row order), without curves."""
    stable = np.stack([np.asarray(r["stable"], dtype=np.uint8) for r in records])
    exists = np.stack([np.asarray(r["exists"], dtype=np.uint8) for r in records])
    contact = np.stack([np.asarray(r["contact"], dtype=bool) for r in records])
    notes = list(notes) + [n for r in records for n in r["notes"]]
    return MotionMap(params, first, second, x1, x2, stable, exists, contact, notes=notes,
                     row_points=_row_points(rows_of(records), first, second, x1))


def compute_rows(params, first, second, x1, x2, starts, simulation, rows, workers: int = 0, done=None):
    """The :func:`map_row` results of the rows ``rows`` (indices into ``x2``), in this process (``workers = 0``)
    or on the project's local worker processes (:func:`rotorrub.study.backends.shared_pool`); ``done(j, record)``
    is called in this process as each row finishes. Each row depends only on its inputs: the results are the
    same whatever the worker count or the order rows finish in. A row's ``cpu_s`` is its own CPU time, and
    ``worker`` says whether a worker process spent it (:func:`worker_cpu`)."""
    span = float(x2[-1] - x2[0]) / max(len(x2) - 1, 1)
    args = lambda j: (params, first, second, float(x2[j]), x1, starts, span, simulation)  # noqa: E731
    out = {}
    if workers <= 0 or len(rows) <= 1:
        for j in rows:
            out[j] = map_row(*args(j))
            if done is not None:
                done(j, out[j])
        return out
    from concurrent.futures import FIRST_COMPLETED, wait

    from ..solver.warmup import prepare
    from ..study.backends import drop_shared_pool, shared_pool, shared_workers

    prepare(["trajectory", "rotating", "rotating_tangent"])  # the cache written here, once; workers only read it
    with shared_workers():
        pool = shared_pool(int(workers))
        try:
            with one_blas_thread():
                pending = {pool.submit(map_row, *args(j)): j for j in rows}
            while pending:
                finished, _ = wait(list(pending), return_when=FIRST_COMPLETED)
                for fut in sorted(finished, key=lambda f: pending[f]):
                    j = pending.pop(fut)
                    out[j] = {**fut.result(), "worker": True}
                    if done is not None:
                        done(j, out[j])
        except BaseException:
            drop_shared_pool(pool)  # never handed on: its tasks may still run
            raise
    return out


def worker_cpu(records) -> float:
    """CPU seconds the worker processes spent on rows (this process's own time is :func:`time.process_time`)."""
    return float(sum(r.get("cpu_s", 0.0) for r in records if r.get("worker")))


def map_curves(params, first, second, x1, x2, records, notes, simulation, columns=None,
               workers: int = 0) -> list[Curve]:
    """The continued curves of a map from its rows' results: the rows' special points continued in the second
    parameter (:func:`boundary_curves`, one task per kind), then the backward whirl's existence boundary
    (:func:`existence_curves`) from the branches ``columns`` of :func:`map_starts` (computed again when not
    given). The tasks are independent: on ``workers`` local processes they give the same curves as here."""
    if columns is None:
        _, columns = map_starts(params, first, second, x1, x2, simulation, [])
    rows = rows_of(records)
    tasks = [(existence_task, (columns, first, x1, x2))]
    tasks += [(curves_of_kind, (rows, first, second, x1, x2, k)) for k in range(len(CURVE_SOURCES))]
    results, cpu = run_tasks(tasks, workers)
    out = merge_curves(results[1:], notes)
    existence, existence_notes = results[0]
    notes += existence_notes
    return out + existence, cpu


def existence_task(columns, first, x1, x2):
    """:func:`existence_curves` as a task: ``(curves, notes)``."""
    notes: list[str] = []
    return existence_curves(columns, first, x1, x2, notes), notes


@contextlib.contextmanager
def one_blas_thread():
    """One BLAS thread in the worker processes started meanwhile (they inherit this environment; this process's
    is restored): two workers on two cores with a BLAS thread pool each were slower than one (measured)."""
    from ..study.backends import BLAS_THREAD_VARIABLES

    saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARIABLES}
    os.environ.update({k: "1" for k in BLAS_THREAD_VARIABLES})
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _timed(f, *args):
    cpu = time.process_time()
    out = f(*args)
    return out, time.process_time() - cpu


def run_tasks(tasks, workers: int) -> tuple[list, float]:
    """``([f(*args) for f, args in tasks], CPU seconds of the worker processes)``, on ``workers`` local worker
    processes when ``workers > 0``."""
    if workers <= 0 or len(tasks) <= 1:
        return [f(*args) for f, args in tasks], 0.0
    from ..solver.warmup import prepare
    from ..study.backends import drop_shared_pool, shared_pool, shared_workers

    prepare(["trajectory", "rotating", "rotating_tangent"])
    with shared_workers():
        pool = shared_pool(int(workers))
        try:
            with one_blas_thread():
                futures = [pool.submit(_timed, f, *args) for f, args in tasks]
            done = [f.result() for f in futures]
            return [r for r, _ in done], float(sum(c for _, c in done))
        except BaseException:
            drop_shared_pool(pool)
            raise


def motion_map(params: RotorParameters, first: str, first_values, second: str, second_values,
               simulation: SimulationSettings | None = None, curves: bool = True, workers: int = 0,
               scales=None) -> MotionMap:
    """The motion map of ``params`` over ``first_values × second_values`` (module docstring); ``workers``: local
    worker processes for the rows (0: this process; the result is the same to the last bit)."""
    x1, x2 = check_axes(first, first_values, second, second_values)
    wall, cpu = time.perf_counter(), time.process_time()
    notes: list[str] = []
    simulation = simulation or SimulationSettings()
    starts, columns = map_starts(params, first, second, x1, x2, simulation, notes)
    from ..study.backends import shared_workers

    with shared_workers():  # one set of worker processes for the rows and the curves
        done = compute_rows(params, first, second, x1, x2, starts, simulation, list(range(len(x2))), workers)
        records = [done[j] for j in range(len(x2))]
        result = assemble(params, first, second, x1, x2, records, notes)
        result.scales = dict(scales or {})
        rows_time = time.perf_counter() - wall
        curves_cpu = 0.0
        if curves:
            result.curves, curves_cpu = map_curves(params, first, second, x1, x2, records, result.notes,
                                                   simulation, columns, workers)
    result.timing = {"wall_s": round(time.perf_counter() - wall, 3),
                     "cpu_s": round(time.process_time() - cpu + worker_cpu(records) + curves_cpu, 3),
                     "rows_wall_s": round(rows_time, 3), "workers": int(workers)}
    return result


def _row_points(rows, first, second, x1) -> list[dict[str, Any]]:
    """The special points of the rows' branches inside the first axis (a fold of the backward whirl is where it
    stops existing along a row: the existence boundary at the rows' resolution)."""
    out = []
    for v, sync, bw in rows:
        for branch, solution in ((sync, "synchronous whirl"), (bw, "backward whirl")):
            for sp in (branch.special if branch is not None else []):
                if x1[0] <= sp.value <= x1[-1] and sp.type != "friction_band":
                    out.append({"type": sp.type, "solution": solution, first: float(sp.value), second: float(v)})
    return out


def _crossings(curve: Curve, first: str, second: str, value: float) -> np.ndarray:
    """The first-parameter values where ``curve`` crosses ``second = value`` (linear between its points)."""
    a, b = curve.values(first), curve.values(second)
    out = [a[k] + (a[k + 1] - a[k]) * (value - b[k]) / (b[k + 1] - b[k])
           for k in range(len(b) - 1) if (b[k] - value) * (b[k + 1] - value) <= 0 and b[k + 1] != b[k]]
    return np.array(out)


def boundary_curves(rows, first, second, x1, x2, notes, max_curves: int = 12) -> list[Curve]:
    """Continue each distinct special point of the rows in ``second`` over the box, each curve once.

    Rows are visited from the middle outwards; a special point within half a cell (of the first parameter) of a
    curve of its kind already continued is that curve's point and is skipped. The kinds
    (:data:`CURVE_SOURCES`) are independent of each other (:func:`curves_of_kind`, what a worker computes);
    their curves are merged in the order of the visit.
    """
    parts = [curves_of_kind(rows, first, second, x1, x2, k) for k in range(len(CURVE_SOURCES))]
    return merge_curves(parts, notes, max_curves)


def curves_of_kind(rows, first, second, x1, x2, source: int):
    """The curves of one kind (``CURVE_SOURCES[source]``): ``([(key, curve)], [(key, note)])``, ``key`` the
    place of its special point in the visit (row order, kind, point), so that merged they are in visit order."""
    kind, stype = CURVE_SOURCES[source]
    h1 = float(x1[1] - x1[0])
    order = sorted(range(len(rows)), key=lambda j: abs(j - (len(rows) - 1) / 2.0))
    out, notes = [], []
    for pos, j in enumerate(order):
        v, sync, bw = rows[j]
        branch = sync if kind == "equilibrium" else bw
        if branch is None:
            continue
        for k, sp in enumerate(branch.special_of(stype)):
            if not x1[0] <= sp.value <= x1[-1]:
                continue
            if any(np.any(np.abs(_crossings(c, first, second, v) - sp.value) < 0.5 * h1) for _, c in out):
                continue
            curve = both_ways(branch, sp, second, float(x2[0]), float(x2[-1]), box=(float(x1[0]), float(x1[-1])))
            if curve.ok:
                out.append(((pos, source, k), curve))
            else:
                notes.append(((pos, source, k), f"{stype} at {first} = {sp.value:g}, {second} = {v:g}: {curve.reason}"))
    return out, notes


def merge_curves(parts, notes, max_curves: int = 12) -> list[Curve]:
    """The curves of :func:`curves_of_kind` for every kind, in visit order (at most ``max_curves``); their notes
    appended to ``notes``."""
    curves = sorted((item for part, _ in parts for item in part), key=lambda kc: kc[0])
    notes += [text for _, text in sorted((item for _, part in parts for item in part), key=lambda kn: kn[0])]
    if len(curves) > max_curves:
        notes.append(f"more than {max_curves} curves: the rest are not continued")
    return [c for _, c in curves[:max_curves]]


def existence_curves(columns, first, x1, x2, notes, points: int = 28) -> list[Curve]:
    """The folds of the backward whirl on its branches in the second parameter at the first axis's high end,
    continued along the first axis (:func:`rotorrub.continuation.codim2.orbit_fold.fold_orbit_curve`, ``points``
    located folds over the axis): where the backward whirl exists."""
    from ..continuation.codim2.orbit_fold import fold_orbit_curve

    out = []
    step = float(x1[-1] - x1[0]) / points
    for b in columns:
        for sp in b.special_of("fold"):
            curve = fold_orbit_curve(b, sp, first, float(x1[0]), float(x1[-1]), step, box=(float(x2[0]), float(x2[-1])))
            if len(curve.points) > 1:
                out.append(curve)
            else:
                notes.append(f"fold of the backward whirl at {b.parameter} = {sp.value:g}: {curve.reason}")
    return out


def _solution(kind: str) -> str:
    return "synchronous whirl" if kind == "equilibrium" else "backward whirl"


__all__ = ["MAX_CELLS", "MotionMap", "REGIONS", "REGION_OF", "assemble", "boundary_curves", "check_axes", "compute_rows",
           "curves_of_kind", "map_curves", "map_row", "map_starts", "merge_curves", "motion_map", "run_tasks"]
