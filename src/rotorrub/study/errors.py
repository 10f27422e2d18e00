"""The errors of a results store (:mod:`rotorrub.store.errors`) and of a study's resources (exit code 2)."""

from __future__ import annotations

from ..store.errors import (  # noqa: F401 - re-exported: the errors the study commands raise
    ModelChangedError,
    NotAStoreError,
    StoreCorruptError,
    StoreError,
    StoreExistsError,
    StoreLockedError,
    StoreMismatchError,
)


class ResourceError(StoreError):
    """The study would need more disk or memory than this machine has (checked before any work)."""


__all__ = ["ModelChangedError", "NotAStoreError", "ResourceError", "StoreCorruptError", "StoreError",
           "StoreExistsError", "StoreLockedError", "StoreMismatchError"]
