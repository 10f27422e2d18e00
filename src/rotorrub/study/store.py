"""The results of a study as a Zarr store: layout, crash-safe writes, resume and locking.

**Layout.** One xarray Dataset (:func:`template`): one dimension per swept
parameter (the study's ``[grid]`` order, values as coordinates), ``start``
for multi-start studies, and ``section`` (Poincaré points of the kept window),
``state`` (``phi_x, phi_y, dphi_x, dphi_y``), ``frequency`` (the common
spectrum axis), ``peak``, ``exponent``. Variables are listed in
:data:`VARIABLES`; ``done`` marks the grid points whose data are stored.
Attributes hold the fixed parameters, the settings, the initial-state strategy,
the analyses, the package version and the study file itself.

**Crash safety.** Only one process writes (the one running the sweep); the
workers return results to it. Every chunk is written atomically by Zarr's
``LocalStore`` (written to a temporary file, then renamed), and the data of a
task are written before its ``done`` entries, so a process killed at any
instant (SIGKILL included) leaves every point either done with all its data or
not done. Chunks run along the task axis with the task size (``batch``), one
chunk per task and variable.

**Locking.** A writer holds an exclusive ``flock`` on ``rotorrub.lock`` in the
store and writes its PID, host and start time there. The kernel releases the
lock when the process dies, however it dies; a store whose lock is held is
refused to a second writer (:class:`StoreLockedError`). An existing store is
only written again with ``resume=True``; a lock file left by a dead writer is
then taken over.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import socket
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..model.parameters import MODEL_FIELDS
from ..vocabulary import Motion, PointStatus
from .spec import Study

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None

LOCK_NAME = "rotorrub.lock"
# variable-length strings (Zarr's "string" data type); NumPy < 2 has only object arrays
_STRING_DTYPE = np.dtypes.StringDType() if hasattr(np.dtypes, "StringDType") else np.dtype(object)
STATE_NAMES = ("phi_x", "phi_y", "dphi_x", "dphi_y")
# the stored codes (rotorrub.vocabulary), as plain ints for the arrays' fill values
STATUS_PENDING, STATUS_OK, STATUS_FAILED = (int(s) for s in PointStatus)
STATUS_MEANINGS = PointStatus.labels()
MOTION_MEANINGS = Motion.labels()


class StoreError(Exception):
    """A results store that cannot be written as asked (a usage error: exit code 2)."""

    exit_code = 2


class StoreExistsError(StoreError):
    """The store exists and ``resume`` was not asked for."""


class StoreLockedError(StoreError):
    """Another live process is writing the store."""


class StoreMismatchError(StoreError):
    """``resume`` with a study that is not the one the store was made by."""


class NotAStoreError(StoreError):
    """The path exists but is not a rotorrub results store."""


# ---------------------------------------------------------------- schema


@dataclass(frozen=True)
class Variable:
    """One stored variable: trailing dimensions after the grid (and ``start``), dtype, fill, attributes."""

    name: str
    trailing: tuple[str, ...]
    dtype: Any
    fill: Any
    attrs: dict
    per_start: bool = True


def variables(study: Study) -> list[Variable]:
    """The variables a study stores, in writing order (``done`` last)."""
    a = study.analysis
    out = [
        Variable("poincare", ("section", "state"), np.float64, np.nan,
                 {"long_name": "state on the stroboscopic Poincaré section tau = k 2 pi / speed (MODEL.md §2)", "units": "1"}),
        Variable("r_max", (), np.float64, np.nan, {"long_name": "largest radial displacement r over the kept window", "units": "1"}),
        Variable("r_min", (), np.float64, np.nan, {"long_name": "smallest radial displacement r over the kept window", "units": "1"}),
        Variable("contact_fraction", (), np.float64, np.nan,
                 {"long_name": "share of kept samples in contact (r > 1)", "units": "1"}),
        Variable("initial_state", ("state",), np.float64, np.nan, {"long_name": "initial state of the run", "units": "1"}),
        Variable("final_state", ("state",), np.float64, np.nan, {"long_name": "state at the end of the run", "units": "1"}),
        Variable("steps", (), np.int64, 0, {"long_name": "accepted integration steps", "units": "1"}),
        Variable("rejected", (), np.int64, 0, {"long_name": "rejected integration steps", "units": "1"}),
        Variable("status", (), np.int8, STATUS_PENDING,
                 {"long_name": "outcome of the run", "flag_values": list(range(3)), "flag_meanings": " ".join(STATUS_MEANINGS)}),
        Variable("reason", (), str, "", {"long_name": "why the run failed (empty when ok)"}),
    ]
    if a.motion:
        out += [
            Variable("motion", (), np.int8, 0,
                     {"long_name": "motion class (rotorrub.analysis.motion)", "flag_values": list(range(len(MOTION_MEANINGS))),
                      "flag_meanings": " ".join(MOTION_MEANINGS)}),
            Variable("periodicity", (), str, "", {"long_name": "periodicity of the Poincaré sequence (period-N, quasi-periodic, chaotic)"}),
            Variable("whirl_speed", (), np.float64, np.nan,
                     {"long_name": "mean angular speed of the disc centre (+ with the spin)", "units": "rad per unit tau"}),
        ]
        if a.peaks:
            out += [
                Variable("peak_frequency", ("peak",), np.float64, np.nan,
                         {"long_name": "frequency of a full-spectrum peak (+ forward, - backward whirl)", "units": "rad per unit tau"}),
                Variable("peak_amplitude", ("peak",), np.float64, np.nan,
                         {"long_name": "amplitude of a full-spectrum peak", "units": "1"}),
            ]
    if a.spectrum:
        out.append(Variable("spectrum", ("frequency",), np.float32, np.nan,
                            {"long_name": "full-spectrum amplitude of Z = phi_y - i phi_x on the common frequency axis", "units": "1"}))
    if a.lyapunov:
        out += [
            Variable("lyapunov", ("exponent",), np.float64, np.nan,
                     {"long_name": "Lyapunov exponents, largest first", "units": "per unit tau"}),
            Variable("lyapunov_error", ("exponent",), np.float64, np.nan,
                     {"long_name": "estimated uncertainty of the Lyapunov exponents", "units": "per unit tau"}),
            Variable("lyapunov_divergence", (), np.float64, np.nan,
                     {"long_name": "time average of the divergence (equals the sum of the exponents)", "units": "per unit tau"}),
            Variable("lyapunov_status", (), str, "", {"long_name": "outcome of the Lyapunov computation"}),
        ]
    if study.initial.multi_start:
        out += [
            Variable("attractor", (), np.int16, -1,
                     {"long_name": "which of the point's distinct attractors the start landed on (0, 1, ...; -1 failed)"}),
            Variable("n_attractors", (), np.int16, 0,
                     {"long_name": "distinct attractors found by the starts of the point"}, per_start=False),
        ]
    out.append(Variable("done", (), bool, False, {"long_name": "the point's results are stored"}, per_start=False))
    return out


def _dims(study: Study, var: Variable) -> tuple[str, ...]:
    start = ("start",) if (study.initial.multi_start and var.per_start) else ()
    return study.dims + start + var.trailing


def _trailing_sizes(study: Study) -> dict[str, int]:
    return {
        "start": study.starts,
        "section": study.settings.keep,
        "state": 4,
        "frequency": len(study.analysis.frequency),
        "peak": study.analysis.peaks,
        "exponent": 4,
    }


def chunks(study: Study, var: Variable) -> tuple[int, ...]:
    """Chunk shape: ``batch`` along the task axis, 1 along the other grid axes, whole trailing axes."""
    sizes = _trailing_sizes(study)
    grid = [1] * len(study.dims)
    if study.line_dim is not None:
        grid[study.line_dim] = study.batch
    return tuple(grid) + tuple(sizes[d] for d in _dims(study, var)[len(study.dims):])


def _coordinates(study: Study) -> dict[str, Any]:
    import xarray as xr

    coords: dict[str, Any] = {}
    for axis in study.grid:
        if axis.name == "friction":
            attrs = {"long_name": "friction law"}
            values = np.array(axis.values, dtype=object)
        else:
            spec = MODEL_FIELDS[axis.name]
            attrs = {"long_name": spec.long_name, "symbol": spec.symbol, "units": spec.units}
            values = np.array(axis.values, dtype=np.float64)
        coords[axis.name] = xr.Variable((axis.name,), values, attrs)
    keep, periods = study.settings.keep, study.settings.periods
    coords["section"] = xr.Variable(("section",), np.arange(keep, dtype=np.int64),
                                    {"long_name": "Poincaré point of the kept window"})
    coords["period"] = xr.Variable(("section",), np.arange(periods - keep + 1, periods + 1, dtype=np.int64),
                                   {"long_name": "forcing period that ends at the section point"})
    coords["state"] = xr.Variable(("state",), np.array(STATE_NAMES, dtype=object),
                                  {"long_name": "state (scaled rotations and their tau-derivatives)"})
    if study.analysis.spectrum:
        coords["frequency"] = xr.Variable(("frequency",), study.analysis.frequency,
                                          {"long_name": "signed angular frequency (+ forward, - backward whirl)",
                                           "units": "rad per unit tau"})
    if study.analysis.motion and study.analysis.peaks:
        coords["peak"] = xr.Variable(("peak",), np.arange(study.analysis.peaks, dtype=np.int64),
                                     {"long_name": "spectral peak, strongest first"})
    if study.analysis.lyapunov:
        coords["exponent"] = xr.Variable(("exponent",), np.arange(1, 5, dtype=np.int64),
                                         {"long_name": "Lyapunov exponent index, largest first"})
    if study.initial.multi_start:
        coords["start"] = xr.Variable(("start",), np.arange(study.starts, dtype=np.int64),
                                      {"long_name": "initial state of a multi-start point"})
    if "machine" in (study.text or ""):  # physical coordinates of a [machine] study (docs/units.md)
        from ..model.machine import store_coordinates

        coords.update(store_coordinates(study))
    return coords


def attributes(study: Study) -> dict[str, Any]:
    """Dataset attributes: what the results are of and how they were computed."""
    from .. import __version__

    d = study.to_dict()
    settings = d["settings"]
    return {
        "title": study.name,
        "description": study.description,
        "rotorrub_version": __version__,
        "strategy": study.initial.strategy,
        "parameters": d["parameters"],
        "swept": list(study.dims),
        "settings": settings,
        "rtol": settings["rtol"],
        "atol": settings["atol"],
        "initial": d["initial"],
        "analysis": d["analysis"],
        "seed": study.seed,
        "layout": {"line": None if study.line_dim is None else study.dims[study.line_dim], "batch": study.batch},
        "study_fingerprint": study.fingerprint(),
        "study": json.dumps(d, sort_keys=True),
        "study_toml": study.text,
        "conventions": "status/motion codes: see flag_values and flag_meanings; data are valid where done",
    }


def template(study: Study):
    """The empty Dataset of a study (lazy dask arrays of fill values) and its Zarr encoding."""
    import dask.array as da
    import xarray as xr

    coords = _coordinates(study)
    sizes = {**{a.name: a.size for a in study.grid}, **_trailing_sizes(study)}
    data_vars = {}
    encoding = {}
    for var in variables(study):
        dims = _dims(study, var)
        shape = tuple(sizes[d] for d in dims)
        chunk = chunks(study, var)
        if var.dtype is str:
            arr = da.full(shape, "", dtype=_STRING_DTYPE, chunks=chunk)
        else:
            arr = da.full(shape, var.fill, dtype=var.dtype, chunks=chunk)
        data_vars[var.name] = xr.Variable(dims, arr, dict(var.attrs))
        enc: dict[str, Any] = {"chunks": chunk}
        if var.dtype is not str and np.issubdtype(np.dtype(var.dtype), np.floating):
            enc["_FillValue"] = var.fill
        encoding[var.name] = enc
    for name, c in coords.items():
        if c.dtype.kind == "f":
            encoding[name] = {"_FillValue": None}
    ds = xr.Dataset(data_vars, coords=coords, attrs=attributes(study))
    return ds, encoding


# ---------------------------------------------------------------- locking


class WriterLock:
    """An exclusive, crash-released lock on ``DIR/rotorrub.lock`` (``flock`` plus the holder's PID)."""

    def __init__(self, directory: Path):
        self.path = Path(directory) / LOCK_NAME
        self.fd: int | None = None
        self.previous: dict | None = None

    def acquire(self) -> "WriterLock":
        for _ in range(100):
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                self._lock(fd)
            except BlockingIOError:
                holder = _read_json(fd)
                os.close(fd)
                raise StoreLockedError(_locked_message(self.path.parent, holder)) from None
            except BaseException:
                os.close(fd)
                raise
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if not same:  # released and removed by its holder between our open and lock: retry
                os.close(fd)
                continue
            self.previous = _read_json(fd) or None
            record = {"pid": os.getpid(), "host": socket.gethostname(),
                      "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
            os.ftruncate(fd, 0)
            os.pwrite(fd, json.dumps(record).encode(), 0)
            self.fd = fd
            return self
        raise StoreLockedError(f"{self.path.parent}: could not take the writer lock")

    def _lock(self, fd: int) -> None:
        if fcntl is None:  # pragma: no cover - no flock: a PID check only
            holder = _read_json(fd)
            if holder and holder.get("host") == socket.gethostname() and _pid_alive(holder.get("pid")):
                raise BlockingIOError
            return
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise
        except OSError:  # a file system without flock: fall back to the PID
            holder = _read_json(fd)
            if holder and holder.get("host") == socket.gethostname() and _pid_alive(holder.get("pid")):
                raise BlockingIOError from None

    def release(self) -> None:
        if self.fd is None:
            return
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)
        os.close(self.fd)
        self.fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()


def _read_json(fd: int) -> dict:
    try:
        raw = os.pread(fd, 4096, 0)
        return json.loads(raw.decode()) if raw.strip() else {}
    except (OSError, ValueError):
        return {}


def _pid_alive(pid) -> bool:
    try:
        os.kill(int(pid), 0)
    except (TypeError, ValueError, ProcessLookupError):
        return False
    except PermissionError:
        return True
    return True


def _locked_message(path: Path, holder: dict) -> str:
    who = f"process {holder.get('pid', '?')} on {holder.get('host', '?')} (since {holder.get('started', '?')})"
    return (f"{path} is being written by {who}; a second writer is refused. "
            "Wait for it to finish, or stop it and continue with --resume.")


def read_lock(path: str | Path) -> dict | None:
    """The holder of a store's writer lock, or ``None`` when no live process holds it."""
    lock = Path(path) / LOCK_NAME
    if not lock.exists():
        return None
    try:
        fd = os.open(lock, os.O_RDONLY)
    except OSError:
        return None
    try:
        holder = _read_json(fd)
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
            except BlockingIOError:
                return holder or {}
            except OSError:
                pass
            else:
                fcntl.flock(fd, fcntl.LOCK_UN)
                return None
        return holder if holder and _pid_alive(holder.get("pid")) else None
    finally:
        os.close(fd)


# ---------------------------------------------------------------- the store


@contextlib.contextmanager
def _quiet_zarr():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*[Cc]onsolidated metadata.*")
        warnings.filterwarnings("ignore", message=".*does not have a Zarr V3 specification.*")
        warnings.filterwarnings("ignore", message=".*is not recognized as a component of a Zarr hierarchy.*")
        yield


def is_store(path: str | Path) -> bool:
    """Whether ``path`` holds a rotorrub results store (its root metadata names a study)."""
    meta = Path(path) / "zarr.json"
    if not meta.is_file():
        return False
    try:
        attrs = json.loads(meta.read_text()).get("attributes", {})
    except (OSError, ValueError):
        return False
    return "study_fingerprint" in attrs


class ResultStore:
    """The one writer of a study's results (see the module docstring).

    Open with :meth:`open`; write a task's slab with :meth:`write`; close with
    :meth:`close` (or use it as a context manager), which releases the lock.
    """

    def __init__(self, path: Path, study: Study, lock: WriterLock):
        import zarr

        self.path = path
        self.study = study
        self.lock = lock
        with _quiet_zarr():
            self.group = zarr.open_group(str(path), mode="r+")
        self.variables = variables(study)
        self.arrays = {v.name: self.group[v.name] for v in self.variables}

    # --- opening
    @classmethod
    def open(cls, path: str | Path, study: Study, resume: bool = False) -> "ResultStore":
        """Create the store for ``study`` at ``path``, or reopen it with ``resume=True``.

        Raises :class:`StoreExistsError` (exists, no resume), :class:`StoreLockedError`
        (another live writer), :class:`StoreMismatchError` (made by another study),
        :class:`NotAStoreError` (the path is something else).
        """
        path = Path(path)
        if path.exists():
            holder = read_lock(path)
            if holder is not None:
                raise StoreLockedError(_locked_message(path, holder))
            if not resume:
                raise StoreExistsError(f"{path} exists; pass --resume (resume=True) to continue it, or choose another --out")
            if not is_store(path):
                raise NotAStoreError(f"{path} exists and is not a rotorrub results store")
            lock = WriterLock(path).acquire()
            try:
                cls._check_same_study(path, study)
                _remove_partial_writes(path)
                return cls(path, _stored_layout(path, study), lock)
            except BaseException:
                lock.release()
                raise
        return cls._create(path, study)

    @classmethod
    def _create(cls, path: Path, study: Study) -> "ResultStore":
        path.parent.mkdir(parents=True, exist_ok=True)
        _remove_stale_builds(path)
        tmp = path.parent / f".{path.name}.build-{os.getpid()}"
        if tmp.exists():
            shutil.rmtree(tmp)
        tmp.mkdir()
        lock = WriterLock(tmp).acquire()
        try:
            ds, encoding = template(study)
            with _quiet_zarr():
                ds.to_zarr(str(tmp), mode="a", compute=False, encoding=encoding, consolidated=True, zarr_format=3)
            try:
                os.rename(tmp, path)  # atomic: either the whole skeleton appears, or nothing
            except OSError:
                raise StoreExistsError(f"{path} appeared while it was being created; choose another --out") from None
            lock.path = path / LOCK_NAME
            return cls(path, study, lock)
        except BaseException:
            lock.release()
            shutil.rmtree(tmp, ignore_errors=True)
            raise

    @staticmethod
    def _check_same_study(path: Path, study: Study) -> None:
        attrs = json.loads((path / "zarr.json").read_text()).get("attributes", {})
        if attrs.get("study_fingerprint") == study.fingerprint():
            return
        stored = json.loads(attrs.get("study", "{}"))
        new = study.to_dict()
        key = _first_difference(stored, new, skip=("execution", "study.description")) or "study"
        raise StoreMismatchError(
            f"{path} holds the results of a different study (first difference: {key}); "
            "resume it with the study file it was made by, or choose another --out"
        )

    # --- reading what is there
    def done(self) -> np.ndarray:
        """The ``done`` mask over the grid."""
        return np.asarray(self.arrays["done"][...], dtype=bool)

    def read(self, name: str, slab: tuple) -> np.ndarray:
        return np.asarray(self.arrays[name][slab])

    # --- writing
    def write(self, slab: tuple, data: dict[str, np.ndarray]) -> None:
        """Write one task's results into ``slab``; the data first, ``done`` last (crash-safe order).

        The data variables are written concurrently (one round trip to Zarr's
        event loop); ``done`` only after all of them have been stored.
        """
        values = {}
        for var in self.variables:
            if var.name == "done":
                continue
            value = data[var.name]
            values[var.name] = np.asarray(value, dtype=object) if var.dtype is str else value
        if not self._write_concurrently(slab, values):
            for name, value in values.items():
                self.arrays[name][slab] = value
        self.arrays["done"][slab] = True

    def _write_concurrently(self, slab: tuple, values: dict[str, Any]) -> bool:
        """All data variables in one ``asyncio.gather`` on Zarr's loop; False where that API is missing."""
        try:
            import asyncio

            from zarr.core.sync import sync

            arrays = {name: self.arrays[name]._async_array for name in values}
        except (ImportError, AttributeError):  # pragma: no cover - another zarr
            return False

        async def write_all():
            await asyncio.gather(*[arrays[name].setitem(slab, value) for name, value in values.items()])

        sync(write_all())
        return True

    def close(self) -> None:
        self.lock.release()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _stored_layout(path: Path, study: Study) -> Study:
    """``study`` with the task size of the stored layout (``execution.batch`` may differ on resume)."""
    from dataclasses import replace

    attrs = json.loads((path / "zarr.json").read_text()).get("attributes", {})
    batch = int(attrs.get("layout", {}).get("batch", study.batch))
    return study if batch == study.batch else replace(study, batch=batch)


def _first_difference(a: Any, b: Any, prefix: str = "", skip: tuple[str, ...] = ()) -> str | None:
    if prefix in skip:
        return None
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            sub = f"{prefix}.{key}" if prefix else str(key)
            found = _first_difference(a.get(key), b.get(key), sub, skip)
            if found:
                return found
        return None
    return None if a == b else (prefix or "study")


def _remove_partial_writes(path: Path) -> None:
    """Delete temporary chunk files that a killed writer left (Zarr writes ``*.partial`` then renames)."""
    for root, _dirs, files in os.walk(path):
        for name in files:
            if name.endswith(".partial"):
                with contextlib.suppress(OSError):
                    os.unlink(os.path.join(root, name))


def _remove_stale_builds(path: Path) -> None:
    """Delete skeletons left by creations that were killed before they were renamed into place."""
    prefix = f".{path.name}.build-"
    for entry in path.parent.glob(prefix + "*"):
        try:
            pid = int(entry.name[len(prefix):])
        except ValueError:
            continue
        if not _pid_alive(pid):
            shutil.rmtree(entry, ignore_errors=True)


# ---------------------------------------------------------------- reading results


def open_results(path: str | Path):
    """The stored Dataset (lazy, read-only). Data are valid where ``done`` is true."""
    import xarray as xr

    path = Path(path)
    if not is_store(path):
        raise NotAStoreError(f"{path}: not a rotorrub results store")
    with _quiet_zarr():
        return xr.open_zarr(str(path), consolidated=True, zarr_format=3)


def summary(path: str | Path) -> dict[str, Any]:
    """What ``rotorrub info`` prints: the grid, points done / failed, the strategy, the writer."""
    ds = open_results(path)
    done = np.asarray(ds["done"].values, dtype=bool)
    status = np.asarray(ds["status"].values)
    if "start" in ds["status"].dims:
        axis = ds["status"].dims.index("start")
        failed_any = np.any(status == STATUS_FAILED, axis=axis)
        runs_failed = int(np.sum(status == STATUS_FAILED))
    else:
        failed_any = status == STATUS_FAILED
        runs_failed = int(np.sum(failed_any))
    grid = []
    for name in ds.attrs.get("swept", []):
        values = ds[name].values
        entry: dict[str, Any] = {"name": name, "size": int(values.size)}
        if values.dtype.kind == "f":
            entry.update(first=float(values[0]), last=float(values[-1]))
        else:
            entry["values"] = [str(v) for v in values]
        grid.append(entry)
    reasons: dict[str, int] = {}
    if runs_failed:
        for r in np.asarray(ds["reason"].values).ravel():
            r = str(r)
            if r:
                reasons[r] = reasons.get(r, 0) + 1
    holder = read_lock(path)
    return {
        "path": str(path),
        "title": ds.attrs.get("title"),
        "rotorrub_version": ds.attrs.get("rotorrub_version"),
        "grid": grid,
        "points": int(done.size),
        "done": int(done.sum()),
        "failed": int(np.sum(failed_any & done)),
        "runs_failed": runs_failed,
        "failure_reasons": reasons,
        "complete": bool(done.all()),
        "strategy": ds.attrs.get("strategy"),
        "initial": ds.attrs.get("initial"),
        "starts": int(ds.sizes.get("start", 1)),
        "parameters": ds.attrs.get("parameters"),
        "settings": ds.attrs.get("settings"),
        "analysis": ds.attrs.get("analysis"),
        "writer": holder,
    }


__all__ = [
    "ResultStore",
    "StoreError",
    "StoreExistsError",
    "StoreLockedError",
    "StoreMismatchError",
    "NotAStoreError",
    "WriterLock",
    "open_results",
    "read_lock",
    "summary",
    "template",
    "variables",
    "STATUS_PENDING",
    "STATUS_OK",
    "STATUS_FAILED",
    "MOTION_MEANINGS",
    "STATE_NAMES",
]
