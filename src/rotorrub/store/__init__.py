"""The store room: what every kind of rotorrub store shares (docs/architecture.md, docs/study-format.md).

* :mod:`.root` — the root metadata and its copy, a store's kind;
* :mod:`.records` — chunk records: a checksum that binds each file to its position;
* :mod:`.zarr_io` — checksummed codecs, recorded writes, Zarr's noise about our own files;
* :mod:`.chunks` — the chunk files of an array and how they decode;
* :mod:`.verify` — the files checked against their records, and the repair every kind shares;
* :mod:`.lock` — one writer per store;
* :mod:`.identity` — the model's identity recorded in a store and checked on resume;
* :mod:`.errors` — the errors (exit code 2).

Each kind declares its layout with its runner (study: :mod:`rotorrub.study.layout`; basin:
:mod:`rotorrub.transients.basin_store`; branches: :mod:`rotorrub.continuation.study`; run-up:
:mod:`rotorrub.transients.ramp_store`) and uses this room for the rest.

Before 0.4 ``rotorrub.store`` was an alias of :mod:`rotorrub.study.store`; its names
(``open_results``, ``ResultStore``, ``summary`` …) still resolve here, with a
DeprecationWarning, until 0.5.
"""

from __future__ import annotations

import warnings

#: the names the alias module ``rotorrub.store`` gave before 0.4 (those of :mod:`rotorrub.study.store`)
_MOVED = frozenset({
    "LOCK_NAME", "MOTION_MEANINGS", "NotAStoreError", "ResourceError", "ResultStore", "STATE_NAMES", "STATUS_FAILED",
    "STATUS_OK", "STATUS_PENDING", "StoreError", "StoreExistsError", "StoreLockedError", "StoreMismatchError",
    "WriterLock", "check_resources", "estimate_resources", "is_store", "open_results", "read_lock", "summary",
    "template", "variables",
})


def __getattr__(name: str):
    if name not in _MOVED:  # a submodule being imported, or no such name
        raise AttributeError(f"module 'rotorrub.store' has no attribute {name!r}")
    from importlib import import_module

    # the deprecated alias: the study store stands above this room, so it is looked up by name, on use only
    study_store = import_module("rotorrub.study.store")
    warnings.warn(f"rotorrub.store.{name} moved to rotorrub.study.store.{name} (rotorrub.store is the store room "
                  "since 0.4; the alias goes in 0.5)", DeprecationWarning, stacklevel=2)
    return getattr(study_store, name)
