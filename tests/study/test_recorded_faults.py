"""Fault injection into the stores that keep chunk records of every file (basin and branch stores).

The faults of ``test_faults.py`` (deleted, garbled, moved or copied chunks;
deleted or emptied array metadata; deleted arrays; a deleted or truncated
root; lost records), applied to any store folder at random by
:func:`inject_tree`; ``tests/transients/test_basin_faults.py`` and
``tests/continuation/test_branch_faults.py`` check that each is reported and
repaired, and ``benchmarks/fault_matrix.py`` counts them. The chunk records
themselves (:mod:`rotorrub.store.records`) are tested here.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np

from rotorrub.store import records
from rotorrub.study.integrity import ROOT_COPY

TREE_FAULTS = ("delete-chunk", "garble-chunk", "move-chunk", "copy-chunk", "delete-array", "delete-array-metadata",
               "empty-array-metadata", "delete-root", "truncate-root", "delete-records")


def _garbage(rng, file: Path) -> None:
    data = file.read_bytes()
    how = str(rng.choice(["truncate", "flip", "empty", "random"]))
    if how == "truncate":
        file.write_bytes(data[: len(data) // 2])
    elif how == "flip" and data:
        i = int(rng.integers(len(data)))
        file.write_bytes(data[:i] + bytes([data[i] ^ 0xFF]) + data[i + 1:])
    elif how == "empty":
        file.write_bytes(b"")
    else:
        file.write_bytes(rng.integers(0, 256, max(1, len(data)), dtype=np.uint8).tobytes())


def arrays(path: Path, groups: bool = False) -> list[Path]:
    """The array folders of a store (in its groups too, with ``groups``)."""
    out = []
    for meta in sorted(path.rglob("zarr.json")):
        if meta.parent == path:
            continue
        text = meta.read_text(errors="replace")
        if '"node_type": "array"' in text or '"node_type":"array"' in text:
            if groups or meta.parent.parent == path:
                out.append(meta.parent)
    return out


def chunk_files(array: Path) -> list[Path]:
    return sorted(p for p in (array / "c").rglob("*") if p.is_file()) if (array / "c").is_dir() else []


def inject_tree(path: Path, fault: str, rng: np.random.Generator, groups: bool = False) -> str:
    """One fault of kind ``fault`` in the store at ``path``; returns the damaged file or folder."""
    arrs = arrays(path, groups)
    with_chunks = [a for a in arrs if chunk_files(a)]
    if fault in ("delete-chunk", "garble-chunk"):
        array = with_chunks[int(rng.integers(len(with_chunks)))]
        files = chunk_files(array)
        file = files[int(rng.integers(len(files)))]
        if fault == "delete-chunk":
            file.unlink()
        else:
            _garbage(rng, file)
        return str(file)
    if fault in ("move-chunk", "copy-chunk"):
        # a whole, valid chunk of an array over another chunk of the same array (or of the array of the same
        # name in another group: the branches of a branch store have one chunk each)
        by_name: dict[str, list[Path]] = {}
        for a in with_chunks:
            by_name.setdefault(a.name, []).extend(chunk_files(a))
        names = sorted(by_name)
        for k in rng.permutation(len(names)):
            files = by_name[names[int(k)]]
            pairs = [(a, b) for a in files for b in files if a != b and a.read_bytes() != b.read_bytes()]
            if pairs:
                src, dst = pairs[int(rng.integers(len(pairs)))]
                if fault == "move-chunk":
                    os.replace(src, dst)
                else:
                    shutil.copyfile(src, dst)
                return str(dst)
        raise AssertionError("no two chunks of an array differ")
    if fault == "delete-array":
        array = arrs[int(rng.integers(len(arrs)))]
        shutil.rmtree(array)
        return str(array)
    if fault in ("delete-array-metadata", "empty-array-metadata"):
        file = arrs[int(rng.integers(len(arrs)))] / "zarr.json"
        if fault == "delete-array-metadata":
            file.unlink()
        else:
            file.write_text("")
        return str(file)
    if fault in ("delete-root", "truncate-root"):
        file = path / "zarr.json"
        if fault == "delete-root":
            file.unlink()
        else:
            file.write_bytes(file.read_bytes()[:100])
        return str(file)
    if fault == "delete-records":
        (path / records.RECORDS).unlink()
        return str(path / records.RECORDS)
    if fault == "delete-root-and-copy":
        (path / "zarr.json").unlink()
        (path / ROOT_COPY).unlink()
        return str(path / "zarr.json")
    raise AssertionError(fault)


# ---------------------------------------------------------------- the records themselves


def test_the_record_binds_the_bytes_to_their_key():
    a = records.position_crc("r_max/c/0", b"same bytes")
    assert a == records.position_crc("r_max/c/0", b"same bytes")
    assert a != records.position_crc("r_max/c/1", b"same bytes")  # the same chunk at another place
    assert a != records.position_crc("r_max/c/0", b"same byteS")


def test_a_file_is_checked_against_the_records_of_its_own_place(tmp_path):
    (tmp_path / "a").write_bytes(b"one")
    (tmp_path / "b").write_bytes(b"two")
    records.append(tmp_path, [("a", records.position_crc("a", b"one")), ("b", records.position_crc("b", b"two"))])
    got = records.read(tmp_path)
    assert records.check_file(tmp_path / "a", "a", got) is None
    shutil.copyfile(tmp_path / "a", tmp_path / "b")  # cp a b
    assert "moved, copied or altered" in records.check_file(tmp_path / "b", "b", got)
    assert "no record" in records.check_file(tmp_path / "a", "c", got)


def test_garbled_record_lines_lose_records_and_never_invent_them(tmp_path):
    records.append(tmp_path, [("a", 1), ("b", 2)])
    file = tmp_path / records.RECORDS
    file.write_bytes(file.read_bytes()[:-3] + b"\xff\x00garbage\n")
    got = records.read(tmp_path)
    assert got == {"a": {1}}
    assert records.read(tmp_path / "nowhere") is None
