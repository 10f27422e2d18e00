"""The Zarr store of a motion map (``rotorrub map --out MAP.zarr``), written row by row, so that a killed map resumes.

Layout (an xarray Dataset over ``(second, first)``, the two parameters named after themselves):

* per row of the second parameter (one chunk per row): ``stable``, ``exists`` (bitmasks of motion classes, as
  :class:`~rotorrub.transients.motion_map.MotionMap`), ``sync_contact``, ``row`` (the row's branches' special points
  and notes as JSON: what the boundary curves start from, floats exact) and ``done`` (the row is written; data
  before the mask, so a row is either complete or computed again);
* once the rows are all done, the continued curves: their points along ``curve_point`` (``curve_index``,
  ``curve_first``, ``curve_second``, ``curve_r``, ``curve_stable``, ``curve_state``), the curves along ``curve``
  (``curve_kind``, ``curve_solution``, ``curve_status``, ``curve_reason``) and the codim-2 points along
  ``special`` (``special_curve``, ``special_type``, ``special_first``, ``special_second``, ``special_state``);
* attributes: ``kind = "motion_map"``, the request (parameters, axes, settings, curves) as JSON, the starts of
  the backward-whirl rows (exact), ``complete``, the model identity (:mod:`rotorrub.store.identity`).

Like every store it uses the store room (:mod:`rotorrub.store`): checksummed chunks, chunk records, a copy of the
root, one writer. :func:`verify_map` checks the files against the records; :func:`repair_map` (run by ``--resume``)
restores a lost root or lost records, marks the rows whose chunks are damaged not done (they are computed again,
bit for bit), drops damaged curves (continued again from the stored rows) and starts over only when what cannot be
rebuilt (an array's metadata) is damaged. :func:`run_map` is the runner, :func:`load_map` gives back the
:class:`~rotorrub.transients.motion_map.MotionMap`, :func:`map_summary` is what ``rotorrub info`` prints.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import time
from dataclasses import fields
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .. import __version__
from ..model.parameters import ParameterError, RotorParameters, SimulationSettings
from ..store import records as chunk_records
from ..store.errors import ModelChangedError, StoreLockedError
from ..store.identity import builtin_identity, check_unchanged, describe, identity_attrs
from ..store.records import RECORDS
from ..store.root import find_root, write_root_copy
from ..store.verify import FileReport, check_files, repair_bookkeeping
from ..store.zarr_io import checksummed_compressors, quiet_zarr, recording_group, write_dataset

KIND = "motion_map"
ROW_ARRAYS = ("stable", "exists", "sync_contact", "row", "done")
CURVE_ARRAYS = ("curve_index", "curve_first", "curve_second", "curve_r", "curve_stable", "curve_state", "curve_kind",
                "curve_solution", "curve_status", "curve_reason", "special_curve", "special_type", "special_first",
                "special_second", "special_state")
_STRING = np.dtypes.StringDType() if hasattr(np.dtypes, "StringDType") else np.dtype(object)
_LEGACY = "a map store without chunk records: its files cannot be checked"


def _strings(values) -> np.ndarray:
    return np.asarray([str(v) for v in values], dtype=str).astype(_STRING)


def _is_map(attrs: dict) -> bool:
    return attrs.get("kind") == KIND


def read_map_root(path) -> tuple[dict, bool]:
    """``(root metadata, lost)`` of a map store (from its copy when ``zarr.json`` is lost); ParameterError else."""
    found = find_root(path, _is_map) if Path(path).is_dir() else None
    if found is None:
        raise ParameterError("store", f"{str(path)!r} is not a map store (or its root and the copy of it are both "
                                      "lost); allowed: a store `rotorrub map --out` wrote")
    return found


def is_map_store(path) -> bool:
    try:
        read_map_root(path)
    except ParameterError:
        return False
    return True


class MapReport(FileReport):
    """What :func:`verify_map` found, and what it costs the map (rows to compute again, curves to continue again)."""

    def rows_affected(self) -> list[int]:
        rows = set()
        for key, _ in self.problems:
            parts = key.split("/")
            if parts[0] in ROW_ARRAYS and len(parts) >= 3 and parts[1] == "c" and parts[2].isdigit():
                rows.add(int(parts[2]))
        return sorted(rows)

    def curves_damaged(self) -> bool:
        return any(key.split("/")[0] in CURVE_ARRAYS for key, _ in self.problems)

    def restart_reasons(self) -> list[str]:
        """Damage the repair cannot undo but by computing the map again: an array's or coordinate's metadata."""
        return [key for key, _ in self.problems if key.count("/") == 1 and key.endswith("/zarr.json")
                and key.split("/")[0] not in CURVE_ARRAYS]

    def lines(self, limit: int = 8) -> list[str]:
        out = super().lines(limit)
        notes = [line for line in out if line.startswith("note: ")]
        out = out[: len(out) - len(notes)]
        rows = self.rows_affected()
        if rows:
            out.append(f"rows: {len(rows)} row(s) of the map to compute again ({', '.join(map(str, rows[:limit]))}"
                       + (", …" if len(rows) > limit else "") + ")")
        if self.curves_damaged():
            out.append("curves: damaged; --resume continues them again from the stored rows")
        if self.restart_reasons():
            out.append("metadata damaged: --resume computes the map again from the start")
        return out + notes

    def message(self) -> str:
        return (f"{self.path} is damaged: " + "; ".join(self.lines(limit=3))
                + ". Run the same `rotorrub map ... --out STORE --resume` to repair it")


def verify_map(path) -> MapReport:
    """Check a map store's files against its chunk records (:func:`rotorrub.store.verify.check_files`).

    The curve arrays of an unfinished map may be missing (being written again): that is no damage.
    """
    root, lost = read_map_root(path)
    complete = bool(root["attributes"].get("complete"))
    report, _ = check_files(path, root, lost, legacy_note=_LEGACY,
                            skip_missing=lambda key: key.split("/")[0] in CURVE_ARRAYS and not complete)
    return MapReport(**vars(report))


# ---------------------------------------------------------------- the request


def map_request(params: RotorParameters, first: str, x1, second: str, x2, simulation: SimulationSettings,
                curves: bool, scales=None) -> dict[str, Any]:
    """What a map store is made by (a resume must ask for the same), in its stored (JSON) form."""
    return json.loads(json.dumps({"params": params.to_dict(), "first": first, "second": second,
                                  "first_values": [float(v) for v in x1], "second_values": [float(v) for v in x2],
                                  "settings": simulation.to_dict(), "curves": bool(curves),
                                  "scales": dict(scales or {})}))


def _params_of(d: dict) -> RotorParameters:
    init = {f.name for f in fields(RotorParameters) if f.init}
    return RotorParameters(**{k: v for k, v in d.items() if k in init})


def _settings_of(d: dict) -> SimulationSettings:
    init = {f.name for f in fields(SimulationSettings) if f.init}
    return SimulationSettings(**{k: v for k, v in d.items() if k in init})


# ---------------------------------------------------------------- the store


class MapStore:
    """An open map store at ``path`` for one ``request`` (:func:`map_request`)."""

    def __init__(self, path, request: dict):
        self.path = Path(path)
        self.request = request
        self.lock = None
        self.repaired: MapReport | None = None
        self.identity = builtin_identity(request["params"])

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.request["second_values"]), len(self.request["first_values"])

    def acquire(self) -> None:
        from ..store.lock import WriterLock

        try:
            self.lock = WriterLock(self.path).acquire()
        except StoreLockedError as exc:
            raise ParameterError("out", str(exc)) from None

    def release(self) -> None:
        if self.lock is not None:
            self.lock.release()
            self.lock = None

    def exists(self) -> bool:
        return self.path.exists() and not (self.path.is_dir() and not any(self.path.iterdir()))

    def check_resume(self) -> dict:
        """The stored root attributes, after checking the store is this map's (request, model identity)."""
        if not self.path.is_dir():
            raise ParameterError("out", f"got {str(self.path)!r}, which exists and is not a folder; allowed: a map store")
        try:
            root, _ = read_map_root(self.path)
        except ParameterError as exc:
            raise ParameterError("resume", str(exc)[len("store: "):]) from None
        attrs = root["attributes"]
        try:
            stored = json.loads(attrs.get("request", "null"))
        except (TypeError, ValueError):
            stored = None
        if stored != self.request:
            raise ParameterError("resume", f"the store {str(self.path)!r} holds another map (other parameters, axes "
                                           "or options); allowed: the same options, or a new --out")
        try:
            check_unchanged(self.path, attrs, self.identity)
        except ModelChangedError as exc:
            raise ParameterError("resume", str(exc)) from None
        return attrs

    def create(self, starts, start_notes) -> None:
        """The skeleton: every row pending, the request, the starts of the backward-whirl rows."""
        import xarray as xr

        r = self.request
        first, second = r["first"], r["second"]
        n2, n1 = self.shape
        dims = (second, first)
        ds = xr.Dataset(
            {
                "stable": (dims, np.zeros((n2, n1), np.uint8), {"long_name": "motion classes of the stable steady states"}),
                "exists": (dims, np.zeros((n2, n1), np.uint8), {"long_name": "motion classes of the steady states found"}),
                "sync_contact": (dims, np.zeros((n2, n1), bool), {"long_name": "the synchronous whirl is in contact"}),
                "row": ((second,), _strings(["" for _ in range(n2)]), {"long_name": "the row's special points (JSON)"}),
                "done": ((second,), np.zeros(n2, bool), {"long_name": "row written"}),
            },
            coords={first: (first, np.asarray(r["first_values"])), second: (second, np.asarray(r["second_values"]))},
            attrs={"kind": KIND, "request": json.dumps(r), "complete": 0, "rotorrub_version": __version__,
                   "starts": json.dumps([[float(v), [float(s) for s in state]] for v, state in starts]),
                   "start_notes": json.dumps(list(start_notes)), chunk_records.ATTRIBUTE: RECORDS,
                   **identity_attrs(self.identity)},
        )
        encoding = {name: {"compressors": checksummed_compressors()} for name in ds.variables}
        for name in ("stable", "exists", "sync_contact"):
            encoding[name]["chunks"] = (1, n1)
        for name in ("row", "done"):
            encoding[name]["chunks"] = (1,)
        write_dataset(ds, self.path, mode="w-", encoding=encoding)
        (self.path / RECORDS).touch()
        write_root_copy(self.path)

    def attrs(self) -> dict:
        return dict(recording_group(self.path, mode="r", use_consolidated=False).attrs)

    def starts(self) -> tuple[list, list[str]]:
        attrs = self.attrs()
        return ([(v, tuple(s)) for v, s in json.loads(attrs["starts"])], json.loads(attrs["start_notes"]))

    def done_rows(self) -> np.ndarray:
        return np.asarray(recording_group(self.path, mode="r", use_consolidated=False)["done"][...], dtype=bool)

    def write_row(self, j: int, record: dict | None) -> None:
        """Row ``j`` from a :func:`~rotorrub.transients.motion_map.map_row` result (None: back to pending)."""
        import zarr

        n1 = self.shape[1]
        with zarr.config.set({"array.write_empty_chunks": True}):  # a row of zeros is a chunk too (it is recorded)
            self._write_row(j, record, n1)

    def _write_row(self, j: int, record: dict | None, n1: int) -> None:
        group = recording_group(self.path, use_consolidated=False)
        if record is None:
            group["done"][j] = False
            record = {"stable": np.zeros(n1, np.uint8), "exists": np.zeros(n1, np.uint8),
                      "contact": np.zeros(n1, bool)}
            text = ""
        else:
            text = json.dumps({k: record[k] for k in ("value", "branches", "notes")})
        group["stable"][j] = np.asarray(record["stable"], np.uint8)
        group["exists"][j] = np.asarray(record["exists"], np.uint8)
        group["sync_contact"][j] = np.asarray(record["contact"], bool)
        group["row"][j] = text
        if text:
            group["done"][j] = True

    def records(self) -> list[dict]:
        """Every row's :func:`~rotorrub.transients.motion_map.map_row` result, as stored (all rows must be done)."""
        group = recording_group(self.path, mode="r", use_consolidated=False)
        stable, exists = np.asarray(group["stable"][...]), np.asarray(group["exists"][...])
        contact, rows = np.asarray(group["sync_contact"][...]), np.asarray(group["row"][...])
        out = []
        for j in range(self.shape[0]):
            rec = json.loads(str(rows[j]))
            out.append({**rec, "stable": stable[j], "exists": exists[j], "contact": contact[j]})
        return out

    def unfinish(self) -> None:
        """Drop the curves; the map is unfinished until they are continued again."""
        for name in CURVE_ARRAYS:
            shutil.rmtree(self.path / name, ignore_errors=True)
        group = recording_group(self.path, use_consolidated=False)
        group.attrs["complete"] = 0
        write_root_copy(self.path)

    def finish(self, curves, notes, timing) -> None:
        """Write the curves and mark the map complete."""
        import xarray as xr

        first, second = self.request["first"], self.request["second"]
        data: dict[str, Any] = {}
        pts = [(k, c, p) for k, c in enumerate(curves) for p in c.points]
        if curves:
            data.update({
                "curve_kind": ("curve", _strings([c.kind for c in curves])),
                "curve_solution": ("curve", _strings([c.solution for c in curves])),
                "curve_status": ("curve", _strings([c.status for c in curves])),
                "curve_reason": ("curve", _strings([c.reason for c in curves])),
            })
        if pts:
            pick = lambda c, p, name: p.first if c.first == name else p.second  # noqa: E731
            data.update({
                "curve_index": ("curve_point", np.array([k for k, _, _ in pts], np.int32)),
                "curve_first": ("curve_point", np.array([pick(c, p, first) for _, c, p in pts], float),
                                {"long_name": f"{first} along the curves"}),
                "curve_second": ("curve_point", np.array([pick(c, p, second) for _, c, p in pts], float),
                                 {"long_name": f"{second} along the curves"}),
                "curve_r": ("curve_point", np.array([p.r for _, _, p in pts], float)),
                "curve_stable": ("curve_point", np.array([-1 if p.stable is None else int(p.stable)
                                                          for _, _, p in pts], np.int8)),
                "curve_state": (("curve_point", "state"), np.array([p.state for _, _, p in pts], float).reshape(-1, 4)),
            })
        specials = [(k, c, s) for k, c in enumerate(curves) for s in c.special]
        if specials:
            pick = lambda c, s, name: s.first if c.first == name else s.second  # noqa: E731
            data.update({
                "special_curve": ("special", np.array([k for k, _, _ in specials], np.int32)),
                "special_type": ("special", _strings([s.type for _, _, s in specials])),
                "special_first": ("special", np.array([pick(c, s, first) for _, c, s in specials], float)),
                "special_second": ("special", np.array([pick(c, s, second) for _, c, s in specials], float)),
                "special_state": (("special", "state"), np.array([s.state for _, _, s in specials], float).reshape(-1, 4)),
            })
        keep = self.attrs()  # to_zarr(mode="a") drops the root's attributes
        if data:
            ds = xr.Dataset(data)
            encoding = {name: {"compressors": checksummed_compressors()} for name in ds.variables}
            write_dataset(ds, self.path, mode="a", encoding=encoding)
        group = recording_group(self.path, use_consolidated=False)
        group.attrs.update({**keep, "complete": 1, "curves": len(curves), "notes": json.dumps(list(notes)),
                            "timing": json.dumps(timing)})
        write_root_copy(self.path)


