"""The results of a study as a Zarr store: crash-safe writes, resume and locking; reading the results back.

**Layout.** :mod:`rotorrub.study.layout` (:func:`template`, :func:`variables`);
the machinery every kind of store shares — root copy, chunk records,
verification, the writer lock — is :mod:`rotorrub.store`.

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
from pathlib import Path
from typing import Any

import numpy as np

from ..store.errors import StoreCorruptError
from ..store.identity import check_unchanged
from ..store.identity import describe as describe_identity
from ..store.lock import LOCK_NAME, WriterLock, _locked_message, _pid_alive, read_lock  # noqa: F401 - re-exported
from ..store.records import RECORDS, RecordingStore
from ..store.root import ROOT_COPY, store_kind, write_root_copy
from ..store.zarr_io import checksummed_compressors  # noqa: F401 - re-exported
from ..store.zarr_io import quiet_zarr as _quiet_zarr
from ..vocabulary import Periodicity
from .integrity import read_root, read_tolerant, reader, stored_study
from .integrity import verify as verify_store
from .layout import (  # noqa: F401 - re-exported: the layout of a results store
    MOTION_MEANINGS,
    STATE_NAMES,
    STATUS_FAILED,
    STATUS_OK,
    STATUS_PENDING,
    Variable,
    _coordinates,
    _dims,
    _trailing_sizes,
    attributes,
    chunks,
    contact_variables,
    model_identity,
    template,
    variables,
)
from .repair import repair
from .skeleton import skeleton
from .spec import Study


from .errors import (  # noqa: E402,F401 - re-exported: the store's errors
    ModelChangedError,
    NotAStoreError,
    ResourceError,
    StoreError,
    StoreExistsError,
    StoreLockedError,
    StoreMismatchError,
)


def check_resources(study: Study, path=None, workers=None):
    """See :func:`rotorrub.study.resources.check_resources`."""
    from .resources import check_resources as check

    return check(study, path, workers)


def estimate_resources(study: Study):
    """See :func:`rotorrub.study.resources.estimate_resources`."""
    from .resources import estimate_resources as estimate

    return estimate(study)


# ---------------------------------------------------------------- the store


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
        with _quiet_zarr():  # every chunk written is recorded with its position (rotorrub.store.records)
            self.group = zarr.open_group(store=RecordingStore(path, chunks_only=True), mode="r+")
        self.variables = variables(study)
        # every chunk a task touches is written, even one that holds only fill values, so that a
        # missing chunk file always means lost data (rotorrub.study.integrity)
        self.arrays = {v.name: self.group[v.name].with_config({"write_empty_chunks": True}) for v in self.variables}
        self.repaired: Any = None  # the IntegrityReport a resume repaired, if anything was damaged

    # --- opening
    @classmethod
    def open(cls, path: str | Path, study: Study, resume: bool = False) -> "ResultStore":
        """Create the store for ``study`` at ``path``, or reopen it with ``resume=True``.

        Raises :class:`StoreExistsError` (exists, no resume), :class:`StoreLockedError`
        (another live writer), :class:`StoreMismatchError` (made by another study),
        :class:`NotAStoreError` (the path is something else).
        """
        path = Path(path)
        if path.exists() and not path.is_dir():
            raise NotAStoreError(f"{path} exists and is not a directory; choose another --out")
        if path.exists() and not _is_empty_dir(path):
            holder = read_lock(path)
            if holder is not None:
                raise StoreLockedError(_locked_message(path, holder))
            if not (path / "zarr.json").exists() and not (path / ROOT_COPY).exists():
                raise NotAStoreError(f"{path} exists and is not a rotorrub results store (no zarr.json); "
                                     "remove it or choose another --out")
            if not resume:
                raise StoreExistsError(f"{path} exists; pass --resume (resume=True) to continue it, or choose another --out")
            lock = WriterLock(path).acquire()
            try:
                try:
                    cls._check_same_study(path, study)
                except StoreCorruptError as exc:
                    raise NotAStoreError(str(exc)) from None
                check_unchanged(path, read_root(path)["attributes"], model_identity(study))
                _remove_partial_writes(path)
                layout = _stored_layout(path, study)
                report = repair(path, layout)
                store = cls(path, layout, lock)
                store.repaired = None if report.ok else report
                return store
            except BaseException:
                lock.release()
                raise
        check_resources(study, path)
        return cls._create(path, study)

    @classmethod
    def _create(cls, path: Path, study: Study) -> "ResultStore":
        path.parent.mkdir(parents=True, exist_ok=True)
        _remove_stale_builds(path)
        if path.exists():  # an empty directory: the new store takes its place
            with contextlib.suppress(OSError):
                path.rmdir()
        tmp = path.parent / f".{path.name}.build-{os.getpid()}"
        if tmp.exists():
            shutil.rmtree(tmp)
        tmp.mkdir()
        lock = WriterLock(tmp).acquire()
        try:
            # the study's empty layout, written once per process (the verification reads it again)
            with skeleton(study) as skel:
                shutil.copytree(skel, tmp, dirs_exist_ok=True)
            (tmp / RECORDS).touch()  # the chunk records, empty until the first chunk is written
            write_root_copy(tmp)
            try:
                os.rename(tmp, path)  # atomic: either the whole skeleton appears, or nothing
            except OSError:
                raise StoreExistsError(f"{path} appeared while it was being created; choose another --out") from None
            lock.directory = path
            return cls(path, study, lock)
        except BaseException:
            lock.release()
            shutil.rmtree(tmp, ignore_errors=True)
            raise

    @staticmethod
    def _check_same_study(path: Path, study: Study) -> None:
        attrs = read_root(path)["attributes"]
        if "study_fingerprint" not in attrs:
            raise NotAStoreError(f"{path} is a Zarr store but not a rotorrub results store (no study_fingerprint); "
                                 "remove it or choose another --out")
        if attrs.get("study_fingerprint") == study.fingerprint() and list(attrs.get("swept", [])) == list(study.dims):
            return
        if attrs.get("study_fingerprint") == study.fingerprint():  # the same axes in another order
            raise StoreMismatchError(
                f"{path} holds the results of the same study with its grid in another order "
                f"(grid: {', '.join(attrs.get('swept', []))}); resume it with the study file it was made by, "
                "or choose another --out")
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

    attrs = read_root(path)["attributes"]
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


def _checked_store_path(path: str | Path) -> tuple[Path, dict]:
    """``(path, root attributes)`` of a directory whose root metadata names a rotorrub study; else :class:`NotAStoreError`."""
    path = Path(path)
    if not path.is_dir():
        raise NotAStoreError(f"{path}: not a rotorrub results store (no such directory)")
    if store_kind(path) == "basin":
        raise NotAStoreError(f"{path} is a basin map store, not the results of a sweep; allowed here: a store "
                             "`rotorrub sweep` wrote (`rotorrub info` describes a basin store)")
    try:
        attrs = read_root(path)["attributes"]
    except StoreCorruptError as exc:
        raise NotAStoreError(str(exc)) from None
    if "study_fingerprint" not in attrs:
        raise NotAStoreError(f"{path}: not a rotorrub results store (its zarr.json names no study)")
    return path, attrs


def open_results(path: str | Path, verify: bool = True, dask: bool = True):
    """The stored Dataset (lazy, read-only). Data are valid where ``done`` is true.

    ``dask``: the variables as dask arrays, a block per chunk (the default); ``False``
    reads them lazily without dask, which is faster for a store that is loaded whole.

    With ``verify`` (the default) the store is checked first
    (:func:`rotorrub.study.integrity.verify`, which reads every chunk once):
    a store that lost data of done points raises
    :class:`~rotorrub.study.integrity.StoreCorruptError` naming the files,
    instead of reading the lost values as NaN or failing later inside a
    decompressor.
    """
    import xarray as xr

    path, _ = _checked_store_path(path)
    if verify:
        report = verify_store(path)
        if not report.ok:
            raise StoreCorruptError(report.message())
    try:
        with _quiet_zarr():
            return xr.open_zarr(str(path), consolidated=True, zarr_format=3, **({} if dask else {"chunks": None}))
    except Exception as exc:  # noqa: BLE001 - unverified and unreadable
        raise StoreCorruptError(f"{path} cannot be read ({type(exc).__name__}: {exc}); "
                                f"`rotorrub info {path}` lists what is damaged") from None


def summary(path: str | Path) -> dict[str, Any]:
    """What ``rotorrub info`` prints: the grid, points done / failed, the strategy, the writer, the integrity.

    ``complete`` is true only when every point is done *and* the store holds
    and can read all of their data (:func:`rotorrub.study.integrity.verify`);
    ``integrity`` lists, per variable, the missing and corrupt chunk files
    and the done points they affect.
    """
    path, attrs = _checked_store_path(path)
    study = stored_study(path)
    report = verify_store(path, study)
    done = report.done & ~report.affected

    with reader(path, study) as arrays:
        status = read_tolerant(arrays["status"])
        reason = read_tolerant(arrays["reason"]) if np.any(status == STATUS_FAILED) else None
        periodicity = read_tolerant(arrays["periodicity"]) if "periodicity" in arrays else None
        periods_run = read_tolerant(arrays["periods_run"]) if "periods_run" in arrays else None
        outside = read_tolerant(arrays["contact_outside_validity"]) if "contact_outside_validity" in arrays else None
    if study.initial.multi_start:
        failed_any = np.any(status == STATUS_FAILED, axis=status.ndim - 1)
        runs_failed = int(np.sum((status == STATUS_FAILED) & done[..., None]))
    else:
        failed_any = status == STATUS_FAILED
        runs_failed = int(np.sum(failed_any & done))
    grid = []
    physical = {}
    if "machine" in (study.text or ""):  # a [machine] study: its speed grid in rpm too (docs/units.md)
        from ..model.machine import store_coordinates

        physical = store_coordinates(study)
    for axis in study.grid:
        entry: dict[str, Any] = {"name": axis.name, "size": int(axis.size)}
        if axis.name == "speed" and "speed_rpm" in physical:
            rpm = np.asarray(physical["speed_rpm"].values)
            entry.update(first_rpm=float(rpm[0]), last_rpm=float(rpm[-1]))
        elif axis.name == "speed" and study.model is not None and getattr(study.model, "scales", None) is not None:
            rpm = 60.0 / (2.0 * np.pi * study.model.scales.time_s)  # a model store: as its speed_rpm coordinate
            entry.update(first_rpm=float(axis.values[0]) * rpm, last_rpm=float(axis.values[-1]) * rpm)
        if axis.name != "friction":
            entry.update(first=float(axis.values[0]), last=float(axis.values[-1]))
        else:
            entry["values"] = [str(v) for v in axis.values]
        grid.append(entry)
    reasons: dict[str, int] = {}
    if runs_failed and reason is not None:
        mask = (status == STATUS_FAILED) & (done[..., None] if study.initial.multi_start else done)
        for r in np.asarray(reason)[mask].ravel():
            r = str(r)
            if r:
                reasons[r] = reasons.get(r, 0) + 1
    holder = read_lock(path)
    runs_done = done[..., None] if study.initial.multi_start else done
    settling = _settling_counts(periodicity, periods_run, (status == STATUS_OK) & runs_done, study.settings.periods)
    return {
        "path": str(path),
        "title": attrs.get("title"),
        "rotorrub_version": attrs.get("rotorrub_version"),
        "grid": grid,
        "points": int(done.size),
        "done": int(done.sum()),
        "failed": int(np.sum(failed_any & done)),
        "runs_failed": runs_failed,
        "failure_reasons": reasons,
        "complete": bool(done.all()) and report.ok,
        "intact": report.ok,
        "integrity": report.to_dict(),
        "problems": report.lines(),
        "strategy": attrs.get("strategy"),
        "initial": attrs.get("initial"),
        "starts": study.starts,
        "parameters": attrs.get("parameters"),
        "swept": [a.name for a in study.grid],  # the grid's axes (range and count: "grid")
        "fixed": {k: v for k, v in (attrs.get("parameters") or {}).items() if k not in study.dims},
        "settings": attrs.get("settings"),
        "analysis": attrs.get("analysis"),
        "writer": holder,
        "model_identity": describe_identity(attrs),
        **settling,
        # runs beyond a contact's max_penetration (docs/models.md, "Validity"), of the done ones
        **({} if outside is None else {"outside_validity": int(np.sum(np.any(outside == 1, axis=-1) & runs_done))}),
    }


def _settling_counts(periodicity, periods_run, ok, periods: int) -> dict[str, Any]:
    """``{"periodicity": {label: runs}, "unsettled": runs, "extended": runs}`` of the successful runs.

    ``unsettled`` counts the runs whose kept window was still drifting
    (:func:`rotorrub.analysis.motion.drift_details`); ``extended`` those that
    ``settle = "extend"`` continued beyond ``settings.periods`` (absent without settling).
    """
    if periodicity is None:
        return {}
    labels = np.asarray(periodicity, dtype=object)[np.broadcast_to(ok, np.shape(periodicity))]
    counts: dict[str, int] = {}
    for label in labels.ravel():
        label = str(label) or "not analysed"
        counts[label] = counts.get(label, 0) + 1
    out: dict[str, Any] = {"periodicity": dict(sorted(counts.items())),
                           "unsettled": counts.get(Periodicity.UNSETTLED.label(), 0)}
    if periods_run is not None:
        out["extended"] = int(np.sum(np.asarray(periods_run)[np.broadcast_to(ok, np.shape(periods_run))] > periods))
    return out


def _is_empty_dir(path: Path) -> bool:
    try:
        return path.is_dir() and not any(path.iterdir())
    except OSError:
        return False


__all__ = [
    "LOCK_NAME",
    "ResourceError",
    "ResultStore",
    "StoreError",
    "StoreExistsError",
    "StoreLockedError",
    "StoreMismatchError",
    "NotAStoreError",
    "WriterLock",
    "check_resources",
    "estimate_resources",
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
