"""The errors of a results store: usage errors of the study commands (exit code 2)."""

from __future__ import annotations


class StoreError(Exception):
    """A results store that cannot be written as asked (a usage error: exit code 2)."""

    exit_code = 2


class StoreExistsError(StoreError):
    """The store exists and ``resume`` was not asked for."""


class StoreLockedError(StoreError):
    """Another live process is writing the store."""


class StoreMismatchError(StoreError):
    """``resume`` with a study that is not the one the store was made by."""


class NotAStoreError(StoreError):
    """The path exists but is not a rotorrub results store."""


class ResourceError(StoreError):
    """The study would need more disk or memory than this machine has (checked before any work)."""


__all__ = ["NotAStoreError", "ResourceError", "StoreError", "StoreExistsError", "StoreLockedError",
           "StoreMismatchError"]
