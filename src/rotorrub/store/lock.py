"""One writer per results store: an ``flock`` on the store directory itself, and a note naming its holder.

See :class:`WriterLock` and docs/study-format.md ("Crash safety and resume").
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import time
from pathlib import Path

from .errors import StoreLockedError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None

LOCK_NAME = "rotorrub.lock"



class WriterLock:
    """An exclusive, crash-released lock on the store directory itself, and a note naming its holder.

    The lock is an ``flock`` on a file descriptor of the directory ``DIR``
    (``os.open(DIR, O_RDONLY)``): it cannot be side-stepped by removing a
    file, as a lock on a file inside the store could (remove the file, and a
    second writer would lock a new one). ``DIR/rotorrub.lock`` only tells who
    holds the lock (PID, host, start time); it is not the lock. The kernel
    releases the lock when the holder dies, however it dies. The lock follows
    the directory through a rename (a store is built under a temporary name).
    """

    def __init__(self, directory: Path):
        self.directory = Path(directory)
        self.fd: int | None = None
        self.previous: dict | None = None

    @property
    def path(self) -> Path:
        """The note naming the holder."""
        return self.directory / LOCK_NAME

    def acquire(self) -> "WriterLock":
        fd = os.open(self.directory, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
        try:
            self._lock(fd)
        except BlockingIOError:
            os.close(fd)
            raise StoreLockedError(_locked_message(self.directory, _read_note(self.path))) from None
        except BaseException:
            os.close(fd)
            raise
        self.previous = _read_note(self.path) or None
        record = {"pid": os.getpid(), "host": socket.gethostname(), "started": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
        tmp = self.directory / f".{LOCK_NAME}.{os.getpid()}"
        try:
            tmp.write_text(json.dumps(record))
            os.replace(tmp, self.path)
        except OSError:  # a read-only store can still be locked; the note is informative only
            with contextlib.suppress(OSError):
                tmp.unlink()
        self.fd = fd
        return self

    def _lock(self, fd: int) -> None:
        if fcntl is None:  # pragma: no cover - no flock: a PID check only
            holder = _read_note(self.path)
            if holder and holder.get("host") == socket.gethostname() and _pid_alive(holder.get("pid")):
                raise BlockingIOError
            return
        for attempt in range(5):
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                return
            except BlockingIOError:
                # a reader (read_lock) holds a shared lock for an instant: look again before refusing
                if attempt == 4 or read_lock(self.directory, _probe=False) is not None:
                    raise
                time.sleep(0.02)
            except OSError:  # a file system without flock: fall back to the PID
                holder = _read_note(self.path)
                if holder and holder.get("host") == socket.gethostname() and _pid_alive(holder.get("pid")):
                    raise BlockingIOError from None
                return

    def release(self) -> None:
        if self.fd is None:
            return
        with contextlib.suppress(OSError):
            os.unlink(self.path)
        os.close(self.fd)
        self.fd = None

    def __enter__(self):
        return self.acquire()

    def __exit__(self, *exc):
        self.release()


def _read_note(path: Path) -> dict:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return {}
    try:
        return _read_json(fd)
    finally:
        os.close(fd)


def _read_json(fd: int) -> dict:
    try:
        raw = os.pread(fd, 4096, 0)
        return json.loads(raw.decode()) if raw.strip() else {}
    except (OSError, ValueError):
        return {}


def _pid_alive(pid) -> bool:
    try:
        os.kill(int(pid), 0)
    except (TypeError, ValueError, ProcessLookupError):
        return False
    except PermissionError:
        return True
    return True


def _locked_message(path: Path, holder: dict) -> str:
    if holder:
        who = f"process {holder.get('pid', '?')} on {holder.get('host', '?')} (since {holder.get('started', '?')})"
    else:
        who = f"another process (its note {LOCK_NAME} was removed; `fuser -v {path}` shows it)"
    return (f"{path} is being written by {who}; a second writer is refused. "
            "Wait for it to finish, or stop it and continue with --resume.")


def read_lock(path: str | Path, _probe: bool = True) -> dict | None:
    """The holder of a store's writer lock (its note, ``{}`` if none), or ``None`` when no live process holds it."""
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    except OSError:
        return None
    try:
        holder = _read_note(path / LOCK_NAME)
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
            except BlockingIOError:
                if not _probe:
                    # someone holds it; exclusive or shared (another reader) cannot be told apart:
                    # a writer leaves its note, a reader does not
                    return holder if holder and _pid_alive(holder.get("pid")) else None
                return holder or {}
            except OSError:
                pass
            else:
                fcntl.flock(fd, fcntl.LOCK_UN)
                return None
        return holder if holder and _pid_alive(holder.get("pid")) else None
    finally:
        os.close(fd)


__all__ = ["LOCK_NAME", "WriterLock", "read_lock"]
