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
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..model.parameters import MODEL_FIELDS
from ..vocabulary import Motion, Periodicity, PointStatus
from .spec import Study

# variable-length strings (Zarr's "string" data type); NumPy < 2 has only object arrays
_STRING_DTYPE = np.dtypes.StringDType() if hasattr(np.dtypes, "StringDType") else np.dtype(object)
STATE_NAMES = ("phi_x", "phi_y", "dphi_x", "dphi_y")
# the stored codes (rotorrub.vocabulary), as plain ints for the arrays' fill values
STATUS_PENDING, STATUS_OK, STATUS_FAILED = (int(s) for s in PointStatus)
STATUS_MEANINGS = PointStatus.labels()
MOTION_MEANINGS = Motion.labels()


from .errors import (  # noqa: E402,F401 - re-exported: the store's errors
    NotAStoreError,
    ResourceError,
    StoreError,
    StoreExistsError,
    StoreLockedError,
    StoreMismatchError,
)
from .lock import LOCK_NAME, WriterLock, _locked_message, _pid_alive, read_lock  # noqa: E402,F401 - re-exported


def check_resources(study: Study, path=None, workers=None):
    """See :func:`rotorrub.study.resources.check_resources`."""
    from .resources import check_resources as check

    return check(study, path, workers)


def estimate_resources(study: Study):
    """See :func:`rotorrub.study.resources.estimate_resources`."""
    from .resources import estimate_resources as estimate

    return estimate(study)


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
                 {"long_name": "state on the stroboscopic Poincaré section tau = k 2 pi / speed (docs/model.md §2)", "units": "1"}),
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
            Variable("periodicity", (), str, "",
                     {"long_name": "periodicity of the Poincaré sequence (" + ", ".join(Periodicity.labels()) + ")"}),
            Variable("whirl_speed", (), np.float64, np.nan,
                     {"long_name": "mean angular speed of the disc centre (+ with the spin)", "units": "rad per unit tau"}),
            Variable("drift", (), np.float64, np.nan,
                     {"long_name": "largest step of the Poincaré points over the second half of the kept window, "
                                   "relative to their RMS size (unsettled above the periodicity tolerance while "
                                   "the steps shrink or grow; rotorrub.analysis.motion.drift_details)", "units": "1"}),
        ]
        if a.peaks:
            out += [
                Variable("peak_frequency", ("peak",), np.float64, np.nan,
                         {"long_name": "frequency of a full-spectrum peak (+ forward, - backward whirl)", "units": "rad per unit tau"}),
                Variable("peak_amplitude", ("peak",), np.float64, np.nan,
                         {"long_name": "amplitude of a full-spectrum peak", "units": "1"}),
            ]
    if study.settings.settle != "off":
        out.append(Variable("periods_run", (), np.int64, 0,
                            {"long_name": "forcing periods integrated: the kept window ends here (more than "
                                          "settings.periods where settle = extend continued a drifting run)"}))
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
    if study.model is not None:  # a [model] study: one set of variables per contact (docs/models.md)
        out += contact_variables(study)
    if study.initial.multi_start:
        out += [
            Variable("attractor", (), np.int16, -1,
                     {"long_name": "which of the point's distinct attractors the start landed on (0, 1, ...; -1 failed)"}),
            Variable("n_attractors", (), np.int16, 0,
                     {"long_name": "distinct attractors found by the starts of the point"}, per_start=False),
        ]
    out.append(Variable("done", (), bool, False, {"long_name": "the point's results are stored"}, per_start=False))
    return out


def contact_variables(study: Study) -> list[Variable]:
    """The per-contact variables of a ``[model]`` study, along the ``contact`` dimension (model units)."""
    out = [
        Variable("contact_r_max", ("contact",), np.float64, np.nan,
                 {"long_name": "largest displacement from the stator centre at the contact", "units": "model length"}),
        Variable("contact_r_min", ("contact",), np.float64, np.nan,
                 {"long_name": "smallest displacement from the stator centre at the contact", "units": "model length"}),
        Variable("contact_share", ("contact",), np.float64, np.nan,
                 {"long_name": "share of kept samples in contact at the contact", "units": "1"}),
        Variable("contact_force_max", ("contact",), np.float64, np.nan,
                 {"long_name": "largest normal contact force", "units": "model force"}),
    ]
    if study.analysis.motion:
        out += [
            Variable("contact_motion", ("contact",), np.int8, 0,
                     {"long_name": "motion class at the contact (rotorrub.analysis.motion)",
                      "flag_values": list(range(len(MOTION_MEANINGS))), "flag_meanings": " ".join(MOTION_MEANINGS)}),
            Variable("contact_whirl_speed", ("contact",), np.float64, np.nan,
                     {"long_name": "mean whirl speed at the contact (+ with the spin)", "units": "rad per model time"}),
        ]
    return out


