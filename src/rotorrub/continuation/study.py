"""Continuation studies: a study file with a ``[continuation]`` table, its branches stored in Zarr (docs/continuation.md §7).

A continuation study is a study file (docs/study-format.md) whose
``[continuation]`` table (or ``[[continuation]]`` array of tables, one per
branch family) says which branch to continue::

    [parameters]
    e = 0.353
    [grid]                     # optional: one branch per grid point and continuation
    mu = [0.0, 0.1]
    [[continuation]]
    name = "synchronous"       # optional label (default: the value of from)
    from = "synchronous"       # synchronous | orbit
    vary = "speed"             # the continued parameter
    start = 0.5                # its start value (or fixed in [parameters])
    to = 8.0                   # optional end value
    max_points = 400           # optional, default 500
    x0 = [0, 0, 0, 0]          # optional start state (see rotorrub branch --x0)

``[settings]`` (optional) holds the start run's numerics (``from = "orbit"``:
the run that lands on the orbit). Validation is done once, here, with the
dotted key of the offending entry (``continuation.vary``,
``continuation[1].max_points``, ``grid.mu``) in a
:class:`~rotorrub.model.parameters.ParameterError`.

The store (:func:`run_continuation_study`) is one Zarr group per branch
(``b000``, ``b001``, … : :meth:`Branch.to_dataset` plus the branch's grid
values and continuation name in its attributes) under a root whose attributes
hold the study text, the fixed parameters, the grid, the continuations and the
rotorrub version. :func:`open_branches` reads it back as :class:`Branch`
objects (:func:`branch_from_dataset`). Branch order is the grid's row-major
order, continuations innermost; every branch is computed independently, so the
numbers do not depend on the order or on which branches were already stored.
"""

from __future__ import annotations

import itertools
import json
import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..model.parameters import MODEL_FIELDS, ParameterError, RotorParameters, SimulationSettings, parse_state
from ..store.errors import ModelChangedError
from ..store.identity import builtin_identity, check_unchanged, identity_attrs
from ..store.lock import WriterLock, _locked_message, read_lock
from ..store.records import ATTRIBUTE, RECORDS
from ..store.zarr_io import recording_group, write_dataset
from .api import STARTS, check_max_points, continue_branch
from .branch import DEFAULT_MAX_POINTS, Branch, branch_from_dataset  # noqa: F401 - re-exported: a stored branch read back
from .branch_integrity import (STORE_KIND, BranchStoreError, read_branch_root, repair_branches,  # noqa: F401
                               verify_branches, write_root_copy)
from .problem import CONTINUABLE, ParameterLens

TABLES = ("study", "parameters", "grid", "settings", "continuation")
KEYS = ("name", "from", "vary", "start", "to", "max_points", "x0")
SETTINGS_KEYS = ("periods", "keep", "samples_per_period", "rtol", "atol", "max_steps")


@dataclass(frozen=True)
class Continuation:
    """One ``[continuation]`` entry, validated."""

    name: str
    start_kind: str
    vary: str
    start: float | None
    to: float | None
    max_points: int
    x0: tuple[float, float, float, float] | None

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "from": self.start_kind, "vary": self.vary, "start": self.start, "to": self.to,
                "max_points": self.max_points, "x0": None if self.x0 is None else list(self.x0)}


@dataclass(frozen=True)
class BranchJob:
    """One branch of a study: the grid point, the continuation, and the start parameters."""

    index: int
    group: str
    continuation: Continuation
    grid_point: dict[str, Any]
    params: RotorParameters


@dataclass(frozen=True)
class ContinuationStudy:
    """A validated continuation study (:func:`parse_continuation_study`)."""

    name: str
    description: str
    fixed: dict[str, Any]
    grid: tuple[tuple[str, tuple], ...]
    continuations: tuple[Continuation, ...]
    settings: SimulationSettings
    text: str = ""
    jobs: tuple[BranchJob, ...] = field(default_factory=tuple)

    @property
    def size(self) -> int:
        return len(self.jobs)


