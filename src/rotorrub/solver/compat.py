"""The one place where rotorrub uses private Numba APIs: fixed dispatcher identities, and functions without reference counting.

(:mod:`rotorrub.solver.cache_heal`, which :func:`serialise_cache_writes`
installs, uses Numba's private cache classes too: the loads that heal.)

**Fixed identities.**
Numba caches :func:`rotorrub.solver.driver.integrate` (``cache=True``) under
its signature, which holds the Numba type of the ``rhs`` argument. That type is
rebuilt, when the cache index is read, from the dispatcher's UUID — a random one
per process unless it is set before first use. Numba has no public API to set
it; its dispatchers have a private one (``_MemoMixin._set_uuid``, and the
name-mangled attribute ``_MemoMixin__uuid`` that says whether one was handed
out), which this module wraps. Numba's versions are bounded in
``pyproject.toml`` (``numba>=0.59,<0.70``) so that a rename is met on purpose,
and :func:`set_fixed_uuid` warns (:class:`CacheIdentityWarning`) rather than
letting every process compile again without a word if the API is not there;
``tests/solver/test_compat.py`` checks that a second fresh process loads the
compiled integrator from the cache instead of compiling it.

**No reference counting.** Numba counts references to the arrays a compiled
function receives (atomic increments and decrements around their uses) and
removes the pairs it can prove redundant; in a function with branches that
call other compiled functions it often cannot, and the stepping functions of
the integrator take seven work arrays: the counting left in costs a fifth of
the integrator's time. The private jit option ``_nrt=False`` compiles a
function without Numba's runtime, hence without any counting; it serves the
functions that only read and write arrays their caller allocated and keeps
alive (:data:`WITHOUT_REFCOUNTS`, empty — with a warning — where Numba lacks
the option). ``tests/solver/test_compat.py`` checks that their compiled code
holds no reference counting.

**One writer at a time.** Numba writes a cache entry by reading the index of
a function, adding the entry under the first free data-file number and
writing both back (``IndexDataCacheFile.save``); two processes that compile
two signatures of one function at the same moment can both take the same
number, and the index can then send one signature to the other's machine
code. :func:`serialise_cache_writes` (installed on import) holds an exclusive
lock on a file in the cache folder around each such write, so that
``rotorrub compile``'s processes, or the workers of a sweep, never mix
their entries; ``tests/solver/test_warmup.py`` writes from two processes at
once and checks every entry.
"""

from __future__ import annotations

import contextlib
import os
import warnings

_UNSET = object()


def _without_refcounts() -> dict:
    from numba.core.options import DefaultOptions

    if hasattr(DefaultOptions, "_nrt"):
        return {"_nrt": False}
    warnings.warn(f"numba {_numba_version()} has no _nrt jit option: the integrator keeps Numba's reference counting "
                  "(slower, results unchanged; see rotorrub.solver.compat)", RuntimeWarning, stacklevel=2)
    return {}


def _numba_version() -> str:
    import numba

    return numba.__version__


WITHOUT_REFCOUNTS = _without_refcounts()  # jit options: compile without Numba's runtime (no allocation inside)


class CacheIdentityWarning(RuntimeWarning):
    """Numba's private UUID API is missing: compiled code for this field is not found again by a new process."""


def is_dispatcher(obj) -> bool:
    """Whether ``obj`` is a Numba dispatcher (``False`` for plain functions, e.g. with ``NUMBA_DISABLE_JIT``)."""
    return getattr(obj, "py_func", None) is not None


def fixed_uuid(dispatcher) -> str | None:
    """The UUID handed out to ``dispatcher`` so far (``None``: none yet, a fixed one can still be set)."""
    value = getattr(dispatcher, "_MemoMixin__uuid", _UNSET)
    return None if value is _UNSET else value


def set_fixed_uuid(dispatcher, uuid: str) -> bool:
    """Give ``dispatcher`` the identity ``uuid`` unless it already has one; return whether it has ``uuid`` now.

    Must run before anything uses the dispatcher's Numba type in a cached
    signature (i.e. before the first compiled call that takes it as an
    argument): an identity once handed out cannot change.
    """
    if not is_dispatcher(dispatcher):
        return False
    if not (hasattr(type(dispatcher), "_set_uuid") and hasattr(dispatcher, "_MemoMixin__uuid")):
        warnings.warn(
            f"numba {_numba_version()} has no Dispatcher._set_uuid / _MemoMixin__uuid: the compiled integrator for "
            f"{dispatcher.py_func.__qualname__} will be compiled again in every process (see rotorrub.solver.compat)",
            CacheIdentityWarning,
            stacklevel=3,
        )
        return False
    current = fixed_uuid(dispatcher)
    if current is None:
        dispatcher._set_uuid(uuid)
        return True
    return current == uuid


from .cache_lock import _HELD, LOCK_NAME, cache_lock  # noqa: E402,F401 - re-exported (the lock's own module)

_LOCK_INSTALLED: list = []


def serialise_cache_writes() -> bool:
    """Make Numba's cache writes exclusive across processes (a ``flock`` on :data:`LOCK_NAME`); whether it is in force.

    Wraps ``numba.core.caching.IndexDataCacheFile.save`` once per process.
    Without ``fcntl`` (not POSIX) or that method, nothing is changed (with a
    :class:`CacheIdentityWarning` for the latter): writes are then as safe as
    Numba makes them. Also installs the healing loads of
    :mod:`rotorrub.solver.cache_heal`: an index verified before this write
    stays verified after it (this process compiled what it adds), and an
    index that cannot be read is replaced rather than failing the write.
    """
    if _LOCK_INSTALLED:
        return True
    from . import cache_heal

    cache_heal.install()
    try:
        import fcntl  # noqa: F401 - cache_lock's
    except ImportError:  # pragma: no cover - not POSIX
        return False
    from numba.core import caching

    cls = getattr(caching, "IndexDataCacheFile", None)
    save = getattr(cls, "save", None)
    if save is None:
        warnings.warn(f"numba {_numba_version()} has no IndexDataCacheFile.save: processes that write the compiled-code "
                      "cache at once are not serialised (see rotorrub.solver.compat)", CacheIdentityWarning, stacklevel=2)
        return False

    def locked_save(self, key, data):
        with cache_lock(self._cache_path):
            verified = cache_heal.is_verified(self._index_path)
            try:
                result = save(self, key, data)
            except OSError:
                raise
            except Exception:  # noqa: BLE001 - an index that cannot be read: start it anew
                cache_heal.remove_index(self._index_path)
                verified = True
                result = save(self, key, data)
            if verified:
                cache_heal._record(self._index_path, cache_heal.digest(self._index_path))
            return result

    locked_save.__wrapped__ = save
    cls.save = locked_save
    _LOCK_INSTALLED.append(save)
    return True


serialise_cache_writes()

__all__ = ["LOCK_NAME", "WITHOUT_REFCOUNTS", "CacheIdentityWarning", "cache_lock", "fixed_uuid", "is_dispatcher",
           "serialise_cache_writes", "set_fixed_uuid"]
