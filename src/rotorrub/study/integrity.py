"""Does a results store hold what its ``done`` mask claims? Verification.

A point is *done* when its results are stored (docs/study-format.md, "Crash
safety and resume"). :func:`verify` checks that claim against the files: every
array's metadata is there and matches the study's layout, every chunk that
holds a done point exists and decodes (each chunk carries a CRC-32C checksum,
the last codec of every array, so garbage bytes are found, not decoded into
wrong numbers), the coordinates read, and the root metadata is consolidated.
It returns an :class:`IntegrityReport`: per variable, the missing and corrupt
chunks, the files, and the done grid points whose data they held.

:func:`rotorrub.study.repair.repair` (run by ``sweep --resume`` before it
plans) acts on the report; the machinery every kind of store shares (the root
and its copy, chunk records, decoding chunk by chunk) is :mod:`rotorrub.store`.

Reading never trusts the metadata on disk: chunks are decoded through the
metadata the study implies (a *skeleton* store built in a temporary folder),
so a deleted or garbled ``zarr.json`` of an array does not hide its chunks.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..store import records as chunk_records
from ..store.chunks import (ChunkProblem, array_names, check_chunks, chunk_files, chunk_grid_shape, decode_problem,
                            has_checksum, layout_of, position_problem, read_meta, read_tolerant)
from ..store.errors import StoreCorruptError
from ..store.records import RECORDS
from ..store.root import ROOT_COPY, find_root, parse_root
from ..store.zarr_io import quiet_zarr
from .skeleton import skeleton

@dataclass
class IntegrityReport:
    """What :func:`verify` found (``ok`` when nothing).

    ``metadata``: array name → problem with its ``zarr.json`` (missing,
    unreadable, not the study's layout); ``coordinates``: coordinate name →
    problem; ``chunks``: the missing and corrupt chunks; ``root``: problems
    of the root metadata; ``affected``: the done points whose data are lost
    (grid-shaped mask); ``done_lost``: points whose ``done`` entry itself was
    lost (they read as not done).
    """

    path: str
    root: list[str] = field(default_factory=list)
    metadata: dict[str, str] = field(default_factory=dict)
    coordinates: dict[str, str] = field(default_factory=dict)
    chunks: list[ChunkProblem] = field(default_factory=list)
    affected: np.ndarray | None = None
    done_lost: int = 0
    checksums: bool = True
    done: np.ndarray | None = None  # the done mask as read (unreadable chunks: not done)
    notes: list[str] = field(default_factory=list)  # not damage to data: repaired by --resume all the same
    records_lost: bool = False  # the store keeps chunk records (rotorrub.store.records) and their file is lost

    @property
    def ok(self) -> bool:
        return not (self.root or self.metadata or self.coordinates or self.chunks or self.records_lost)

    @property
    def points_affected(self) -> int:
        return 0 if self.affected is None else int(self.affected.sum())

    def by_variable(self) -> dict[str, dict[str, Any]]:
        """Per variable: its missing and corrupt chunk files and the done points affected."""
        out: dict[str, dict[str, Any]] = {}
        for p in self.chunks:
            entry = out.setdefault(p.variable, {"missing": [], "corrupt": [], "points": 0})
            entry[p.kind].append(p.file)
            entry["points"] += p.points
        return out

    def lines(self, limit: int = 8) -> list[str]:
        """Human-readable problems, one per line (at most ``limit`` chunk lines per variable)."""
        out = [f"root: {r}" for r in self.root]
        out += [f"{name}: metadata {why}" for name, why in sorted(self.metadata.items())]
        out += [f"{name}: coordinate {why}" for name, why in sorted(self.coordinates.items())]
        for name, entry in self.by_variable().items():
            files = entry["missing"] + entry["corrupt"]
            kinds = ", ".join(f"{len(entry[k])} {k}" for k in ("missing", "corrupt") if entry[k])
            shown = ", ".join(files[:limit]) + (", …" if len(files) > limit else "")
            out.append(f"{name}: {kinds} chunk(s) ({shown}); {entry['points']} done point(s) affected")
        if self.done_lost:
            out.append(f"done: {self.done_lost} point(s) lost their done entry (they read as not done)")
        if self.records_lost:
            out.append(f"{RECORDS} (the chunk records) is missing: whether each chunk is at its own position cannot "
                       "be checked; --resume records the chunks again as they are")
        if not self.checksums:
            out.append("note: the chunks carry no checksums (an older store): corrupt bytes may go unseen")
        out += [f"note: {n}" for n in self.notes]
        return out

    def to_dict(self) -> dict[str, Any]:
        return {"ok": self.ok, "root": list(self.root), "metadata": dict(self.metadata),
                "coordinates": dict(self.coordinates), "variables": self.by_variable(),
                "points_affected": self.points_affected, "done_lost": self.done_lost,
                "checksums": self.checksums, "records_lost": self.records_lost, "notes": list(self.notes)}

    def message(self) -> str:
        """One paragraph for an error: what is damaged and how to repair it."""
        return (f"{self.path} is damaged: " + "; ".join(self.lines(limit=3))
                + f". {self.advice}")

    advice: str = "Run the sweep again with --resume to recompute exactly the affected points"


# ---------------------------------------------------------------- reading the root


def read_root(path: str | Path, problems: list[str] | None = None) -> dict:
    """The parsed root metadata of a results store; :class:`StoreCorruptError` naming the file otherwise.

    When ``zarr.json`` is lost or garbled, its copy (:data:`ROOT_COPY`) is
    used and the loss is appended to ``problems``.
    """
    try:
        return parse_root(Path(path) / "zarr.json")
    except StoreCorruptError as exc:
        found = find_root(path, lambda attrs: "study_fingerprint" in attrs)
        if found is None:
            raise exc from None
        if problems is not None:
            problems.append(f"{Path(path) / 'zarr.json'} is lost or unreadable (its copy {ROOT_COPY} is intact)")
        return found[0]


def stored_study(path: str | Path, root: dict | None = None):
    """The :class:`~rotorrub.study.spec.Study` a store was made by (from its ``study`` attribute)."""
    from ..model.parameters import ParameterError
    from .spec import parse_study

    root = read_root(path) if root is None else root
    attrs = root["attributes"]
    try:
        data = json.loads(attrs["study"])  # written with sorted keys: the grid order is in "swept"
        grid = data.get("grid", {})
        swept = attrs.get("swept", list(grid))
        if sorted(swept) == sorted(grid):
            data["grid"] = {name: grid[name] for name in swept}
        study = parse_study(data, text=attrs.get("study_toml", ""), name=str(attrs.get("title", "study")))
    except (KeyError, TypeError, ValueError, ParameterError) as exc:
        raise StoreCorruptError(f"{Path(path) / 'zarr.json'}: the study attribute is unreadable "
                                f"({type(exc).__name__}: {exc})") from None
    if study.fingerprint() != attrs.get("study_fingerprint"):
        raise StoreCorruptError(f"{Path(path) / 'zarr.json'}: the study attribute does not match the store's "
                                "study_fingerprint")
    return study


def verify(path: str | Path, study=None) -> IntegrityReport:
    """Check that every done point's data are stored and readable (see the module docstring).

    ``study`` defaults to the one recorded in the store. Raises
    :class:`StoreCorruptError` when the root metadata itself is lost (nothing
    can be checked then).
    """
    path = Path(path)
    report = IntegrityReport(str(path))
    root = read_root(path, report.root)
    if study is None:
        study = stored_study(path, root)
    if not isinstance(root.get("consolidated_metadata"), dict):
        report.root.append("zarr.json has no consolidated metadata")
    try:
        copy = parse_root(path / ROOT_COPY)
        if copy["attributes"].get("study_fingerprint") != root["attributes"].get("study_fingerprint"):
            report.notes.append(f"{ROOT_COPY} is not a copy of this store's root metadata: --resume writes it again")
    except StoreCorruptError:
        report.notes.append(f"{ROOT_COPY} (the copy of the root metadata) is missing or unreadable: "
                            "--resume writes it again")
    with skeleton(study) as skel:
        _verify(path, study, skel, report)
    return report


@contextlib.contextmanager
def _view(path: Path, study, skel: Path, report: IntegrityReport | None = None):
    """The store's arrays opened through the study's metadata (a folder of links to the chunks).

    Problems with the metadata on disk go to ``report``. Yields ``{name: zarr.Array}``.
    """
    import zarr
    from zarr.storage import LocalStore

    from .layout import variables

    data_names = [v.name for v in variables(study)]
    names = array_names(skel)
    with tempfile.TemporaryDirectory(prefix="rotorrub-view-") as tmp:
        view = Path(tmp)
        legacy = set()
        for name in names:
            expected, _ = read_meta(skel / name / "zarr.json")
            meta, problem = read_meta(path / name / "zarr.json")
            (view / name).mkdir()
            use = expected
            if problem is None and layout_of(meta) != layout_of(expected):
                problem = "differs from the study's layout"
            elif problem is None and not has_checksum(meta) and has_checksum(expected):
                legacy.add(name)  # made before checksums: its chunks decode with its own metadata
                use = meta
            if problem is not None and report is not None:
                key = "coordinates" if name not in data_names else "metadata"
                getattr(report, key)[name] = f"{problem} ({path / name / 'zarr.json'})"
            (view / name / "zarr.json").write_text(json.dumps(use))
            if (path / name / "c").exists():
                os.symlink((path / name / "c").absolute(), view / name / "c")
        if report is not None:
            report.checksums = not legacy
        with quiet_zarr():
            store = LocalStore(str(view), read_only=True)
            yield {name: zarr.open_array(store, path=name, mode="r") for name in names}


@contextlib.contextmanager
def reader(path: str | Path, study=None):
    """The arrays of a (possibly damaged) store, each opened through the study's metadata."""
    path = Path(path)
    study = stored_study(path) if study is None else study
    with skeleton(study) as skel, _view(path, study, skel) as arrays:
        yield arrays


def _verify(path: Path, study, skel: Path, report: IntegrityReport) -> None:
    from .layout import variables

    data_names = [v.name for v in variables(study)]
    names = array_names(skel)
    records = _records(path, report)
    with _view(path, study, skel, report) as arrays:
        for name in names:
            if name not in data_names:
                _check_coordinate(path, skel, name, arrays[name], report)
        done, done_problems = _read_done(path, arrays["done"], study, records)
        report.done_lost = sum(p.points for p in done_problems)
        report.chunks.extend(done_problems)
        grid_chunks = _grid_chunk_done(done, study)
        affected = np.zeros(done.shape, dtype=bool)
        for name in data_names:
            if name == "done":
                continue
            for p in check_chunks(path, name, arrays[name], grid_chunks, len(study.dims), records):
                p.points = int(done[_grid_slab(p.chunk, study)].sum())
                report.chunks.append(p)
                affected[_grid_slab(p.chunk, study)] |= done[_grid_slab(p.chunk, study)]
        report.affected = affected
        report.done = done


def _records(path: Path, report: IntegrityReport) -> dict[str, set[int]] | None:
    """The store's chunk records (None: an older store that keeps none; then a note)."""
    records = chunk_records.read(path)
    kept = False
    with contextlib.suppress(StoreCorruptError):
        kept = bool(read_root(path)["attributes"].get(chunk_records.ATTRIBUTE))
    if records is None and kept:
        report.records_lost = True
    elif records is None:
        report.notes.append("the chunks carry no position records (an older store): a chunk copied over another "
                            "may go unseen")
    return records


def _check_coordinate(path: Path, skel: Path, name: str, arr, report: IntegrityReport) -> None:
    files = chunk_files(path / name)
    expected = chunk_files(skel / name)
    meta, _ = read_meta(path / name / "zarr.json")
    if meta is not None and not has_checksum(meta):
        expected = set()  # an older store: a chunk of fill values only was not written
    missing = sorted(expected - files)
    if missing:
        report.coordinates.setdefault(name, f"chunk missing ({path / name / missing[0]})")
        return
    try:
        values = np.asarray(arr[...])
    except Exception as exc:  # noqa: BLE001 - any decoding failure is corruption
        report.coordinates.setdefault(name, f"unreadable ({type(exc).__name__}) in {path / name}")
        return
    import zarr

    with quiet_zarr():
        expected_values = np.asarray(zarr.open_array(str(skel / name), mode="r")[...])
    same = (values.shape == expected_values.shape
            and (np.array_equal(values, expected_values) if values.dtype.kind not in "OTU"
                 else [str(v) for v in values.ravel()] == [str(v) for v in expected_values.ravel()]))
    if not same:  # a coordinate is determined by the study: other values are damage (a chunk copied in)
        report.coordinates.setdefault(name, f"holds values other than the study's ({path / name})")


def _grid_slab(chunk: tuple[int, ...], study) -> tuple:
    """The grid region (a tuple of slices) of a chunk, from its grid coordinates."""
    from .layout import chunks as chunk_shape, variables

    done_var = [v for v in variables(study) if v.name == "done"][0]
    shape = chunk_shape(study, done_var)
    return tuple(slice(c * s, (c + 1) * s) for c, s in zip(chunk[: len(study.dims)], shape))


def _grid_chunk_done(done: np.ndarray, study) -> np.ndarray:
    """Per chunk of the grid: does it hold a done point?"""
    if done.ndim == 0:
        return np.asarray(bool(done))
    from .layout import chunks as chunk_shape, variables

    done_var = [v for v in variables(study) if v.name == "done"][0]
    shape = chunk_shape(study, done_var)
    out = done
    for axis, c in enumerate(shape):
        n = -(-out.shape[axis] // c)
        pad = [(0, 0)] * out.ndim
        pad[axis] = (0, n * c - out.shape[axis])
        padded = np.pad(out, pad)
        out = padded.reshape(out.shape[:axis] + (n, c) + out.shape[axis + 1:]).any(axis=axis + 1)
    return out


def _read_done(path: Path, arr, study, records=None) -> tuple[np.ndarray, list[ChunkProblem]]:
    """The done mask, with the points of unreadable or misplaced chunks read as not done."""
    problems: list[ChunkProblem] = []
    files = chunk_files(path / "done") if records is not None else set()
    misplaced = {key: why for key in files if (why := position_problem(path, "done", key, records))}
    if not misplaced:
        try:
            return np.asarray(arr[...], dtype=bool), problems
        except Exception:  # noqa: BLE001 - some chunk is corrupt: read chunk by chunk
            pass
    done = np.zeros(arr.shape, dtype=bool)
    for c in np.ndindex(*chunk_grid_shape(arr)):
        sl = tuple(slice(i * s, (i + 1) * s) for i, s in zip(c, arr.chunks))
        key = arr.metadata.encode_chunk_key(c)
        n = int(np.prod([len(range(*s.indices(n))) for s, n in zip(sl, arr.shape)]))
        if key in misplaced:
            problems.append(ChunkProblem("done", c, str(path / "done" / key), "corrupt",
                                         decode_problem(arr, c) or misplaced[key], n))
            continue
        try:
            done[sl] = np.asarray(arr[sl], dtype=bool)
        except Exception as exc:  # noqa: BLE001
            problems.append(ChunkProblem("done", c, str(path / "done" / key), "corrupt",
                                         f"{type(exc).__name__}: {exc}", n))
    return done, problems


__all__ = ["ROOT_COPY", "ChunkProblem", "IntegrityReport", "StoreCorruptError", "read_root", "read_tolerant",
           "skeleton", "stored_study", "verify"]
