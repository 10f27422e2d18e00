"""The Zarr store of a basin map, written row by row as the starts finish, so that a killed map resumes.

Layout (an xarray Dataset; the slice's two states are the dimensions, named
after them):

* per start ``(x, y)``: ``settled`` (index of the reference attractor it
  stopped on, −1: none), ``periods``, ``status``, ``motion``, ``r_min``,
  ``r_max``, ``periodicity``, ``reason``, ``steps``, ``initial_state``; and,
  once the map is complete, ``label`` and ``early_stopped``;
* ``done`` per row of the first axis: the row is written (data before the
  mask, so a row is either complete or recomputed);
* the reference attractors the early stopping used (``reference_poincare``,
  ``reference_motion``, …): a resumed map stops its starts against exactly the
  same attractors, so it is identical to one run in one go;
* once complete, the attractor table (``attractor_*``, ``share``,
  ``share_low``, ``share_high`` along ``attractor``);
* attributes: ``kind = "basin"``, the request (operating point, settings,
  slice, tolerances) as JSON, ``complete``.

A store is only resumed for the same request (else the command refuses with
a usage error naming ``resume``); an existing store is only written with
``resume``. One writer at a time is assumed (the calling process writes; the
workers only compute).
"""

from __future__ import annotations

import contextlib
import json
import math
import shutil
import tempfile
from pathlib import Path

import numpy as np

from .. import __version__
from ..model.parameters import ParameterError
from ..store import records as chunk_records
from ..store.errors import ModelChangedError
from ..store.identity import builtin_identity, check_unchanged, identity_attrs
from ..store.records import RECORDS
from ..store.root import copy_intact, restore_root, write_root_copy
from ..store.verify import repair_bookkeeping
from ..store.zarr_io import recording_group, write_dataset
from ..vocabulary import Motion, PointStatus
from .basin_integrity import FINAL_ARRAYS, ROW_ARRAYS, BasinReport
from .early_stop import Attractor

_STRING = np.dtypes.StringDType() if hasattr(np.dtypes, "StringDType") else np.dtype(object)
PER_START = ("settled", "periods", "status", "motion", "r_min", "r_max", "periodicity", "reason", "steps")


def _to_zarr(ds, path, record: bool = True, **kwargs):
    """Write through a recording store (every file recorded with its key: rotorrub.store.records), every chunk."""
    write_dataset(ds, path, record=record, **kwargs)


def _quiet_open(path, mode: str = "r+"):
    """The store's root group (writes recorded, as :func:`_to_zarr`'s)."""
    return recording_group(path, mode=mode, use_consolidated=False)


def _strings(values) -> np.ndarray:
    return np.asarray([str(v) for v in np.asarray(values, dtype=object).ravel()],
                      dtype=str).astype(_STRING).reshape(np.shape(values))