# ---------------------------------------------------------------- repair


def repair_map(store: MapStore, report: MapReport) -> str:
    """Make a damaged map store consistent (module docstring); ``"restart"`` (emptied) or ``"resume"``."""
    path = store.path
    if report.ok:
        write_root_copy(path)
        return "resume"
    if report.legacy or report.restart_reasons() or "zarr.json" in [k for k, _ in report.problems]:
        _empty(path)
        return "restart"
    repair_bookkeeping(path, report)
    for key, _ in report.problems:  # damaged chunks go: the rows are written again, the curves continued again
        if chunk_records.is_chunk_key(key):
            with contextlib.suppress(FileNotFoundError):
                (path / key).unlink()
    r = store.request
    group = recording_group(path, use_consolidated=False)
    for name, values in ((r["first"], r["first_values"]), (r["second"], r["second_values"])):
        if any(k.split("/")[0] == name for k, _ in report.problems):
            group[name][...] = np.asarray(values)
    for j in report.rows_affected():
        store.write_row(j, None)
    if report.curves_damaged() or report.rows_affected():
        store.unfinish()
    write_root_copy(path)
    return "resume"


def _empty(path: Path) -> None:
    for entry in list(path.iterdir()):
        if entry.name == "rotorrub.lock":
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()


# ---------------------------------------------------------------- the runner


