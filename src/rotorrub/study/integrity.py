"""Does a results store hold what its ``done`` mask claims? Verification and repair.

A point is *done* when its results are stored (docs/study-format.md, "Crash
safety and resume"). :func:`verify` checks that claim against the files: every
array's metadata is there and matches the study's layout, every chunk that
holds a done point exists and decodes (each chunk carries a CRC-32C checksum,
the last codec of every array, so garbage bytes are found, not decoded into
wrong numbers), the coordinates read, and the root metadata is consolidated.
It returns an :class:`IntegrityReport`: per variable, the missing and corrupt
chunks, the files, and the done grid points whose data they held.

:func:`repair` (run by ``sweep --resume`` before it plans) deletes corrupt
chunks, rewrites damaged metadata and coordinates from the study (they are
determined by it), marks exactly the affected points not done, and
consolidates the metadata again; the normal resume then recomputes those
points, bit for bit as an uninterrupted run would have.

Reading never trusts the metadata on disk: chunks are decoded through the
metadata the study implies (a *skeleton* store built in a temporary folder),
so a deleted or garbled ``zarr.json`` of an array does not hide its chunks.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import records as chunk_records
from .records import RECORDS
from .store import StoreError

#: metadata fields that define how an array's chunks are laid out and decoded
_LAYOUT_KEYS = ("shape", "data_type", "chunk_grid", "chunk_key_encoding", "fill_value", "dimension_names",
                "node_type", "zarr_format")
#: bytes read at once while checking chunks
_SLAB_BYTES = 64 << 20


class StoreCorruptError(StoreError):
    """A results store whose files do not hold what it claims (exit code 2: a usage error).

    The message names the damaged files and says how to repair the store.
    """



@dataclass
class ChunkProblem:
    """One missing or corrupt chunk of a variable and the done points it held."""

    variable: str
    chunk: tuple[int, ...]
    file: str
    kind: str  # "missing" | "corrupt"
    detail: str
    points: int  # done grid points whose data were in it

    def to_dict(self) -> dict[str, Any]:
        return {"variable": self.variable, "chunk": list(self.chunk), "file": self.file, "kind": self.kind,
                "detail": self.detail, "points": self.points}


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
    records_lost: bool = False  # the store keeps chunk records (rotorrub.study.records) and their file is lost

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


#: a copy of the root metadata (the study, the consolidated metadata), written when the store is created:
#: the root ``zarr.json`` is the one file that nothing else could rebuild
ROOT_COPY = "rotorrub.root.json"


def read_root(path: str | Path, problems: list[str] | None = None) -> dict:
    """The parsed root metadata of a store; :class:`StoreCorruptError` naming the file otherwise.

    When ``zarr.json`` is lost or garbled, its copy (:data:`ROOT_COPY`) is
    used and the loss is appended to ``problems``.
    """
    try:
        return _parse_root(Path(path) / "zarr.json")
    except StoreCorruptError as exc:
        try:
            copy = _parse_root(Path(path) / ROOT_COPY)
        except StoreCorruptError:
            raise exc from None
        if "study_fingerprint" not in copy["attributes"]:
            raise exc from None
        if problems is not None:
            problems.append(f"{Path(path) / 'zarr.json'} is lost or unreadable (its copy {ROOT_COPY} is intact)")
        return copy


def _parse_root(meta: Path) -> dict:
    try:
        root = json.loads(meta.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise StoreCorruptError(f"{meta} is missing: not a rotorrub results store") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise StoreCorruptError(f"{meta} is unreadable ({type(exc).__name__}: {exc}); the study the store holds "
                                "cannot be identified: restore that file, or remove the store and run again") from None
    if not isinstance(root, dict) or not isinstance(root.get("attributes"), dict):
        raise StoreCorruptError(f"{meta} is not the metadata of a Zarr group: not a rotorrub results store")
    return root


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


# ---------------------------------------------------------------- the skeleton


_SKELETONS: dict[tuple, tempfile.TemporaryDirectory] = {}
_SKELETONS_KEPT = 4
_SKELETON_USERS: dict[tuple, int] = {}  # blocks using each skeleton now (one is never removed while in use)
_SKELETON_LOCK = threading.Lock()  # studies may be created and verified in threads (the reproduction)


def _template_digest(study) -> str:
    """SHA-256 of what the empty store of ``study`` is made of: its attributes (the study with its
    description and text, the layout) and its coordinates (names, attributes and values).

    A new store is a copy of the skeleton: two studies share one only when every byte of it is theirs.
    """
    import hashlib

    from .store import _coordinates, attributes

    h = hashlib.sha256(json.dumps(attributes(study), sort_keys=True, default=str).encode())
    for name, c in sorted(_coordinates(study).items()):
        h.update(json.dumps([name, list(c.dims), c.attrs], sort_keys=True, default=str).encode())
        h.update(repr(np.asarray(c.values).tolist()).encode())
    return h.hexdigest()


@contextlib.contextmanager
def skeleton(study):
    """A temporary empty store with the layout ``study`` implies (metadata and coordinates); read it only.

    Built once per study layout in this process (a few are kept, none
    removed while a block uses it): creating a store copies it, verifying
    a store reads it.
    """
    from .. import __version__
    from .store import _quiet_zarr, template

    key = (_template_digest(study), __version__)
    with _SKELETON_LOCK:
        tmp = _SKELETONS.get(key)
        if tmp is None or not Path(tmp.name, "zarr.json").is_file():
            tmp = tempfile.TemporaryDirectory(prefix="rotorrub-skeleton-")
            ds, encoding = template(study)
            with _quiet_zarr():
                ds.to_zarr(tmp.name, mode="w", compute=False, encoding=encoding, consolidated=True, zarr_format=3,
                           write_empty_chunks=True)
            _SKELETONS.pop(key, None)
            _SKELETONS[key] = tmp
        _SKELETON_USERS[key] = _SKELETON_USERS.get(key, 0) + 1
        idle = [k for k in _SKELETONS if not _SKELETON_USERS.get(k)]  # oldest first
        for old in idle[: max(0, len(_SKELETONS) - _SKELETONS_KEPT)]:
            _SKELETONS.pop(old).cleanup()
            _SKELETON_USERS.pop(old, None)
    try:
        yield Path(tmp.name)
    finally:
        with _SKELETON_LOCK:
            _SKELETON_USERS[key] -= 1


def _array_names(root: Path) -> list[str]:
    return sorted(p.name for p in root.iterdir() if (p / "zarr.json").is_file())


def _read_meta(file: Path) -> tuple[dict | None, str | None]:
    try:
        meta = json.loads(file.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None, "missing"
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        return None, f"unreadable ({type(exc).__name__})"
    if not isinstance(meta, dict):
        return None, "unreadable (not a JSON object)"
    return meta, None


def _layout(meta: dict) -> dict:
    return {k: meta.get(k) for k in _LAYOUT_KEYS}


def _has_checksum(meta: dict) -> bool:
    return any(isinstance(c, dict) and c.get("name") == "crc32c" for c in meta.get("codecs", []))


def _chunk_files(directory: Path) -> set[str]:
    """Relative paths of the chunk files of one array (``c/3/0``), temporary files left out."""
    out = set()
    base = directory / "c"
    if base.is_file():
        return {"c"}
    for root, _dirs, files in os.walk(base):
        for name in files:
            if not name.endswith(".partial"):
                out.add(os.path.relpath(os.path.join(root, name), directory).replace(os.sep, "/"))
    return out


# ---------------------------------------------------------------- verification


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
        copy = _parse_root(path / ROOT_COPY)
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

    from .store import _quiet_zarr, variables

    data_names = [v.name for v in variables(study)]
    names = _array_names(skel)
    with tempfile.TemporaryDirectory(prefix="rotorrub-view-") as tmp:
        view = Path(tmp)
        legacy = set()
        for name in names:
            expected, _ = _read_meta(skel / name / "zarr.json")
            meta, problem = _read_meta(path / name / "zarr.json")
            (view / name).mkdir()
            use = expected
            if problem is None and _layout(meta) != _layout(expected):
                problem = "differs from the study's layout"
            elif problem is None and not _has_checksum(meta) and _has_checksum(expected):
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
        with _quiet_zarr():
            store = LocalStore(str(view), read_only=True)
            yield {name: zarr.open_array(store, path=name, mode="r") for name in names}


def read_tolerant(arr) -> np.ndarray:
    """All of an array, with the chunks that do not decode read as its fill value."""
    try:
        return np.asarray(arr[...])
    except Exception:  # noqa: BLE001 - some chunk is corrupt
        pass
    out = np.full(arr.shape, arr.fill_value, dtype=arr.dtype)
    for c in np.ndindex(*_chunk_grid_shape(arr)):
        sl = tuple(slice(i * s, (i + 1) * s) for i, s in zip(c, arr.chunks))
        with contextlib.suppress(Exception):
            out[sl] = arr[sl]
    return out


@contextlib.contextmanager
def reader(path: str | Path, study=None):
    """The arrays of a (possibly damaged) store, each opened through the study's metadata."""
    path = Path(path)
    study = stored_study(path) if study is None else study
    with skeleton(study) as skel, _view(path, study, skel) as arrays:
        yield arrays


