"""The exclusive write lock of a Numba cache folder (a ``flock``), shared by :mod:`rotorrub.solver.compat` (which
serialises Numba's cache writes) and :mod:`rotorrub.solver.cache_heal` (which takes it while it checks an index)."""

from __future__ import annotations

import contextlib
import os

LOCK_NAME = ".rotorrub-cache-write.lock"  # in each cache folder
_HELD: dict = {}  # folder -> depth of cache_lock held by this process (flock is not re-entrant across opens)


@contextlib.contextmanager
def cache_lock(folder: str, name: str = LOCK_NAME):
    """Hold the exclusive lock ``name`` of the cache folder ``folder`` (a ``flock``) inside the block.

    :data:`LOCK_NAME` serialises writes; :mod:`rotorrub.solver.cache_heal`
    takes another one (outside, never the other way round) while it checks.
    Re-entrant within a process. Without ``fcntl`` (not POSIX), or where the
    folder cannot be written, the block runs unlocked.
    """
    key = os.path.join(os.path.abspath(folder), name)
    if _HELD.get(key):
        _HELD[key] += 1
        try:
            yield
        finally:
            _HELD[key] -= 1
        return
    try:
        import fcntl

        os.makedirs(folder, exist_ok=True)
        lock = open(os.path.join(folder, name), "ab")
    except (ImportError, OSError):
        yield
        return
    with lock:
        fcntl.flock(lock.fileno(), fcntl.LOCK_EX)
        _HELD[key] = 1
        try:
            yield
        finally:
            _HELD.pop(key, None)
            fcntl.flock(lock.fileno(), fcntl.LOCK_UN)
