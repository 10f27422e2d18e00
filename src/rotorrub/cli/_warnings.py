"""Clean streams: the warnings of the libraries rotorrub calls stay off the commands' stderr.

Zarr warns about rotorrub's own files beside a store's arrays (its records,
its lock: ``ZarrUserWarning: Object at rotorrub.lock is not recognized ...``),
Numba and Dask about their internals; none of it is the user's to act on,
and a command's stderr is for rotorrub's own one-line errors and warnings.
:func:`library_warnings_hidden` drops, while a command runs, every warning
whose category a library defines (``zarr``, ``numcodecs``, ``numba``,
``llvmlite``, ``dask``, ``distributed``) or that a library's own file raised;
rotorrub's warnings, and those a library attributes to rotorrub's code, are
shown as before. ``ROTORRUB_LIBRARY_WARNINGS=show`` shows them all (for a
developer).
"""

from __future__ import annotations

import contextlib
import os
import warnings

#: the libraries whose warnings a command does not show
LIBRARIES = ("zarr", "numcodecs", "numba", "llvmlite", "dask", "distributed", "tornado")


def from_library(category: type, filename: str) -> bool:
    """Whether a warning of ``category`` raised in ``filename`` is a library's (see :data:`LIBRARIES`)."""
    if getattr(category, "__module__", "").split(".")[0] in LIBRARIES:
        return True
    parts = os.path.normpath(filename or "").split(os.sep)
    return any(p in LIBRARIES for p in parts[-6:-1]) and ("site-packages" in parts or "dist-packages" in parts)


@contextlib.contextmanager
def library_warnings_hidden():
    """Inside the block, library warnings are dropped (restored on exit, with the rest of the warnings state)."""
    if os.environ.get("ROTORRUB_LIBRARY_WARNINGS", "").lower() == "show":
        yield
        return
    with warnings.catch_warnings():
        shown = warnings.showwarning

        def showwarning(message, category, filename, lineno, file=None, line=None):
            if not from_library(category, filename):
                shown(message, category, filename, lineno, file, line)

        warnings.showwarning = showwarning
        yield


__all__ = ["LIBRARIES", "from_library", "library_warnings_hidden"]