def _verify(path: Path, study, skel: Path, report: IntegrityReport) -> None:
    from .store import variables

    data_names = [v.name for v in variables(study)]
    names = _array_names(skel)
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
            for p in _check_chunks(path, name, arrays[name], grid_chunks, study, records):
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


def _position_problem(path: Path, name: str, key: str, records) -> str | None:
    """Why the chunk file ``name/key`` is not the one written there (None: it is, or nothing says)."""
    if records is None:
        return None
    return chunk_records.check_file(path / name / key, f"{name}/{key}", records)


def _check_coordinate(path: Path, skel: Path, name: str, arr, report: IntegrityReport) -> None:
    files = _chunk_files(path / name)
    expected = _chunk_files(skel / name)
    meta, _ = _read_meta(path / name / "zarr.json")
    if meta is not None and not _has_checksum(meta):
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

    from .store import _quiet_zarr

    with _quiet_zarr():
        expected_values = np.asarray(zarr.open_array(str(skel / name), mode="r")[...])
    same = (values.shape == expected_values.shape
            and (np.array_equal(values, expected_values) if values.dtype.kind not in "OTU"
                 else [str(v) for v in values.ravel()] == [str(v) for v in expected_values.ravel()]))
    if not same:  # a coordinate is determined by the study: other values are damage (a chunk copied in)
        report.coordinates.setdefault(name, f"holds values other than the study's ({path / name})")


