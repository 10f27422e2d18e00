"""Where a command writes: checked before any work, failures as one-line messages.

Every command that writes (``run --plot``, ``campbell --plot``, ``plot --out``,
``sweep --out``, ``reproduce --out``) calls one of the two checks below before it
computes anything. Both create the missing parent folders (the same policy for
every command), then prove the target can be written by creating a scratch file
next to it — with the target's own name when it does not exist yet, so a name
too long for the file system is caught too — and writing a little data (a full
disk is caught). A failure is a :class:`~rotorrub.model.parameters.ParameterError`
naming the option and the path: exit code 2, no traceback.

:func:`failed_after_work` is the message for a write that fails after the work
was done (exit code 1), saying what was kept.
"""

from __future__ import annotations

import errno
import itertools
import os
from pathlib import Path

import click

from ..model.parameters import ParameterError

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")
_PROBE_BYTES = 64 * 1024  # enough that a full disk fails the probe, small enough to cost nothing
_COUNTER = itertools.count()


def _probe_name() -> str:
    """A scratch name no other process or call uses (pid + a counter; no uuid: it imports `platform`)."""
    return f".{os.getpid()}-{next(_COUNTER)}.rotorrub-probe"


def _reason(exc: OSError) -> str:
    name = errno.errorcode.get(exc.errno, "") if exc.errno else ""
    text = exc.strerror or str(exc)
    return f"{text} ({name})" if name else text


def _refuse(option: str, path, exc: OSError | str) -> ParameterError:
    why = exc if isinstance(exc, str) else _reason(exc)
    return ParameterError(option, f"cannot write {str(path)!r}: {why}; allowed: a path in a folder you can "
                                  "write to, with room on its disk and a name the file system accepts")


def _probe(path: Path) -> None:
    """Create ``path`` exclusively, write ``_PROBE_BYTES`` and remove it again."""
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    try:
        os.write(fd, b"\0" * _PROBE_BYTES)
    finally:
        os.close(fd)
        os.unlink(path)


def _make_parent(option: str, path: Path) -> None:
    parent = path.parent
    for folder in (parent, *parent.parents):  # the nearest existing ancestor must be a folder
        if folder.exists():
            if not folder.is_dir():
                raise _refuse(option, path, f"{str(folder)!r} is not a folder")
            break
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _refuse(option, path, exc) from None


def writable_file(path: str | os.PathLike, option: str, suffixes: tuple[str, ...] = FIGURE_SUFFIXES) -> Path:
    """Check that the file ``path`` (one of ``suffixes``) can be written; return it as a Path.

    An existing file must be a writable regular file (it is replaced later); a
    new one is created and removed here, so its name, its folder's permissions
    and the free space are all tried.
    """
    target = Path(path)
    if suffixes and target.suffix.lower() not in suffixes:
        raise ParameterError(option, f"got {str(path)!r}; allowed: a file name ending in {', '.join(suffixes)}")
    _make_parent(option, target)
    try:
        if target.exists():
            if not target.is_file():
                raise _refuse(option, target, "it exists and is not a file")
            # the file is replaced later; prove its folder takes a new file of that size
            _probe(target.with_name(_probe_name()))
            if not os.access(target, os.W_OK):
                raise _refuse(option, target, "the existing file is read-only")
        else:
            _probe(target)
    except OSError as exc:
        raise _refuse(option, target, exc) from None
    return target


def writable_folder(path: str | os.PathLike, option: str, *, create: bool) -> Path:
    """Check that the folder ``path`` can hold output; return it as a Path.

    ``create=True``: the folder is created (``reproduce --out``). ``create=False``:
    a missing folder is left missing (a results store that its writer creates),
    and only its parent and its name are tried.
    """
    target = Path(path)
    _make_parent(option, target)
    try:
        if target.exists():
            if not target.is_dir():
                raise _refuse(option, target, "it exists and is not a folder")
            _probe(target / _probe_name())
        elif create:
            target.mkdir()
            _probe(target / _probe_name())
        else:
            target.mkdir()  # its name is accepted and the parent is writable …
            try:
                _probe(target / _probe_name())  # … and there is room
            finally:
                target.rmdir()
    except OSError as exc:
        raise _refuse(option, target, exc) from None
    return target


def failed_after_work(path, exc: OSError, kept: str) -> click.ClickException:
    """A write that failed after the work was done: exit code 1, the path, the reason, and what was kept."""
    return click.ClickException(f"could not write {str(path)!r}: {_reason(exc)}. {kept}")


def printable(text) -> str:
    """``text`` with control characters (a BEL in a study name) shown as escapes, never sent to the terminal."""
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in str(text))


__all__ = ["FIGURE_SUFFIXES", "failed_after_work", "printable", "writable_file", "writable_folder"]
