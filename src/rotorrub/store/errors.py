"""The errors of a store: usage errors of the commands that write or read one (exit code 2)."""

from __future__ import annotations


class StoreError(Exception):
    """A store that cannot be written or read as asked (a usage error: exit code 2)."""

    exit_code = 2


class StoreExistsError(StoreError):
    """The store exists and ``resume`` was not asked for."""


class StoreLockedError(StoreError):
    """Another live process is writing the store."""


class StoreMismatchError(StoreError):
    """``resume`` with a study that is not the one the store was made by."""


class ModelChangedError(StoreMismatchError):
    """``resume`` (or reuse) of a store whose model inputs changed since it was written (one line naming the input)."""


class NotAStoreError(StoreError):
    """The path exists but is not a rotorrub store."""


class StoreCorruptError(StoreError):
    """A store whose files do not hold what it claims (exit code 2: a usage error).

    The message names the damaged files and says how to repair the store.
    """


__all__ = ["ModelChangedError", "NotAStoreError", "StoreCorruptError", "StoreError", "StoreExistsError",
           "StoreLockedError", "StoreMismatchError"]