def _chunk_grid_shape(arr) -> tuple[int, ...]:
    return tuple(-(-s // c) for s, c in zip(arr.shape, arr.chunks))


def _grid_slab(chunk: tuple[int, ...], study) -> tuple:
    """The grid region (a tuple of slices) of a chunk, from its grid coordinates."""
    from .store import chunks as chunk_shape, variables

    done_var = [v for v in variables(study) if v.name == "done"][0]
    shape = chunk_shape(study, done_var)
    return tuple(slice(c * s, (c + 1) * s) for c, s in zip(chunk[: len(study.dims)], shape))


def _grid_chunk_done(done: np.ndarray, study) -> np.ndarray:
    """Per chunk of the grid: does it hold a done point?"""
    if done.ndim == 0:
        return np.asarray(bool(done))
    from .store import chunks as chunk_shape, variables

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
    files = _chunk_files(path / "done") if records is not None else set()
    misplaced = {key: why for key in files if (why := _position_problem(path, "done", key, records))}
    if not misplaced:
        try:
            return np.asarray(arr[...], dtype=bool), problems
        except Exception:  # noqa: BLE001 - some chunk is corrupt: read chunk by chunk
            pass
    done = np.zeros(arr.shape, dtype=bool)
    for c in np.ndindex(*_chunk_grid_shape(arr)):
        sl = tuple(slice(i * s, (i + 1) * s) for i, s in zip(c, arr.chunks))
        key = arr.metadata.encode_chunk_key(c)
        n = int(np.prod([len(range(*s.indices(n))) for s, n in zip(sl, arr.shape)]))
        if key in misplaced:
            problems.append(ChunkProblem("done", c, str(path / "done" / key), "corrupt",
                                         _decode_problem(arr, c) or misplaced[key], n))
            continue
        try:
            done[sl] = np.asarray(arr[sl], dtype=bool)
        except Exception as exc:  # noqa: BLE001
            problems.append(ChunkProblem("done", c, str(path / "done" / key), "corrupt",
                                         f"{type(exc).__name__}: {exc}", n))
    return done, problems


def _check_chunks(path: Path, name: str, arr, grid_chunks: np.ndarray, study, records=None) -> list[ChunkProblem]:
    """Missing chunks where done points are, every chunk that does not decode, and every misplaced chunk."""
    problems = _check_positions(path, name, arr, records)
    seen = {p.file for p in problems}
    files = _chunk_files(path / name)
    ndim = len(study.dims)
    trailing = (0,) * (arr.ndim - ndim)
    for g in zip(*np.nonzero(grid_chunks)) if ndim else [()]:
        if ndim == 0 and not bool(grid_chunks):
            break
        c = tuple(int(i) for i in g) + trailing
        key = arr.metadata.encode_chunk_key(c)
        if key not in files:
            problems.append(ChunkProblem(name, c, str(path / name / key), "missing", "no such file", 0))
    # decode what is there: slabs along the first axis, chunk by chunk where a slab fails
    if not files:
        return problems
    if arr.ndim == 0:
        slabs = [()]
    else:
        row = int(np.prod(arr.shape[1:], dtype=np.int64)) * arr.dtype.itemsize if arr.dtype.kind != "T" else 64
        rows = max(arr.chunks[0], (_SLAB_BYTES // max(1, row)) // arr.chunks[0] * arr.chunks[0])
        slabs = [(slice(a, a + rows),) for a in range(0, arr.shape[0], rows)]
    for slab in slabs:
        try:
            arr[slab]
            continue
        except Exception:  # noqa: BLE001 - find the chunk(s)
            pass
        first = slab[0].start // arr.chunks[0] if slab else 0
        last = -(-min(slab[0].stop, arr.shape[0]) // arr.chunks[0]) if slab else 1
        rest = _chunk_grid_shape(arr)[1:]
        for c0 in range(first, last):
            for crest in np.ndindex(*rest):
                c = (c0,) + tuple(int(i) for i in crest) if arr.ndim else ()
                key = arr.metadata.encode_chunk_key(c)
                if key not in files:
                    continue
                sl = tuple(slice(i * s, (i + 1) * s) for i, s in zip(c, arr.chunks))
                try:
                    arr[sl]
                except Exception as exc:  # noqa: BLE001
                    if str(path / name / key) not in seen:
                        problems.append(ChunkProblem(name, c, str(path / name / key), "corrupt",
                                                     f"{type(exc).__name__}: {exc}", 0))
    return problems


def _check_positions(path: Path, name: str, arr, records) -> list[ChunkProblem]:
    """Every chunk file of ``name`` whose bytes were not written at its position (chunk records)."""
    if records is None:
        return []
    out = []
    for key in sorted(_chunk_files(path / name)):
        why = _position_problem(path, name, key, records)
        if why is None:
            continue
        coords = key.split("/")[1:]
        try:
            c = tuple(int(i) for i in coords)
        except ValueError:
            c = ()
        if len(c) != arr.ndim:
            continue  # not a chunk of this layout: the decoder ignores it
        out.append(ChunkProblem(name, c, str(path / name / key), "corrupt", _decode_problem(arr, c) or why, 0))
    return out


def _decode_problem(arr, c: tuple[int, ...]) -> str | None:
    """Why chunk ``c`` of ``arr`` does not decode (its checksum, its codec), or None."""
    sl = tuple(slice(i * s, (i + 1) * s) for i, s in zip(c, arr.chunks))
    try:
        arr[sl]
    except Exception as exc:  # noqa: BLE001 - any decoding failure
        return f"{type(exc).__name__}: {exc}"
    return None


# ---------------------------------------------------------------- repair


def repair(path: str | Path, study, report: IntegrityReport | None = None) -> IntegrityReport:
    """Make the store consistent again; the affected points become not done (see the module docstring).

    The caller holds the writer lock. Returns the report the repair acted on.
    """
    import zarr

    from .store import _quiet_zarr

    path = Path(path)
    report = verify(path, study) if report is None else report
    if report.ok:
        if report.notes:
            _write_root_copy(path)
        return report
    if _root_lost(path):
        _atomic_copy(path / ROOT_COPY, path / "zarr.json")
    with skeleton(study) as skel:
        for name in report.coordinates:
            shutil.rmtree(path / name, ignore_errors=True)
            shutil.copytree(skel / name, path / name)
        for name in report.metadata:
            (path / name).mkdir(exist_ok=True)
            _atomic_copy(skel / name / "zarr.json", path / name / "zarr.json")
    with _quiet_zarr():
        lost = [p for p in report.chunks if p.variable != "done" and p.points]
        if lost:
            store = chunk_records.RecordingStore(path, chunks_only=True)
            group = zarr.open_group(store=store, mode="r+", use_consolidated=False)
            done = group["done"].with_config({"write_empty_chunks": True})
            for p in lost:  # the whole chunk is gone: every point of it is to be computed again
                done[_grid_slab(p.chunk, study)] = False
        for p in report.chunks:  # after the done marks: a repair killed here is found again
            if p.kind == "corrupt":
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(p.file)
        zarr.consolidate_metadata(str(path), zarr_format=3)
    if report.records_lost:  # after the corrupt chunks are gone: what is left passed its own CRC-32C
        chunk_records.record_existing(path, [k for k in chunk_records.store_files(path)
                                             if chunk_records.is_chunk_key(k)])
    _write_root_copy(path)
    return report


def _root_lost(path: Path) -> bool:
    try:
        _parse_root(path / "zarr.json")
    except StoreCorruptError:
        return True
    return False


def _write_root_copy(path: Path) -> None:
    """Copy the root metadata to :data:`ROOT_COPY` (after the store is created or repaired)."""
    if not _root_lost(path):
        _atomic_copy(path / "zarr.json", path / ROOT_COPY)


def _atomic_copy(src: Path, dst: Path) -> None:
    tmp = dst.with_name(dst.name + f".{os.getpid()}.partial")
    shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


__all__ = ["ROOT_COPY", "ChunkProblem", "IntegrityReport", "StoreCorruptError", "read_root", "repair", "skeleton",
           "stored_study", "verify"]