class BasinStore:
    """An open basin store at ``path`` for one ``request`` (a JSON-ready dict)."""

    def __init__(self, path, request: dict, slice_):
        self.path = Path(path)
        self.request = request
        self.slice = slice_

    # ------------------------------------------------------------ opening

    @classmethod
    def open(cls, path, request: dict, slice_, resume: bool):
        """``(store, attractors_or_None)``: the reference attractors stored, when resuming one.

        A resumed store is verified and repaired first
        (:mod:`rotorrub.transients.basin_integrity`); ``store.repaired`` holds
        the report when something was damaged.
        """
        from .basin_integrity import read_basin_root, verify_basin

        request = json.loads(json.dumps(request))  # the stored form (tuples become lists)
        store = cls(path, request, slice_)
        if not store.path.exists() or (store.path.is_dir() and not any(store.path.iterdir())):
            return store, None
        if not resume:
            raise ParameterError("out", f"got {str(path)!r}, which exists; allowed: a new path, or --resume "
                                        "to continue the map stored there")
        if not store.path.is_dir():
            raise ParameterError("out", f"got {str(path)!r}, which exists and is not a folder; allowed: a basin store")
        try:
            root, _ = read_basin_root(path)
        except ParameterError as exc:
            raise ParameterError("resume", str(exc)[len("store: "):]) from None
        try:
            stored = json.loads(root["attributes"].get("request", "null"))
        except (TypeError, ValueError):
            stored = None
        if stored != request:
            raise ParameterError("resume", f"the store {str(path)!r} holds another basin map (other operating "
                                           "point, slice or options); allowed: the same options, or a new --out")
        try:
            check_unchanged(path, root["attributes"], store.model_identity())
        except ModelChangedError as exc:
            raise ParameterError("resume", str(exc)) from None
        store.acquire()  # one writer at a time, as for a sweep's store
        try:
            report = verify_basin(path)
            store.repaired = None if report.ok else report
            if repair_basin(path, report, request, slice_) == "restart":
                return store, None
        except BaseException:
            store.release()
            raise
        group = _quiet_open(path, mode="r")
        poincare = np.asarray(group["reference_poincare"][...], dtype=np.float64)
        motion = np.asarray(group["reference_motion"][...])
        periodicity = np.asarray(group["reference_periodicity"][...])
        r_min, r_max = np.asarray(group["reference_r_min"][...]), np.asarray(group["reference_r_max"][...])
        attractors = [Attractor(k, Motion(int(motion[k])), str(periodicity[k]), float(r_min[k]), float(r_max[k]),
                                poincare[k]) for k in range(motion.size)]
        return store, attractors

    repaired = None
    lock = None

    def model_identity(self):
        """The built-in rotor at the request's parameters (:func:`rotorrub.store.identity.builtin_identity`)."""
        return builtin_identity(self.request.get("params", {}))

    def identity(self) -> dict:
        """The root attribute ``model_identity`` (checked by ``--resume``)."""
        return identity_attrs(self.model_identity())

    def acquire(self) -> None:
        """Take the writer lock of the store (:class:`rotorrub.store.lock.WriterLock`); a usage error if held."""
        from ..store.errors import StoreLockedError
        from ..store.lock import WriterLock

        if self.lock is None:
            try:
                self.lock = WriterLock(self.path).acquire()
            except StoreLockedError as exc:
                raise ParameterError("out", str(exc)) from None

    def release(self) -> None:
        if self.lock is not None:
            self.lock.release()
            self.lock = None

    def reference_starts(self) -> np.ndarray:
        return np.asarray(_quiet_open(self.path, mode="r")["reference_start"][...])

    def reset_rows(self, rows) -> None:
        """Rows ``rows`` back to pending: fill values in every per-start array, then ``done`` false (a repair)."""
        nx, ny = self.slice.shape
        states = self.slice.states()
        for r in rows:
            if not 0 <= r < nx:
                continue
            part = {"settled": np.full(ny, -1, np.int16), "periods": np.zeros(ny, np.int32),
                    "status": np.full(ny, int(PointStatus.PENDING), np.int8), "motion": np.zeros(ny, np.int8),
                    "r_min": np.full(ny, np.nan), "r_max": np.full(ny, np.nan),
                    "periodicity": np.full(ny, "", dtype=object), "reason": np.full(ny, "", dtype=object),
                    "steps": np.zeros(ny, np.int64)}
            self.write_rows(r, r + 1, part, done=False)
            group = _quiet_open(self.path)
            group["initial_state"][r] = states[r]

    def unfinish(self) -> None:
        """Drop the labels and the attractor table; the map is unfinished until the rows are all done again."""
        for name in FINAL_ARRAYS:  # their folders, whatever their metadata holds
            shutil.rmtree(self.path / name, ignore_errors=True)
        group = _quiet_open(self.path)
        group.attrs["complete"] = 0
        write_root_copy(self.path)

    def create(self, attractors, reference_starts: np.ndarray, record: bool = True) -> None:
        """Write the skeleton: every start pending, the reference attractors, the request."""
        import xarray as xr

        xn, yn = self.slice.x.name, self.slice.y.name
        nx, ny = self.slice.shape
        dims = (xn, yn)
        full = lambda v, dt: np.full((nx, ny), v, dtype=dt)  # noqa: E731
        ds = xr.Dataset(
            {
                "settled": (dims, full(-1, np.int16)),
                "periods": (dims, full(0, np.int32)),
                "status": (dims, full(int(PointStatus.PENDING), np.int8),
                           {"flag_values": [int(s) for s in PointStatus],
                            "flag_meanings": " ".join(s.label for s in PointStatus)}),
                "motion": (dims, full(0, np.int8), {"flag_values": [int(m) for m in Motion],
                                                    "flag_meanings": " ".join(Motion.labels())}),
                "r_min": (dims, full(np.nan, np.float64)),
                "r_max": (dims, full(np.nan, np.float64)),
                "periodicity": (dims, _strings(np.full((nx, ny), "", dtype=object))),
                "reason": (dims, _strings(np.full((nx, ny), "", dtype=object))),
                "steps": (dims, full(0, np.int64)),
                "initial_state": (dims + ("state",), self.slice.states()),
                "done": ((xn,), np.zeros(nx, dtype=bool), {"long_name": "row written"}),
                "reference_poincare": (("reference", "sample", "state"),
                                       np.stack([np.asarray(a.poincare, dtype=np.float64) for a in attractors])),
                "reference_motion": (("reference",), np.array([int(a.motion) for a in attractors], dtype=np.int8)),
                "reference_periodicity": (("reference",), _strings([a.periodicity for a in attractors])),
                "reference_r_min": (("reference",), np.array([a.r_min for a in attractors])),
                "reference_r_max": (("reference",), np.array([a.r_max for a in attractors])),
                "reference_start": (("reference_start", "state"), np.asarray(reference_starts, dtype=np.float64)),
            },
            coords={xn: (xn, self.slice.x.values), yn: (yn, self.slice.y.values)},
            attrs={"kind": "basin", "request": json.dumps(self.request), "complete": 0, **self.identity(),
                   "rotorrub_version": __version__, "chunk_records": RECORDS},
        )
        encoding = {name: {"chunks": (1,) + ds[name].shape[1:]} for name in list(PER_START) + ["initial_state"]}
        encoding["done"] = {"chunks": (1,)}
        # "w-": the folder is new or empty (a repair that starts again empties it, holding its lock)
        _to_zarr(ds, self.path, record=record, mode="w-", encoding=encoding)
        (self.path / RECORDS).touch()
        write_root_copy(self.path)

    # ------------------------------------------------------------ rows

    def done_rows(self) -> np.ndarray:
        return np.asarray(_quiet_open(self.path, mode="r")["done"][...], dtype=bool)

    def write_rows(self, first: int, last: int, part: dict, done: bool = True) -> None:
        """Rows ``first … last−1`` of the first axis from a flat result ``part`` (``(last−first)·ny`` starts)."""
        import xarray as xr

        xn, yn = self.slice.x.name, self.slice.y.name
        ny = self.slice.shape[1]
        rows = last - first
        data = {}
        for name in PER_START:
            v = np.asarray(part[name]).reshape(rows, ny)
            data[name] = ((xn, yn), _strings(v) if name in ("periodicity", "reason") else v)
        region = {xn: slice(first, last), yn: slice(0, ny)}
        _to_zarr(xr.Dataset(data), self.path, mode="r+", region=region)
        _to_zarr(xr.Dataset({"done": ((xn,), np.full(rows, done, dtype=bool))}), self.path, mode="r+",
                 region={xn: slice(first, last)})

    def read_results(self) -> dict:
        """Every start's stored result, flat in grid order (the form :func:`assign_labels` takes)."""
        import xarray as xr

        ds = xr.open_zarr(str(self.path), consolidated=False)
        out = {name: np.asarray(ds[name].values).ravel() for name in PER_START}
        for name in ("periodicity", "reason"):
            out[name] = np.asarray([str(v) for v in out[name]], dtype=object)
        return out

    def finish(self, basin) -> None:
        """Write the labels and the attractor table; mark the map complete."""
        import xarray as xr

        xn, yn = self.slice.x.name, self.slice.y.name
        shares = basin.shares()
        per = xr.Dataset({"label": ((xn, yn), basin.labels), "early_stopped": ((xn, yn), basin.early_stopped)})
        table = xr.Dataset({
            "attractor_motion": ("attractor", np.array([int(a.motion) for a in basin.attractors], dtype=np.int8),
                                 {"flag_values": [int(m) for m in Motion], "flag_meanings": " ".join(Motion.labels())}),
            "attractor_periodicity": ("attractor", _strings([a.periodicity for a in basin.attractors])),
            "attractor_r_min": ("attractor", np.array([a.r_min for a in basin.attractors])),
            "attractor_r_max": ("attractor", np.array([a.r_max for a in basin.attractors])),
            "share": ("attractor", np.array([s["share"] for s in shares])),
            "share_low": ("attractor", np.array([s["share_low"] for s in shares])),
            "share_high": ("attractor", np.array([s["share_high"] for s in shares])),
        })
        group = _quiet_open(self.path)
        for name in list(per) + list(table):
            if name in group:
                del group[name]
        _to_zarr(xr.merge([per, table]), self.path, mode="a")
        group = _quiet_open(self.path)
        group.attrs.update({"kind": "basin", "request": json.dumps(self.request), **self.identity(),  # to_zarr(mode="a") drops them
                            "rotorrub_version": __version__, "chunk_records": RECORDS,
                            "attractor_tol": float(basin.attractor_tol), "capture_tol": float(basin.capture_tol),
                            "params": json.dumps(basin.params.to_dict()),
                            "fixed_states": json.dumps(basin.slice.fixed),
                            "complete": 1, "early_stopped_share": float(basin.early_stopped_share),
                            "failed": int(basin.failed),
                            "mean_periods": float(np.mean(basin.periods)) if basin.periods.size else math.nan})
        write_root_copy(self.path)


