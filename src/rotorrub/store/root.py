"""A store's root metadata and its copy: reading (falling back to the copy), copying, restoring; a store's kind.

Every rotorrub store is a Zarr group whose root ``zarr.json`` holds what the
store is (its attributes: the study, the request, the kind). That file is the
one that nothing else could rebuild, so every store keeps a copy of it,
:data:`ROOT_COPY`, written after each change of the root attributes
(:func:`write_root_copy`, atomically). A reader whose ``zarr.json`` is lost or
garbled uses the copy and says so (``lost``); a repair restores it
(:func:`restore_root`). With both lost the store cannot be identified and is
refused, never overwritten (docs/study-format.md, "Integrity").
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Callable

from .errors import StoreCorruptError

#: the copy of the root metadata, beside ``zarr.json``
ROOT_COPY = "rotorrub.root.json"

#: a store's kind from its root attributes: (kind, test), the first that holds
KINDS: tuple[tuple[str, Callable[[dict], bool]], ...] = (
    ("study", lambda a: "study_fingerprint" in a),
    ("basin", lambda a: a.get("kind") == "basin"),
    ("branches", lambda a: a.get("rotorrub_kind") == "rotorrub-branches"),
    ("ramp", lambda a: a.get("kind") == "ramp"),
    ("map", lambda a: a.get("kind") == "motion_map"),
)


def parse_root(meta: Path) -> dict:
    """The parsed root metadata file ``meta``; :class:`StoreCorruptError` naming it when missing or unreadable."""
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


def _parsed(meta: Path) -> dict | None:
    try:
        return parse_root(meta)
    except StoreCorruptError:
        return None


def find_root(path: str | Path, accept: Callable[[dict], bool] = lambda attrs: True) -> tuple[dict, bool] | None:
    """``(root metadata, lost)`` of the store at ``path`` whose attributes ``accept`` takes: from ``zarr.json``,
    or from :data:`ROOT_COPY` when that is lost or garbled (``lost`` true); None when neither is such a root."""
    path = Path(path)
    root = _parsed(path / "zarr.json")
    if root is not None and accept(root["attributes"]):
        return root, False
    copy = _parsed(path / ROOT_COPY)
    if copy is not None and accept(copy["attributes"]):
        return copy, True
    return None


def store_kind(path: str | Path) -> str | None:
    """``"study"``, ``"basin"``, ``"branches"``, ``"ramp"`` or ``"map"``: what the store at ``path`` holds (None: no store)."""
    path = Path(path)
    if not path.is_dir():
        return None
    for kind, test in KINDS:
        if find_root(path, test) is not None:
            return kind
    return None


def root_lost(path: str | Path) -> bool:
    """Whether the store's ``zarr.json`` is missing or unreadable."""
    return _parsed(Path(path) / "zarr.json") is None


def copy_intact(path: str | Path) -> bool:
    """Whether the store's :data:`ROOT_COPY` is there and parses."""
    return _parsed(Path(path) / ROOT_COPY) is not None


def write_root_copy(path: str | Path) -> None:
    """Copy the root metadata to :data:`ROOT_COPY` (after the store is created, changed or repaired)."""
    path = Path(path)
    if not root_lost(path):
        atomic_copy(path / "zarr.json", path / ROOT_COPY)


def restore_root(path: str | Path) -> None:
    """Put the copy back in place of a lost ``zarr.json``."""
    path = Path(path)
    atomic_copy(path / ROOT_COPY, path / "zarr.json")


def atomic_copy(src: Path, dst: Path) -> None:
    """Copy ``src`` over ``dst`` through a temporary file and a rename: ``dst`` is never half written."""
    tmp = dst.with_name(dst.name + f".{os.getpid()}.partial")
    shutil.copyfile(src, tmp)
    os.replace(tmp, dst)


__all__ = ["KINDS", "ROOT_COPY", "atomic_copy", "copy_intact", "find_root", "parse_root", "restore_root", "root_lost", "store_kind",
           "write_root_copy"]
