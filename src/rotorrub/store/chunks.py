"""The chunk files of a stored array: which are there, whether each decodes, whether each is at its own position.

Generic over every kind of store (docs/study-format.md, "Integrity"): an
array's metadata read without trusting it (:func:`read_meta`, the fields
that define its layout, whether it carries checksums), its chunk files, its
chunks decoded slab by slab and chunk by chunk where a slab fails
(:func:`check_chunks`), and each chunk file checked against the chunk
records (:func:`check_positions`: a chunk copied over another decodes, but
was not written there). A problem is a :class:`ChunkProblem`.
"""

from __future__ import annotations

import contextlib
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import records as chunk_records

#: metadata fields that define how an array's chunks are laid out and decoded
_LAYOUT_KEYS = ("shape", "data_type", "chunk_grid", "chunk_key_encoding", "fill_value", "dimension_names",
                "node_type", "zarr_format")
#: bytes read at once while checking chunks
_SLAB_BYTES = 64 << 20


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


def array_names(root: Path) -> list[str]:
    return sorted(p.name for p in root.iterdir() if (p / "zarr.json").is_file())


def read_meta(file: Path) -> tuple[dict | None, str | None]:
    try:
        meta = json.loads(file.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None, "missing"
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        return None, f"unreadable ({type(exc).__name__})"
    if not isinstance(meta, dict):
        return None, "unreadable (not a JSON object)"
    return meta, None


def layout_of(meta: dict) -> dict:
    return {k: meta.get(k) for k in _LAYOUT_KEYS}


def has_checksum(meta: dict) -> bool:
    return any(isinstance(c, dict) and c.get("name") == "crc32c" for c in meta.get("codecs", []))


def chunk_files(directory: Path) -> set[str]:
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


def read_tolerant(arr) -> np.ndarray:
    """All of an array, with the chunks that do not decode read as its fill value."""
    try:
        return np.asarray(arr[...])
    except Exception:  # noqa: BLE001 - some chunk is corrupt
        pass
    out = np.full(arr.shape, arr.fill_value, dtype=arr.dtype)
    for c in np.ndindex(*chunk_grid_shape(arr)):
        sl = tuple(slice(i * s, (i + 1) * s) for i, s in zip(c, arr.chunks))
        with contextlib.suppress(Exception):
            out[sl] = arr[sl]
    return out


def chunk_grid_shape(arr) -> tuple[int, ...]:
    return tuple(-(-s // c) for s, c in zip(arr.shape, arr.chunks))


def position_problem(path: Path, name: str, key: str, records) -> str | None:
    """Why the chunk file ``name/key`` is not the one written there (None: it is, or nothing says)."""
    if records is None:
        return None
    return chunk_records.check_file(path / name / key, f"{name}/{key}", records)


def check_chunks(path: Path, name: str, arr, grid_chunks: np.ndarray, ndim: int, records=None) -> list[ChunkProblem]:
    """Missing chunks where done points are, every chunk that does not decode, and every misplaced chunk."""
    problems = check_positions(path, name, arr, records)
    seen = {p.file for p in problems}
    files = chunk_files(path / name)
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
        rest = chunk_grid_shape(arr)[1:]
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


def check_positions(path: Path, name: str, arr, records) -> list[ChunkProblem]:
    """Every chunk file of ``name`` whose bytes were not written at its position (chunk records)."""
    if records is None:
        return []
    out = []
    for key in sorted(chunk_files(path / name)):
        why = position_problem(path, name, key, records)
        if why is None:
            continue
        coords = key.split("/")[1:]
        try:
            c = tuple(int(i) for i in coords)
        except ValueError:
            c = ()
        if len(c) != arr.ndim:
            continue  # not a chunk of this layout: the decoder ignores it
        out.append(ChunkProblem(name, c, str(path / name / key), "corrupt", decode_problem(arr, c) or why, 0))
    return out


def decode_problem(arr, c: tuple[int, ...]) -> str | None:
    """Why chunk ``c`` of ``arr`` does not decode (its checksum, its codec), or None."""
    sl = tuple(slice(i * s, (i + 1) * s) for i, s in zip(c, arr.chunks))
    try:
        arr[sl]
    except Exception as exc:  # noqa: BLE001 - any decoding failure
        return f"{type(exc).__name__}: {exc}"
    return None


__all__ = ["ChunkProblem", "array_names", "check_chunks", "check_positions", "chunk_files", "chunk_grid_shape", "decode_problem",
           "has_checksum", "layout_of", "position_problem", "read_meta", "read_tolerant"]
