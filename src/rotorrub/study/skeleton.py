"""The skeleton of a study's store: the empty layout a study implies, built once per layout in this process.

Creating a store copies it (:meth:`rotorrub.study.store.ResultStore.open`);
verifying a store reads its chunks through it
(:mod:`rotorrub.study.integrity`: the metadata on disk is never trusted).
"""

from __future__ import annotations

import contextlib
import json
import tempfile
import threading
from pathlib import Path

import numpy as np

from ..store.zarr_io import quiet_zarr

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

    from .layout import _coordinates, attributes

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
    from .layout import template

    key = (_template_digest(study), __version__)
    with _SKELETON_LOCK:
        tmp = _SKELETONS.get(key)
        if tmp is None or not Path(tmp.name, "zarr.json").is_file():
            tmp = tempfile.TemporaryDirectory(prefix="rotorrub-skeleton-")
            ds, encoding = template(study)
            with quiet_zarr():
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


# ---------------------------------------------------------------- verification


__all__ = ["skeleton"]