def run_map(params: RotorParameters, first: str, first_values, second: str, second_values, out,
            simulation: SimulationSettings | None = None, curves: bool = True, resume: bool = False,
            workers: int = 0, on_row: Callable[[int], None] | None = None, scales=None):
    """Compute the map into the store ``out`` as the rows finish (a killed map resumes with ``resume``); the
    :class:`~rotorrub.transients.motion_map.MotionMap` it holds and the store's repair report (None: intact).

    Every input is checked before any work (the axes and the grid's size, ``workers``, the store: it exists
    without ``resume``, is another map's, is locked). ``workers``: local worker processes for the rows
    (0: this process); the store is the same to the last bit whatever their number. ``on_row(j)`` is called
    after row ``j`` is written. ``scales``: how the axes are shown in a machine's units (the request's
    ``scales`` of :func:`rotorrub.transients.map_study.machine_request`).
    """
    from .motion_map import assemble, check_axes, compute_rows, map_curves, map_starts

    x1, x2 = check_axes(first, first_values, second, second_values)
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or not 0 <= workers <= 4096:
        raise ParameterError("workers", f"got {workers!r}; allowed: an integer 0..4096 (0: in this process)")
    simulation = simulation or SimulationSettings()
    store = MapStore(out, map_request(params, first, x1, second, x2, simulation, curves, scales))
    wall, cpu = time.perf_counter(), time.process_time()
    fresh = not store.exists()
    if not fresh and not resume:
        raise ParameterError("out", f"got {str(out)!r}, which exists; allowed: a new path, or --resume to continue "
                                    "the map stored there")
    if not fresh:
        store.check_resume()
        store.acquire()
    try:
        if not fresh:
            report = verify_map(store.path)
            store.repaired = None if report.ok else report
            fresh = repair_map(store, report) == "restart"
        if fresh:
            notes: list[str] = []
            starts, columns = map_starts(params, first, second, x1, x2, simulation, notes)
            store.create(starts, notes)
            if store.lock is None:
                store.acquire()
        else:
            columns = None
            starts, notes = store.starts()
        pending = [j for j, d in enumerate(store.done_rows()) if not d]

        def done(j, record):
            store.write_row(j, record)
            if on_row is not None:
                on_row(j)

        from ..study.backends import shared_workers

        with shared_workers():  # one set of worker processes for the rows and the curves
            computed = compute_rows(params, first, second, x1, x2, starts, simulation, pending, int(workers), done)
            rows_wall = time.perf_counter() - wall
            records = store.records()
            result = assemble(params, first, second, x1, x2, records, notes)
            curves_cpu = 0.0
            if not store.attrs().get("complete"):
                if curves:
                    result.curves, curves_cpu = map_curves(params, first, second, x1, x2, records, result.notes,
                                                           simulation, columns, int(workers))
                store.finish(result.curves, result.notes, _timing(wall, cpu, computed, rows_wall, workers,
                                                                  curves_cpu))
        stored = load_map(store.path, verified=True)  # what the store holds, however it was made
        result.curves, result.notes = stored.curves, stored.notes
        result.timing = _timing(wall, cpu, computed, rows_wall, workers, curves_cpu)
        return result, store.repaired
    finally:
        store.release()