def is_continuation_study(source: str | Path) -> bool:
    """Whether a study file (path) has a ``[continuation]`` table (so ``rotorrub sweep`` hands it here)."""
    try:
        data = _toml(Path(source).read_text(encoding="utf-8"))
    except (OSError, ParameterError):
        return False
    return "continuation" in data


def _toml(text: str) -> dict:
    import tomllib

    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("study", f"not valid TOML: {exc}") from None


def _rename(prefix: str, exc: ParameterError) -> ParameterError:
    message = str(exc)
    head = f"{exc.field}: "
    return ParameterError(f"{prefix}.{exc.field}", message[len(head):] if message.startswith(head) else message)


def _entries(raw: Any) -> list[tuple[str, dict]]:
    if isinstance(raw, dict):
        return [("continuation", raw)]
    if isinstance(raw, list) and raw and all(isinstance(t, dict) for t in raw):
        return [(f"continuation[{i}]" if len(raw) > 1 else "continuation", t) for i, t in enumerate(raw)]
    raise ParameterError("continuation", f"got {raw!r}; allowed: a table [continuation] or tables [[continuation]]")


def _number(value: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(key, f"got {value!r}; allowed: a finite number")
    return float(value)


def _parse_entry(key: str, table: dict, fixed_table: dict, grid_table: dict) -> Continuation:
    for k in table:
        if k not in KEYS:
            raise ParameterError(f"{key}.{k}", f"unknown key; allowed: {', '.join(KEYS)}")
    start_kind = table.get("from", "synchronous")
    if start_kind not in STARTS:
        raise ParameterError(f"{key}.from", f"got {start_kind!r}; allowed: {', '.join(STARTS)}")
    vary = table.get("vary", "speed")
    if vary not in CONTINUABLE:
        raise ParameterError(f"{key}.vary", f"got {vary!r}; allowed: {', '.join(CONTINUABLE)}")
    if vary in grid_table:
        raise ParameterError(f"grid.{vary}", f"also continued by {key}.vary; allowed: a parameter other than {vary}")
    start = None
    if "start" in table:
        if vary in fixed_table:
            raise ParameterError(f"{key}.start", f"{vary} is also fixed in [parameters]; allowed: one of the two")
        start = _number(table["start"], f"{key}.start")
        try:
            MODEL_FIELDS[vary].check(start)
        except ParameterError as exc:
            raise ParameterError(f"{key}.start", str(exc)[len(f"{exc.field}: "):]) from None
    elif vary not in fixed_table:
        raise ParameterError(f"{key}.start", f"required (or fix {vary} in [parameters]); allowed: a value of {vary}")
    to = None if table.get("to") is None else _number(table["to"], f"{key}.to")
    max_points = check_max_points(table.get("max_points", DEFAULT_MAX_POINTS), f"{key}.max_points")
    x0 = None
    if "x0" in table:
        try:
            x0 = parse_state(table["x0"], "x0")
        except ParameterError as exc:
            raise _rename(key, exc) from None
    name = table.get("name", start_kind)
    if not isinstance(name, str) or not name:
        raise ParameterError(f"{key}.name", f"got {name!r}; allowed: a non-empty string")
    return Continuation(name=name, start_kind=start_kind, vary=vary, start=start, to=to, max_points=int(max_points), x0=x0)


def _grid_values(name: str, spec: Any) -> tuple:
    """The values of one ``[grid]`` axis, validated by the sweep's own rules (:func:`rotorrub.study.spec.parse_study`)."""
    from ..study.spec import parse_study

    study = parse_study({"parameters": {"speed": 1.0} if name != "speed" else {}, "grid": {name: spec}})
    return tuple(study.grid[0].values)


def parse_continuation_study(data: dict, text: str = "", name: str = "branches") -> ContinuationStudy:
    """Validate the parsed TOML of a continuation study; every error names its dotted key."""
    if not isinstance(data, dict):
        raise ParameterError("study", "not a table")
    for key in data:
        if key not in TABLES:
            raise ParameterError(key, f"unknown table in a continuation study; allowed: {', '.join(TABLES)}")
    if "continuation" not in data:
        raise ParameterError("continuation", "required in a continuation study; allowed: a table [continuation]")
    for key in ("study", "parameters", "grid", "settings"):
        if key in data and not isinstance(data[key], dict):
            raise ParameterError(key, f"got {data[key]!r}; allowed: a table [{key}]")
    meta = data.get("study", {})
    for k in meta:
        if k not in ("name", "description", "seed"):
            raise ParameterError(f"study.{k}", "unknown key; allowed: name, description, seed")
    name = meta.get("name", name)
    description = meta.get("description", "")
    for k, v in (("name", name), ("description", description)):
        if not isinstance(v, str):
            raise ParameterError(f"study.{k}", f"got {v!r}; allowed: a string")

    fixed_table = dict(data.get("parameters", {}))
    grid_table = dict(data.get("grid", {}))
    allowed = tuple(RotorParameters.__dataclass_fields__)
    for k in fixed_table:
        if k not in allowed:
            raise ParameterError(f"parameters.{k}", f"unknown key; allowed: {', '.join(allowed)}")
        if k in grid_table:
            raise ParameterError(f"parameters.{k}", "also swept in [grid]; allowed: fix it or sweep it, not both")
    grid = tuple((k, _grid_values(k, v)) for k, v in grid_table.items())
    continuations = tuple(_parse_entry(key, t, fixed_table, grid_table) for key, t in _entries(data["continuation"]))
    names = [c.name for c in continuations]
    if len(set(names)) != len(names):
        raise ParameterError("continuation.name", f"repeated names {names}; allowed: distinct names")

    settings_table = data.get("settings", {})
    for k in settings_table:
        if k not in SETTINGS_KEYS:
            raise ParameterError(f"settings.{k}", f"unknown key; allowed: {', '.join(SETTINGS_KEYS)}")
    try:
        settings = SimulationSettings(**settings_table)
    except ParameterError as exc:
        raise _rename("settings", exc) from None

    from ..study.resources import check_branch_count  # the branches, before any is made (issue 24)

    check_branch_count([len(v) for _, v in grid], len(continuations))
    jobs = []
    grid_names = [g for g, _ in grid]
    for values in itertools.product(*[v for _, v in grid]) if grid else [()]:
        point = dict(zip(grid_names, values))
        for c in continuations:
            model = {**fixed_table, **point}
            if c.start is not None:
                model[c.vary] = c.start
            if "speed" not in model:
                raise ParameterError("parameters.speed", "required when the branch is not continued in speed; "
                                                         "allowed: a finite number > 0")
            try:
                params = RotorParameters(**model)
            except ParameterError as exc:
                section = "grid" if exc.field in point else "parameters"
                raise _rename(section, exc) from None
            key = "continuation" if len(continuations) == 1 else f"continuation[{continuations.index(c)}]"
            try:
                lens = ParameterLens(params, c.vary, rotating=params.g == 0.0)
            except ParameterError as exc:
                raise _rename("parameters", exc) from None
            if c.to is not None and (not (lens.bounds[0] <= c.to <= lens.bounds[1]) or c.to == lens.value):
                raise ParameterError(f"{key}.to", f"got {c.to!r}; allowed: a value of {c.vary} in its range, "
                                                  f"other than the start {lens.value:g}")
            index = len(jobs)
            jobs.append(BranchJob(index=index, group=f"b{index:03d}", continuation=c, grid_point=point, params=params))
    varied = set(grid_names) | {c.vary for c in continuations}
    fixed = {k: v for k, v in jobs[0].params.to_dict().items() if k not in varied}
    return ContinuationStudy(name=name, description=description, fixed=fixed, grid=grid, continuations=continuations,
                             settings=settings, text=text, jobs=tuple(jobs))


def load_continuation_study(source: str | Path) -> ContinuationStudy:
    """Read and validate a continuation study from a file path (or TOML text)."""
    if isinstance(source, Path) or (isinstance(source, str) and "\n" not in source):
        path = Path(source)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise ParameterError("study", f"cannot read {str(path)!r}: {exc.strerror}") from None
        name = path.stem
    else:
        text, name = str(source), "branches"
    return parse_continuation_study(_toml(text), text=text, name=name)


def run_job(job: BranchJob, settings: SimulationSettings) -> Branch:
    """Continue one branch of a study (a failed start is a branch with status ``failed`` and its reason)."""
    c = job.continuation
    return continue_branch(job.params, start=c.start_kind, vary=c.vary, to=c.to, max_points=c.max_points,
                           x0=c.x0, simulation=settings)


def _root_attrs(study: ContinuationStudy) -> dict[str, Any]:
    from .. import __version__

    return {
        "rotorrub_kind": STORE_KIND,
        "rotorrub_version": __version__,
        "title": study.name,
        "description": study.description,
        "study": study.text,
        "parameters": json.dumps(study.fixed),
        "grid": json.dumps([[name, list(values)] for name, values in study.grid]),
        "continuations": json.dumps([c.to_dict() for c in study.continuations]),
        "settings": json.dumps(study.settings.to_dict(), default=list),
        "branches": json.dumps([{"group": j.group, "continuation": j.continuation.name, **j.grid_point} for j in study.jobs]),
        **identity_attrs(builtin_identity(study.fixed)),  # rotorrub.store.identity: checked by --resume
    }


def is_branch_store(path: str | Path) -> bool:
    """Whether ``path`` is a Zarr store written by :func:`run_continuation_study` (its root, or the copy of it, says so)."""
    return Path(path).is_dir() and read_branch_root(path) is not None


def _root_group(path: Path, mode: str = "a"):
    """The store's root group, every file written through it recorded (rotorrub.store.records)."""
    return recording_group(path, mode=mode)


def run_continuation_study(study: ContinuationStudy, out: str | Path, resume: bool = False,
                           progress=None) -> list[Branch]:
    """Continue every branch of ``study`` into the Zarr store ``out``; return the branches in store order.

    ``resume``: keep the branches a previous run of the same study stored and
    compute the rest. Without it an existing path is an error
    (:class:`BranchStoreError`), as is resuming a store of another study.
    """
    out = Path(out)
    done: set[str] = set()
    if out.exists() and not (out.is_dir() and not any(out.iterdir())):
        if not resume:
            raise BranchStoreError(f"{out}: exists; allowed: a new path, or --resume to complete it")
        found = read_branch_root(out) if out.is_dir() else None
        if found is None:
            raise BranchStoreError(f"{out}: not a branch store (rotorrub sweep of a [continuation] study), or its "
                                   "root metadata and the copy of it are both lost; allowed: a new path")
        if found[0]["attributes"].get("study") != study.text:
            raise BranchStoreError(f"{out}: made by another study (its study text differs); allowed: a new path")
        try:
            check_unchanged(out, found[0]["attributes"], builtin_identity(study.fixed))
        except ModelChangedError as exc:
            raise BranchStoreError(str(exc)) from None
        holder = read_lock(out)
        if holder is not None:
            raise BranchStoreError(_locked_message(out, holder))
        lock = WriterLock(out).acquire()
        try:
            report = verify_branches(out)
            repair_branches(out, report)
            done = set(verify_branches(out).complete())
        except BaseException:
            lock.release()
            raise
    else:
        root = _root_group(out, mode="w")
        root.attrs.update({**_root_attrs(study), ATTRIBUTE: RECORDS, "complete": "[]"})
        (out / RECORDS).touch()
        write_root_copy(out)
        lock = WriterLock(out).acquire()
    try:
        for job in study.jobs:
            if job.group in done:
                continue
            if (out / job.group).exists():  # a write a killed run left half done
                shutil.rmtree(out / job.group)
            branch = run_job(job, study.settings)
            ds = branch.to_dataset()
            ds.attrs.update({"continuation": job.continuation.name, "from": job.continuation.start_kind,
                             "grid_point": json.dumps(job.grid_point)})
            _write(ds, out, job.group)
            done.add(job.group)
            _root_group(out).attrs["complete"] = json.dumps(sorted(done))
            write_root_copy(out)
            if progress is not None:
                progress(job, branch)
    finally:
        lock.release()
    return open_branches(out).branches


def _write(ds, out: Path, group: str) -> None:
    # zero-length dimensions (a failed branch has no points; most have no special point) become
    # one-element placeholders that the attribute ``n_point`` / ``n_special`` says to drop
    n_point, n_special = ds.sizes.get("point", 0), ds.sizes.get("special", 0)
    if n_point == 0 or n_special == 0:
        ds = ds.copy()
        if n_point == 0:
            ds = _pad(ds, "point")
        if n_special == 0:
            ds = _pad(ds, "special")
    ds.attrs.update({"n_point": int(n_point), "n_special": int(n_special)})
    write_dataset(ds, out, group=group, mode="w")


def _pad(ds, dim: str):
    import xarray as xr

    out = {}
    for name, var in ds.data_vars.items():
        if dim in var.dims:
            shape = tuple(1 if d == dim else ds.sizes[d] for d in var.dims)
            fill = False if var.dtype == bool else (0 if var.dtype.kind in "iu" else np.nan)
            out[name] = xr.Variable(var.dims, np.full(shape, fill, dtype=var.dtype), var.attrs)
        else:
            out[name] = var
    return xr.Dataset(out, attrs=ds.attrs)


@dataclass
class BranchSet:
    """The branches of a branch store, with the study's attributes and each branch's labels."""

    path: Path
    attrs: dict[str, Any]
    branches: list[Branch]
    labels: list[dict[str, Any]]
    report: Any = None  # the rotorrub.continuation.branch_integrity.BranchReport of the store

    def select(self, continuation: str | None = None, **grid) -> list[Branch]:
        """The branches of one continuation name and/or grid values (nearest float match to 1e-9)."""
        out = []
        for b, lab in zip(self.branches, self.labels):
            if continuation is not None and lab["continuation"] != continuation:
                continue
            if all(k in lab and _same(lab[k], v) for k, v in grid.items()):
                out.append(b)
        return out


def _same(a, b) -> bool:
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    return abs(float(a) - float(b)) <= 1e-9 * max(1.0, abs(float(b)))


def open_branches(path: str | Path, damaged: str = "refuse") -> BranchSet:
    """Read a branch store back: one :class:`Branch` per stored group, in store order.

    The store is verified first (:mod:`rotorrub.continuation.branch_integrity`):
    ``damaged="refuse"`` raises :class:`BranchStoreError` naming the damage;
    ``"skip"`` leaves the damaged branches out (``BranchSet.report`` says which).
    """
    import xarray as xr

    path = Path(path)
    if not is_branch_store(path):
        raise BranchStoreError(f"{path}: not a branch store (rotorrub sweep of a [continuation] study)")
    report = verify_branches(path)
    if not report.ok and damaged == "refuse":
        raise BranchStoreError(report.message())
    attrs = dict(report.attrs)
    complete = set(report.complete()) - set(report.damaged)
    branches, labels = [], []
    try:
        entries = json.loads(attrs["branches"])
    except (KeyError, TypeError, ValueError):
        raise BranchStoreError(f"{path}: its root metadata does not list the branches; remove it and run again") from None
    for entry in entries:
        if entry["group"] not in complete:
            continue
        try:
            ds = xr.open_zarr(str(path), group=entry["group"], consolidated=False).load()
            branches.append(branch_from_dataset(ds))
        except Exception as exc:  # noqa: BLE001 - verified, yet unreadable: damage all the same
            if damaged == "refuse":
                raise BranchStoreError(f"{path}: branch {entry['group']} cannot be read ({type(exc).__name__}); "
                                       "run the sweep again with --resume to continue it again") from None
            report.damaged[entry["group"]] = [f"unreadable ({type(exc).__name__})"]
            continue
        labels.append(entry)
    return BranchSet(path=path, attrs=attrs, branches=branches, labels=labels, report=report)


__all__ = ["Continuation", "ContinuationStudy", "BranchJob", "BranchSet", "BranchStoreError", "STORE_KIND",
           "parse_continuation_study", "load_continuation_study", "run_continuation_study", "run_job",
           "open_branches", "branch_from_dataset", "is_branch_store", "is_continuation_study"]
