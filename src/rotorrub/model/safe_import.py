"""Import third-party packages that load native code by path, safely (issue 24, "Safe third-party imports").

ROSS imports ``ccp``, which, when ``RPPREFIX`` is unset, points CoolProp at the *current folder* and loads
``librefprop.so`` from it with ctypes: a library planted where a user runs ``rotorrub run --model x.toml``
would execute. The same import prints CoolProp's REFPROP banner on stdout from C++ (so ``--json`` was not
JSON) and a ``UserWarning`` on stderr. :func:`safe_import` imports a module so that:

* ``RPPREFIX`` (REFPROP's folder) is a private empty folder of this process when the user has not set it
  (a user's own REFPROP installation is respected), restored afterwards;
* the import runs with the working directory set to that empty folder, and without the working directory
  or the model's folder on ``sys.path`` (``python -m`` puts the working directory there), both restored;
* whatever the import writes, on file descriptors 1 and 2 (C code included) and on ``sys.stdout`` /
  ``sys.stderr``, goes to a log file (:data:`LOG_NAME` in a private folder, :func:`last_log`), not to the
  command's streams; a failed import shows the log's tail in its message.

The working directory is process-wide: the import happens before any worker thread of a command starts.
"""

from __future__ import annotations

import atexit
import contextlib
import importlib
import os
import sys
import tempfile
import warnings
from pathlib import Path
from types import ModuleType

#: environment variables that name REFPROP's folder (ccp reads RPPREFIX; CoolProp's own root is respected)
REFPROP_VARIABLES = ("RPPREFIX",)
LOG_NAME = "import.log"

_private: dict[str, Path] = {}


def private_folder() -> Path:
    """An empty folder of this process (mode 0700, created once, removed at exit if still empty)."""
    if "dir" not in _private or not _private["dir"].is_dir():
        path = Path(tempfile.mkdtemp(prefix="rotorrub-safe-import-"))
        _private["dir"] = path
        empty = path / "empty"
        empty.mkdir(mode=0o700)
        pid = os.getpid()

        def _clean() -> None:  # only in the process that made it (forked workers inherit the hook)
            if os.getpid() == pid:
                for p in (path / LOG_NAME, empty, path):
                    with contextlib.suppress(OSError):
                        p.unlink() if p.is_file() else p.rmdir()

        atexit.register(_clean)
    return _private["dir"]


def last_log() -> str:
    """What the last :func:`safe_import` in this process printed ("" if nothing)."""
    log = _private.get("dir")
    try:
        return (log / LOG_NAME).read_text(errors="replace") if log is not None else ""
    except OSError:
        return ""


@contextlib.contextmanager
def _streams_to(log_path: Path):
    """File descriptors 1 and 2 and ``sys.stdout``/``sys.stderr`` into ``log_path`` for the block."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    with open(log_path, "ab") as log:
        saved = []
        for fd in (1, 2):
            try:
                saved.append((fd, os.dup(fd)))
                os.dup2(log.fileno(), fd)
            except OSError:  # no such descriptor (a daemon): nothing to redirect
                pass
        text = open(log.fileno(), "w", closefd=False, errors="replace")
        try:
            with contextlib.redirect_stdout(text), contextlib.redirect_stderr(text):
                yield
        finally:
            with contextlib.suppress(Exception):
                text.flush()
            for fd, copy in saved:
                os.dup2(copy, fd)
                os.close(copy)


def _unsafe_paths(extra) -> set[str]:
    out = {"", ".", os.getcwd()}
    for p in extra:
        with contextlib.suppress(OSError):
            out.add(str(Path(p).resolve()))
    return out


def safe_import(name: str, folders=()) -> ModuleType:
    """``importlib.import_module(name)`` as the module docstring says; ``folders``: more folders (the model's)
    kept off ``sys.path`` during the import. An ImportError says what the import printed."""
    if name in sys.modules:
        return sys.modules[name]
    base = private_folder()
    empty = base / "empty"
    log_path = base / LOG_NAME
    unsafe = _unsafe_paths(folders)
    old_env = {k: os.environ.get(k) for k in REFPROP_VARIABLES}
    old_path = list(sys.path)
    old_cwd = os.getcwd()
    for key in REFPROP_VARIABLES:
        if not os.environ.get(key):
            os.environ[key] = str(empty)
    sys.path[:] = [p for p in sys.path if p not in unsafe and _resolved(p) not in unsafe]
    try:
        os.chdir(empty)
        with _streams_to(log_path), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # ccp's "REFPROP not configured" and the like: in the log, not stderr
            try:
                return importlib.import_module(name)
            except ImportError:
                raise
            except Exception as exc:  # a package that fails while importing
                raise ImportError(f"importing {name} failed: {type(exc).__name__}: {exc}") from exc
    except ImportError as exc:
        tail = last_log().strip().splitlines()[-3:]
        raise ImportError(str(exc) + (f" (it printed: {' | '.join(tail)})" if tail else "")) from exc
    finally:
        os.chdir(old_cwd)
        sys.path[:] = old_path
        for key, value in old_env.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


def _resolved(p: str) -> str:
    try:
        return str(Path(p).resolve())
    except (OSError, RuntimeError):
        return p


__all__ = ["LOG_NAME", "REFPROP_VARIABLES", "last_log", "private_folder", "safe_import"]