def _dims(study: Study, var: Variable) -> tuple[str, ...]:
    start = ("start",) if (study.initial.multi_start and var.per_start) else ()
    return study.dims + start + var.trailing


def _trailing_sizes(study: Study) -> dict[str, int]:
    return {
        "start": study.starts,
        "section": study.settings.keep,
        "state": study.n_states,
        "frequency": len(study.analysis.frequency),
        "peak": study.analysis.peaks,
        "exponent": study.n_states,
        "contact": 0 if study.model is None else len(study.model.contacts),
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
        elif study.model is not None:
            attrs = {"long_name": f"value {axis.name} of model {study.model.name}", "units": "model units"}
            values = np.array(axis.values, dtype=np.float64)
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
    if study.model is None:
        coords["state"] = xr.Variable(("state",), np.array(STATE_NAMES, dtype=object),
                                      {"long_name": "state (scaled rotations and their tau-derivatives)"})
    else:
        coords["state"] = xr.Variable(("state",), np.array(study.model.state_names, dtype=object),
                                      {"long_name": f"state of model {study.model.name}"})
        coords["contact"] = xr.Variable(("contact",), np.array([c.name for c in study.model.contacts], dtype=object),
                                        {"long_name": "rub location of the model"})
    if study.analysis.spectrum:
        coords["frequency"] = xr.Variable(("frequency",), study.analysis.frequency,
                                          {"long_name": "signed angular frequency (+ forward, - backward whirl)",
                                           "units": "rad per unit tau"})
    if study.analysis.motion and study.analysis.peaks:
        coords["peak"] = xr.Variable(("peak",), np.arange(study.analysis.peaks, dtype=np.int64),
                                     {"long_name": "spectral peak, strongest first"})
    if study.analysis.lyapunov:
        coords["exponent"] = xr.Variable(("exponent",), np.arange(1, study.n_states + 1, dtype=np.int64),
                                         {"long_name": "Lyapunov exponent index, largest first"})
    if study.initial.multi_start:
        coords["start"] = xr.Variable(("start",), np.arange(study.starts, dtype=np.int64),
                                      {"long_name": "initial state of a multi-start point"})
    if "machine" in (study.text or ""):  # physical coordinates of a [machine] study (docs/units.md)
        from ..model.machine import store_coordinates

        coords.update(store_coordinates(study))
    if study.model is not None and getattr(study.model, "scales", None) is not None and "speed" in study.dims:
        # a model store's speed in rpm beside the model speed Ω T (rotorrub.model.conversion.speed_si; docs/units.md)
        rpm = 60.0 / (2.0 * np.pi * study.model.scales.time_s)
        coords["speed_rpm"] = xr.Variable(("speed",), np.asarray(study.axis("speed").values, dtype=np.float64) * rpm,
                                          {"long_name": "spin speed", "units": "rpm"})
    return coords


def attributes(study: Study) -> dict[str, Any]:
    """Dataset attributes: what the results are of and how they were computed."""
    from .. import __version__

    d = study.to_dict()
    settings = d["settings"]
    extra = {}
    if study.model is not None and getattr(study.model, "scales", None) is not None:
        sc = study.model.scales  # the figures' SI axes (plots.study.model_physical_dataset)
        extra["model_scales"] = {"length_m": sc.length_m, "time_s": sc.time_s, "force_N": sc.force_N}
        extra["model_units"] = {"speed": f"rad per {sc.time_s:.9g} s (speed_rpm: rpm)", "length": f"{sc.length_m:.9g} m",
                                "force": f"{sc.force_N:.9g} N", "time": f"{sc.time_s:.9g} s"}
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
        "chunk_records": "rotorrub.chunks",  # rotorrub.study.records: where each chunk belongs
        **extra,
    }


