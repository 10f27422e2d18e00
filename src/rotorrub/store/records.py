"""Chunk records: a checksum that says where each file of a store belongs (docs/study-format.md, "Integrity").

Every chunk of a store carries a CRC-32C of its own bytes (the last codec of
each array, :func:`rotorrub.store.zarr_io.checksummed_compressors`): garbage
bytes are found. That checksum does not say *where* the chunk belongs, so a
chunk copied over another chunk of the same array (``cp r_max/c/0
r_max/c/1``) decodes into wrong numbers. The **chunk records** close that
gap: whenever the writer stores a file, the file's key and a CRC-32 of the
key followed by its bytes are appended to :data:`RECORDS` in the store,
before the file itself is written (so a file on disk always has its record,
whatever instant a crash hits). Verification recomputes the CRC of each file
*with the key of the place it is found at*; a file whose CRC is not among
the records of its key was not written there by rotorrub (moved, copied,
altered), and is damage.

The records are one line per write, ``<crc32 hex> <key>``, appended with
``O_APPEND`` (a line is written whole); unreadable lines are skipped, so a
garbled log loses records (its files then read as damage and are
recomputed), never invents them. A file written several times keeps every
record: results are deterministic, so an older record of a key is the same
bytes or bytes of the same computation.

A store whose root names the records (attribute ``chunk_records``) and has
lost the file is reported; ``--resume`` records its files again as they are,
after their own CRC-32C check (their positions could not be checked then).
Stores made before the records exist are read as before, with a note.
"""

from __future__ import annotations

import os
import re
import threading
import zlib
from pathlib import Path

from zarr.storage import LocalStore

#: the file of the records in a store, and the root attribute that says a store keeps them
RECORDS = "rotorrub.chunks"
ATTRIBUTE = "chunk_records"
_LINE = re.compile(r"([0-9a-f]{8}) (\S+)")
_LOCK = threading.Lock()


def position_crc(key: str, data: bytes) -> int:
    """CRC-32 of ``key``, a NUL and ``data``: the same bytes at another key give another value."""
    return zlib.crc32(data, zlib.crc32(key.encode("utf-8") + b"\0")) & 0xFFFFFFFF


def is_chunk_key(key: str) -> bool:
    """Whether a store key names a chunk (``name/c/0/1``, ``group/name/c/0``), not metadata."""
    parts = key.split("/")
    return "c" in parts[:-1] or parts[-1] == "c"


def append(path: str | Path, entries: list[tuple[str, int]]) -> None:
    """Append records ``(key, crc)`` to the store at ``path`` (one ``write`` of whole lines)."""
    if not entries:
        return
    text = "".join(f"{crc:08x} {key}\n" for key, crc in entries).encode("ascii", "backslashreplace")
    file = Path(path) / RECORDS
    with _LOCK:
        try:
            fd = os.open(file, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        except FileNotFoundError:  # the store's first file: its folder is made by the write that follows
            file.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(file, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        try:
            os.write(fd, text)
        finally:
            os.close(fd)


def read(path: str | Path) -> dict[str, set[int]] | None:
    """``{key: {crc, ...}}`` of the store at ``path``; ``None`` when it has no records file."""
    try:
        data = (Path(path) / RECORDS).read_bytes()
    except FileNotFoundError:
        return None
    except OSError:
        return {}
    out: dict[str, set[int]] = {}
    for line in data.decode("ascii", "replace").splitlines():
        m = _LINE.fullmatch(line)
        if m:
            out.setdefault(m[2], set()).add(int(m[1], 16))
    return out


def check_file(file: Path, key: str, records: dict[str, set[int]]) -> str | None:
    """``None`` when the file at ``key`` is one rotorrub wrote there; else why not."""
    try:
        data = file.read_bytes()
    except OSError as exc:
        return f"unreadable ({type(exc).__name__})"
    known = records.get(key)
    if not known:
        return "no record of it being written here"
    if position_crc(key, data) not in known:
        return "not the file written at this position (moved, copied or altered)"
    return None


def check_tree(path: str | Path, records: dict[str, set[int]], prefix: str = "", skip_missing=None,
               skip_present=()) -> list[tuple[str, str]]:
    """``(key, what is wrong)`` for the files under ``prefix``: each present one checked against its records,
    each recorded one that is not there "missing" (unless ``skip_missing(key)``)."""
    root = Path(path)
    present = set(store_files(root, prefix))
    out = []
    for key in sorted(present):
        if key in skip_present:
            continue
        why = check_file(root / key, key, records)
        if why is not None:
            out.append((key, why))
    for key in sorted(records):
        if (prefix and not key.startswith(prefix)) or key in present or key.startswith("rotorrub."):
            continue
        if skip_missing is not None and skip_missing(key):
            continue
        out.append((key, "missing"))
    return out


def record_existing(path: str | Path, keys: list[str]) -> None:
    """Record the files ``keys`` of a store as they are now (a store whose records were lost)."""
    root = Path(path)
    entries = []
    for key in keys:
        try:
            entries.append((key, position_crc(key, (root / key).read_bytes())))
        except OSError:
            continue
    append(root, entries)


class RecordingStore(LocalStore):
    """A Zarr :class:`~zarr.storage.LocalStore` that records every file it writes (see the module docstring).

    ``chunks_only``: record chunk files only (a sweep store, whose metadata
    is checked against the study's layout instead); else metadata too.
    """

    def __init__(self, root, *, read_only: bool = False, chunks_only: bool = False):
        super().__init__(root, read_only=read_only)
        self.chunks_only = chunks_only

    def with_read_only(self, read_only: bool = False):
        return type(self)(self.root, read_only=read_only, chunks_only=self.chunks_only)

    async def set(self, key: str, value) -> None:
        if not self.chunks_only or is_chunk_key(key):
            append(self.root, [(key, position_crc(key, value.to_bytes()))])
        return await super().set(key, value)


def store_files(path: str | Path, prefix: str = "") -> list[str]:
    """The keys of every file of a store under ``prefix`` (its own bookkeeping files and temporaries left out)."""
    root = Path(path)
    base = root / prefix if prefix else root
    out = []
    for folder, _dirs, files in os.walk(base):
        for name in files:
            if name.endswith(".partial") or name.startswith("rotorrub.") or name.endswith(".rotorrub-probe"):
                continue
            out.append(os.path.relpath(os.path.join(folder, name), root).replace(os.sep, "/"))
    return sorted(out)


__all__ = ["ATTRIBUTE", "RECORDS", "RecordingStore", "append", "check_file", "check_tree", "is_chunk_key", "position_crc", "read",
           "record_existing", "store_files"]