# ---------------------------------------------------------------- repair


def repair_basin(path: str | Path, report: BasinReport, request: dict, slice_) -> str:
    """Make a damaged basin store consistent (module docstring); ``"restart"`` or ``"resume"``.

    ``"restart"``: the store was emptied, the map is to be computed from the start.
    """
    import zarr

    path = Path(path)
    if report.ok:
        write_root_copy(path)
        return "resume"
    if report.legacy or report.restart_reasons():
        return _restart(path)
    records = repair_bookkeeping(path, report)
    keys = [key for key, _ in report.problems]
    metadata = sorted({k.split("/")[0] for k in keys if k.endswith("/zarr.json") and k.count("/") == 1})
    final_damaged = any(k.split("/")[0] in FINAL_ARRAYS for k in keys)
    if "zarr.json" in keys and not report.root_lost:
        if not copy_intact(path):
            return _restart(path)
        restore_root(path)
    restorable = set(ROW_ARRAYS) | {slice_.x.name, slice_.y.name}
    if any(name not in restorable and name not in FINAL_ARRAYS for name in metadata):
        return _restart(path)
    if any(name in restorable for name in metadata):
        if not _restore_metadata(path, [n for n in metadata if n in restorable], request, slice_, records or {}):
            return _restart(path)
    for key in keys:  # damaged chunks go: the rows below are written again
        if chunk_records.is_chunk_key(key):
            with contextlib.suppress(FileNotFoundError):
                (path / key).unlink()
    store = BasinStore(path, request, slice_)
    group = _quiet_open(path)
    for name in (slice_.x.name, slice_.y.name):
        if any(k.split("/")[0] == name for k in keys):
            group[name][...] = (slice_.x if name == slice_.x.name else slice_.y).values
    rows = report.rows_affected()
    if rows:
        store.reset_rows(rows)
    if final_damaged or rows:
        store.unfinish()
    write_root_copy(path)
    return "resume"