def checksummed_compressors() -> tuple:
    """The bytes codecs of every stored array: Zstandard (Zarr's default), then a CRC-32C checksum.

    The checksum is the last codec, so a chunk whose bytes were changed on
    disk fails to decode with a checksum error instead of decoding into wrong
    numbers (:mod:`rotorrub.study.integrity`). It changes the bytes on disk,
    not the data.
    """
    from zarr.codecs import Crc32cCodec, ZstdCodec

    return (ZstdCodec(level=0, checksum=False), Crc32cCodec())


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
        # one lazy block per variable (never computed: only the metadata is written), so that
        # planning a large grid builds no task graph of its chunks
        if var.dtype is str:
            arr = da.full(shape, "", dtype=_STRING_DTYPE, chunks=-1)
        else:
            arr = da.full(shape, var.fill, dtype=var.dtype, chunks=-1)
        data_vars[var.name] = xr.Variable(dims, arr, dict(var.attrs))
        enc: dict[str, Any] = {"chunks": chunk, "compressors": checksummed_compressors()}
        if var.dtype is not str and np.issubdtype(np.dtype(var.dtype), np.floating):
            enc["_FillValue"] = var.fill
        encoding[var.name] = enc
    for name, c in coords.items():
        encoding[name] = {"compressors": checksummed_compressors()}
        if c.dtype.kind == "f":
            encoding[name]["_FillValue"] = None
    ds = xr.Dataset(data_vars, coords=coords, attrs=attributes(study))
    return ds, encoding


# ---------------------------------------------------------------- the store


#: what Zarr says of a rotorrub store that is no news: its consolidated metadata, its own files beside the arrays
_ZARR_NOISE = (".*[Cc]onsolidated metadata.*", ".*does not have a Zarr V3 specification.*",
               ".*is not recognized as a component of a Zarr hierarchy.*")


@contextlib.contextmanager
def _quiet_zarr():
    """Zarr's warnings about a store's own files silenced, for the process (``catch_warnings`` is not
    thread-safe, and sweeps may run in threads; ``filterwarnings`` replaces an equal filter, so this adds none twice)."""
    for message in _ZARR_NOISE:
        warnings.filterwarnings("ignore", message=message)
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
        from .records import RecordingStore

        with _quiet_zarr():  # every chunk written is recorded with its position (rotorrub.study.records)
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
        from .integrity import ROOT_COPY, StoreCorruptError, repair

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
            from .integrity import skeleton

            # the study's empty layout, written once per process (the verification reads it again)
            with skeleton(study) as skel:
                shutil.copytree(skel, tmp, dirs_exist_ok=True)
            from .integrity import _write_root_copy
            from .records import RECORDS

            (tmp / RECORDS).touch()  # the chunk records, empty until the first chunk is written
            _write_root_copy(tmp)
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
        from .integrity import read_root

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

    from .integrity import read_root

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
    from .integrity import StoreCorruptError, read_root

    path = Path(path)
    if not path.is_dir():
        raise NotAStoreError(f"{path}: not a rotorrub results store (no such directory)")
    from ..transients.basin_integrity import is_basin_store

    if is_basin_store(path):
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

    from .integrity import StoreCorruptError
    from .integrity import verify as verify_store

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
    from .integrity import reader, stored_study
    from .integrity import verify as verify_store

    path, attrs = _checked_store_path(path)
    study = stored_study(path)
    report = verify_store(path, study)
    done = report.done & ~report.affected
    from .integrity import read_tolerant

    with reader(path, study) as arrays:
        status = read_tolerant(arrays["status"])
        reason = read_tolerant(arrays["reason"]) if np.any(status == STATUS_FAILED) else None
        periodicity = read_tolerant(arrays["periodicity"]) if "periodicity" in arrays else None
        periods_run = read_tolerant(arrays["periods_run"]) if "periods_run" in arrays else None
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
        "settings": attrs.get("settings"),
        "analysis": attrs.get("analysis"),
        "writer": holder,
        **settling,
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