def _timing(wall: float, cpu: float, computed: dict, rows_wall: float, workers: int,
            curves_cpu: float) -> dict[str, float]:
    """Wall and CPU seconds of this run (the worker processes' CPU on rows and curves included), the rows it
    computed."""
    from .motion_map import worker_cpu

    return {"wall_s": round(time.perf_counter() - wall, 3),
            "cpu_s": round(time.process_time() - cpu + worker_cpu(computed.values()) + curves_cpu, 3),
            "rows_wall_s": round(rows_wall, 3), "workers": int(workers), "rows_computed": len(computed)}


# ---------------------------------------------------------------- reading


def load_map(path, verified: bool = False):
    """The :class:`~rotorrub.transients.motion_map.MotionMap` a complete map store holds (its curves with their
    points and codim-2 points; a point's eigenvalues are not kept); a ParameterError naming ``store`` for anything
    else, a damaged or unfinished store included."""
    from ..continuation.codim2 import Codim2Point, Curve, CurvePoint
    from .motion_map import assemble

    if not verified:
        report = verify_map(path)
        if not report.ok:
            raise ParameterError("store", report.message())
    store_attrs = read_map_root(path)[0]["attributes"]
    if not store_attrs.get("complete"):
        raise ParameterError("store", f"{str(path)!r} holds an unfinished map; allowed: a complete one (continue it "
                                      "with `rotorrub map ... --out STORE --resume`)")
    request = json.loads(store_attrs["request"])
    store = MapStore(path, request)
    params = _params_of(request["params"])
    first, second = request["first"], request["second"]
    x1, x2 = np.asarray(request["first_values"]), np.asarray(request["second_values"])
    _, start_notes = store.starts()
    result = assemble(params, first, second, x1, x2, store.records(), start_notes)
    result.notes = json.loads(store_attrs.get("notes", "[]"))
    result.timing = json.loads(store_attrs.get("timing", "{}"))
    result.scales = dict(request.get("scales") or {})
    group = recording_group(path, mode="r", use_consolidated=False)
    names = set(group.array_keys())
    curves = []
    if "curve_kind" in names:
        col = lambda name: np.asarray(group[name][...]) if name in names else np.zeros(0)  # noqa: E731
        kinds, sols, stats, reasons = (col(n) for n in ("curve_kind", "curve_solution", "curve_status", "curve_reason"))
        index, c1, c2, cr = col("curve_index"), col("curve_first"), col("curve_second"), col("curve_r")
        cs, cstate = col("curve_stable"), col("curve_state").reshape(-1, 4)
        sindex, stype, s1, s2 = col("special_curve"), col("special_type"), col("special_first"), col("special_second")
        sstate = col("special_state").reshape(-1, 4)
        for k in range(len(kinds)):
            c = Curve(str(kinds[k]), str(sols[k]), first, second, params, status=str(stats[k]), reason=str(reasons[k]))
            c.points = [CurvePoint(float(c1[i]), float(c2[i]), tuple(map(float, cstate[i])), float(cr[i]),
                                   None if cs[i] < 0 else bool(cs[i])) for i in np.nonzero(index == k)[0]]
            c.special = [Codim2Point(str(stype[i]), float(s1[i]), float(s2[i]), tuple(map(float, sstate[i])))
                         for i in np.nonzero(sindex == k)[0]]
            curves.append(c)
    result.curves = curves
    return result