def _restore_metadata(path: Path, names: list[str], request: dict, slice_, records: dict) -> bool:
    """Rewrite the ``zarr.json`` of ``names`` from a skeleton, if its bytes are the recorded ones."""
    from ..vocabulary import Motion
    from .early_stop import Attractor

    with tempfile.TemporaryDirectory(prefix="rotorrub-basin-skeleton-") as tmp:
        skel = BasinStore(Path(tmp) / "s.zarr", request, slice_)
        dummy = Attractor(0, Motion.NO_CONTACT, "period-1", 0.0, 0.0, np.zeros((1, 4)))
        skel.create([dummy], np.zeros((1, 4)), record=False)
        for name in names:
            key = f"{name}/zarr.json"
            data = (Path(tmp) / "s.zarr" / key).read_bytes()
            if chunk_records.position_crc(key, data) not in records.get(key, set()):
                return False
            (path / name).mkdir(exist_ok=True)
            (path / key).write_bytes(data)
    return True


def _restart(path: Path) -> str:
    """Empty the store (its folder stays): the map is computed again from the start."""
    for entry in list(path.iterdir()):
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()
    return "restart"


def load_basin(path):
    """A finished basin store as a :class:`~rotorrub.transients.basins.BasinMap` (for plots and reports).

    The attractors come from the stored table (their Poincaré points are not
    kept, except the reference ones'); refused with a usage error naming
    ``store`` when the map is not complete (resume it first).
    """
    import xarray as xr

    from ..model.parameters import RotorParameters, SimulationSettings
    from .basin_map import BasinMap
    from .slice import BasinAxis, BasinSlice

    from .basin_integrity import is_basin_store, verify_basin

    if not is_basin_store(path):
        raise ParameterError("store", f"{str(path)!r} is not a basin map store; allowed: a store `rotorrub basin --out` wrote")
    report = verify_basin(path)  # never a damaged map read as fill values
    if not report.ok:
        raise ParameterError("store", report.message())
    try:
        ds = xr.open_zarr(str(path), consolidated=False)
    except Exception as exc:  # noqa: BLE001
        raise ParameterError("store", f"{str(path)!r} is not a readable Zarr store ({exc})") from None
    if ds.attrs.get("kind") != "basin":
        raise ParameterError("store", f"{str(path)!r} is not a basin map store; allowed: a store `rotorrub basin --out` wrote")
    if not ds.attrs.get("complete"):
        raise ParameterError("store", f"{str(path)!r} holds an unfinished map; allowed: a complete one "
                                      "(continue it with `rotorrub basin ... --out STORE --resume`)")
    request = json.loads(ds.attrs["request"])
    sl = request["slice"]
    slice_ = BasinSlice(BasinAxis(**sl["x"]), BasinAxis(**sl["y"]), dict(sl["fixed"]))
    from dataclasses import fields

    params = RotorParameters(**{k: v for k, v in request["params"].items()
                                if k in {f.name for f in fields(RotorParameters) if f.init}})
    init = {f.name for f in fields(SimulationSettings) if f.init}
    settings = SimulationSettings(**{k: v for k, v in request["settings"].items() if k in init})
    n_ref = ds.sizes["reference"]
    attractors = []
    for k in range(ds.sizes["attractor"]):
        pts = np.asarray(ds["reference_poincare"].values[k]) if k < n_ref else np.zeros((0, 4))
        attractors.append(Attractor(k, Motion(int(ds["attractor_motion"].values[k])),
                                    str(ds["attractor_periodicity"].values[k]),
                                    float(ds["attractor_r_min"].values[k]), float(ds["attractor_r_max"].values[k]), pts))
    status = np.asarray(ds["status"].values)
    return BasinMap(
        params=params, settings=settings, slice=slice_, labels=np.asarray(ds["label"].values),
        attractors=attractors, early_stopped=np.asarray(ds["early_stopped"].values),
        periods=np.asarray(ds["periods"].values), motion=np.asarray(ds["motion"].values),
        r_min=np.asarray(ds["r_min"].values), r_max=np.asarray(ds["r_max"].values),
        status=status, reason=np.asarray([str(v) for v in np.asarray(ds["reason"].values).ravel()],
                                         dtype=object).reshape(status.shape),
        states=np.asarray(ds["initial_state"].values), reference_starts=np.asarray(ds["reference_start"].values),
        attractor_tol=float(request["attractor_tol"]), capture_tol=float(request["capture_tol"]),
        timing={},
    )


__all__ = ["BasinStore", "PER_START", "load_basin", "repair_basin"]