def map_summary(path) -> dict[str, Any]:
    """What ``rotorrub info`` prints for a map store: the axes, rows done, complete, curves, the damage."""
    report = verify_map(path)
    attrs = report.attrs
    request = json.loads(attrs.get("request", "{}"))
    lost = set(report.rows_affected())
    done = 0
    with contextlib.suppress(Exception), quiet_zarr():
        mask = MapStore(path, request).done_rows()
        done = int(sum(1 for j, d in enumerate(mask) if d and j not in lost))
    rows = len(request.get("second_values", []))
    first, second = request.get("first"), request.get("second")
    axes = [{"name": name, "start": values[0], "stop": values[-1], "num": len(values)}
            for name, values in ((first, request.get("first_values", [])), (second, request.get("second_values", [])))
            if values]
    counts, curves = {}, []
    complete = bool(attrs.get("complete")) and report.ok and done == rows
    if complete:
        with contextlib.suppress(Exception):
            mm = load_map(path, verified=True)
            counts = mm.to_dict()["counts"]
            curves = [{"kind": c.kind, "solution": c.solution, "points": len(c.points), "status": c.status,
                       "special": [s.type for s in c.special]} for c in mm.curves]
    fixed = {k: v for k, v in request.get("params", {}).items() if k not in (first, second)}
    return {"path": str(path), "kind": "map", "rotorrub_version": attrs.get("rotorrub_version"), "axes": axes,
            "fixed": fixed, "rows": rows, "rows_done": done, "complete": complete, "intact": report.ok,
            "problems": report.lines(), "counts": counts, "curves": curves, "model_identity": describe(attrs),
            "timing": json.loads(attrs.get("timing", "{}"))}


__all__ = ["KIND", "MapReport", "MapStore", "is_map_store", "load_map", "map_request", "map_summary", "read_map_root",
           "repair_map", "run_map", "verify_map"]
