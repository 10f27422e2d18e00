"""A compiled-code cache that heals: an entry that cannot be loaded is removed and compiled again, never fatal.

Numba loads a cached function by unpickling its index (``<function>.nbi``)
and the entry's data (``<function>.<n>.nbc``), then parsing the entry's LLVM
bitcode and linking its object code. A truncated or garbled file makes the
unpickling raise (a traceback) or — worse — makes LLVM abort the whole
process ("Invalid abbrev number", "Assertion ... failed": exit 134, no
Python error to catch). This module wraps ``numba.core.caching.Cache.load_overload``
(a private API, like those of :mod:`rotorrub.solver.compat`) so that:

* **before** an index is used for the first time in its present form, a child
  process (``python -m rotorrub.solver.cache_heal``) loads every entry of it
  that this process could load (same Numba version, same source stamp, same
  CPU), exactly as Numba does (``CompileResult._rebuild``). An entry that
  raises, or during which the child dies, is removed from the index (its data
  file deleted); an index that cannot be read is removed with its data files.
  The child then validates what is left. The verdict is recorded beside the
  index (``<function>.nbi.verified``: a digest of the index and its data
  files), so that a later process only compares digests — the files are a few
  hundred kB, hashed in milliseconds — and starts no child. An index this
  process wrote itself from code it compiled (under the cache lock of
  :func:`rotorrub.solver.compat.serialise_cache_writes`) stays verified:
  ordinary runs never start a child; a copied, damaged or foreign cache costs
  one child per index, once.
* a load that still raises in this process is caught, the entry removed and
  the function compiled again;
* each process writes **one** line to stderr the first time it heals
  (``rotorrub: warning: ...``), naming the file and what was wrong.

Recompiled code is the same code: a healed run's results equal an uncached
run's bit for bit (``tests/solver/test_cache_heal.py``).
"""

from __future__ import annotations

import hashlib
import os
import re
import subprocess
import sys

CHILD_ENV = "ROTORRUB_CACHE_CHECK_CHILD"  # set in the checking child: it must not check (nor heal) itself
VERIFIED_SUFFIX = ".verified"
CHECK_LOCK_NAME = ".rotorrub-cache-check.lock"  # held while checking; the write lock only inside it
CHECK_TIMEOUT_S = 300.0

_VERIFIED_HERE: dict[str, str] = {}  # index path -> digest verified (or written) by this process
_WARNED: list[str] = []
_INSTALLED: list = []


def data_files(index_path: str) -> list[str]:
    """The data files (``<base>.<n>.nbc``) beside the index ``<base>.nbi``, sorted."""
    folder, name = os.path.split(index_path)
    base = name[:-len(".nbi")]
    pattern = re.compile(re.escape(base) + r"\.\d+\.nbc\Z")
    try:
        names = os.listdir(folder)
    except OSError:
        return []
    return sorted(os.path.join(folder, n) for n in names if pattern.match(n))


def digest(index_path: str) -> str | None:
    """A digest of the index's bytes and of its data files' names and bytes (``None``: no index)."""
    h = hashlib.blake2b(digest_size=16)
    for path in [index_path] + data_files(index_path):
        try:
            with open(path, "rb") as fh:
                content = fh.read()
        except FileNotFoundError:
            if path == index_path:
                return None
            continue
        h.update(os.path.basename(path).encode() + b"\0" + len(content).to_bytes(8, "little") + content)
    return h.hexdigest()


def _recorded(index_path: str) -> str | None:
    try:
        with open(index_path + VERIFIED_SUFFIX, encoding="ascii") as fh:
            return fh.read().strip()
    except (OSError, UnicodeDecodeError):
        return None


def _record(index_path: str, value: str | None) -> None:
    if value is None:
        return
    _VERIFIED_HERE[index_path] = value
    tmp = f"{index_path}{VERIFIED_SUFFIX}.tmp.{os.getpid()}"
    try:
        with open(tmp, "w", encoding="ascii") as fh:
            fh.write(value)
        os.replace(tmp, index_path + VERIFIED_SUFFIX)
    except OSError:  # a read-only cache: verified again by the next process, still correct
        try:
            os.unlink(tmp)
        except OSError:
            pass


def is_verified(index_path: str) -> bool:
    """Whether the index, as it is now, was verified (by this process or one before); no index: ``True``."""
    now = digest(index_path)
    if now is None:
        return True
    if _VERIFIED_HERE.get(index_path) == now:
        return True
    if _recorded(index_path) == now:
        _VERIFIED_HERE[index_path] = now
        return True
    return False


def warn_once(message: str) -> None:
    """One line on stderr, the first time this process heals the cache."""
    if _WARNED:
        return
    _WARNED.append(message)
    try:
        sys.stderr.write(f"rotorrub: warning: {message}\n")
        sys.stderr.flush()
    except (OSError, ValueError):  # pragma: no cover - stderr closed
        pass


def _remove(path: str) -> None:
    for p in (path, path + VERIFIED_SUFFIX):
        try:
            os.unlink(p)
        except FileNotFoundError:
            pass
        except OSError:  # pragma: no cover - read-only: Numba recompiles in memory (it cannot write either)
            pass


def remove_index(index_path: str) -> None:
    """Delete the index ``index_path`` and every data file beside it."""
    for path in data_files(index_path):
        _remove(path)
    _remove(index_path)
    _VERIFIED_HERE.pop(index_path, None)


def read_index(index_path: str):
    """``(stamp, overloads)`` of an index as Numba reads it (``None``: written by another Numba version).

    Raises whatever unpickling a damaged index raises.
    """
    import pickle

    import numba

    with open(index_path, "rb") as fh:
        version = pickle.load(fh)
        rest = fh.read()
    if version != numba.__version__:
        return None
    return pickle.loads(rest)


def remove_entries(index_path: str, bad_names) -> None:
    """Drop the entries whose data file is in ``bad_names`` from the index, and delete those files."""
    from numba.core.caching import IndexDataCacheFile

    bad = set(bad_names)
    folder, name = os.path.split(index_path)
    try:
        stamp, overloads = read_index(index_path)
    except Exception:  # noqa: BLE001 - an index that cannot be read (or of another version) goes whole
        remove_index(index_path)
        return
    kept = {key: data for key, data in overloads.items() if data not in bad}
    if kept:
        IndexDataCacheFile(folder, name[:-len(".nbi")], stamp)._save_index(kept)
    else:
        _remove(index_path)
    for data in bad:
        _remove(os.path.join(folder, data))


def indexes_beside(index_path: str) -> list[str]:
    """The indexes checked together with ``index_path``: every one in its folder and in the folders beside it.

    With ``NUMBA_CACHE_DIR`` the folders beside it are those of the cache
    root (one per source folder); in the source tree, the ``__pycache__``
    folders of the package's other modules: one child checks the whole cache
    of a family (of every family), not one child per function.
    """
    folder = os.path.dirname(index_path)
    parent = os.path.dirname(folder)
    if os.path.basename(folder) == "__pycache__":
        folders = [os.path.join(os.path.dirname(parent), d, "__pycache__") for d in _listdir(os.path.dirname(parent))]
    else:
        folders = [os.path.join(parent, d) for d in _listdir(parent)]
    found = {index_path}
    for f in folders + [folder]:
        found.update(os.path.join(f, n) for n in _listdir(f) if n.endswith(".nbi"))
    return sorted(found)


def _listdir(folder: str) -> list[str]:
    try:
        return sorted(os.listdir(folder))
    except OSError:
        return []


def _check_in_child(indexes: list[str]) -> dict[str, tuple[str, list[str], str]]:
    """Load every entry of ``indexes`` in one child; per index reached, ``(verdict, bad data names, reason)``.

    ``verdict``: ``"ok"``, ``"entries"`` (``bad`` names the entries to
    remove), ``"index"`` (the index itself cannot be read) or ``"unknown"``
    (the child could not judge, e.g. the field's module cannot be imported
    there). An index the child did not reach (it died before) is absent.
    """
    env = dict(os.environ, **{CHILD_ENV: "1"})
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)
    try:
        done = subprocess.run([sys.executable, "-m", "rotorrub.solver.cache_heal"], input="\n".join(indexes),
                              env=env, capture_output=True, text=True, timeout=CHECK_TIMEOUT_S)
        lines, code, tail = done.stdout.splitlines(), done.returncode, done.stderr.strip().splitlines()[-1:]
    except subprocess.TimeoutExpired as exc:
        out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        lines, code, tail = out.splitlines(), -9, [f"no answer in {CHECK_TIMEOUT_S:.0f} s"]
    except OSError as exc:  # pragma: no cover - cannot start a process: loaded here as Numba would
        return {index: ("unknown", [], str(exc)) for index in indexes}
    verdicts: dict[str, tuple[str, list[str], str]] = {}
    current, bad, tried, reason = None, [], None, ""
    for line in lines:
        word, path, rest = (line.split("\t", 2) + ["", ""])[:3]
        if word == "index":
            current, bad, tried, reason = path, [], None, ""
        elif word == "try":
            tried = rest
        elif word == "ok":
            tried = None
        elif word == "bad":
            name, _, why = rest.partition(" ")
            bad.append(name)
            tried, reason = None, why
        elif word in ("index-bad", "unknown"):
            verdicts[path] = ("index" if word == "index-bad" else "unknown", [], rest)
            current = None
        elif word == "done" and current is not None:
            verdicts[current] = ("entries", bad, reason) if bad else ("ok", [], "")
            current = None
    if code != 0 and current is not None:  # it died inside ``current``
        why = tail[0].strip() if tail else f"exit status {code}"
        why = why[why.find("Assertion"):] if "Assertion" in why else why[-160:]
        why = f"a process loading it died: {why}" if (code < 0 or code > 128) else why
        verdicts[current] = ("entries", bad + [tried], why) if tried else ("index", [], why)
    return verdicts


def ensure_loadable(index_path: str) -> None:
    """Verify the index ``index_path`` (and those beside it, in one child) unless verified; remove what cannot load."""
    if is_verified(index_path):
        return
    from .cache_lock import cache_lock

    with cache_lock(os.path.dirname(index_path), CHECK_LOCK_NAME):  # another process checking it: wait for it
        _verify_beside(index_path)


def _verify_beside(index_path: str) -> None:
    from .cache_lock import cache_lock

    pending = [i for i in indexes_beside(index_path) if not is_verified(i)]
    for _ in range(64):  # a round removes at least one entry, or ends: bounded by the entries
        if not pending:
            return
        before = {i: digest(i) for i in pending}
        verdicts = _check_in_child(pending)
        if not verdicts:  # pragma: no cover - the child died before any index: judged here, raises still caught
            _VERIFIED_HERE.update(before)
            return
        again = []
        for index in pending:
            if index not in verdicts:
                again.append(index)
                continue
            verdict, bad, reason = verdicts[index]
            with cache_lock(os.path.dirname(index)):
                if digest(index) != before[index]:  # written meanwhile: checked again
                    again.append(index)
                    continue
                if verdict == "ok":
                    _record(index, before[index])
                elif verdict == "unknown":  # not judged (e.g. another project's): loaded as Numba would, raises caught
                    _record(index, before[index])
                else:
                    where = os.path.join(os.path.dirname(index), bad[0]) if bad else index
                    warn_once(f"the compiled-code cache file {where} could not be loaded ({reason.strip()[:200]}); "
                              "removed, the kernel is compiled again")
                    if verdict == "index":
                        remove_index(index)
                    else:
                        remove_entries(index, bad)
                        again.append(index)
        pending = [i for i in again if not is_verified(i)]


def healing_load_overload(load):
    """Wrap ``Cache.load_overload``: verify the index first, and turn a raising load into a cache miss."""

    from .cache_lock import cache_lock

    def load_overload(self, sig, target_context):
        cache_file = getattr(self, "_cache_file", None)
        if getattr(self, "_enabled", True) and cache_file is not None:
            try:
                ensure_loadable(cache_file._index_path)
            except OSError:  # pragma: no cover - an unreadable folder: Numba's own load decides
                pass
        try:
            return load(self, sig, target_context)
        except Exception as exc:  # noqa: BLE001 - any failure to load a cache entry is a miss
            if cache_file is None:
                raise
            warn_once(f"the compiled-code cache entry of {self._name} in {cache_file._cache_path} could not be "
                      f"loaded ({type(exc).__name__}: {str(exc)[:160]}); removed, compiled again")
            try:
                with cache_lock(cache_file._cache_path):
                    remove_index(cache_file._index_path)
            except OSError:  # pragma: no cover
                pass
            return None

    load_overload.__wrapped__ = load
    return load_overload


def install() -> bool:
    """Wrap Numba's cache loads once per process (not in the checking child); whether the wrapper is in force."""
    if _INSTALLED:
        return True
    if os.environ.get(CHILD_ENV):
        return False
    from numba.core import caching

    load = getattr(getattr(caching, "Cache", None), "load_overload", None)
    if load is None:  # pragma: no cover - another Numba: loads as Numba makes them (see compat's warning)
        return False
    caching.Cache.load_overload = healing_load_overload(load)
    _INSTALLED.append(load)
    return True


# ---------------------------------------------------------------- the child


def _child(indexes: list[str]) -> int:
    """Load each entry of each index as a process of this machine would; print what happens, line by line.

    Lines (tab-separated): ``index PATH``, then per entry ``try PATH NAME`` and
    ``ok PATH NAME`` or ``bad PATH NAME REASON``, then ``done PATH``; or
    ``index-bad PATH REASON``, ``unknown PATH REASON``. Flushed at once, so
    that the parent knows which entry a dying child was loading.
    """
    import pickle

    from numba.core.compiler import CompileResult
    from numba.core.registry import cpu_target

    context = cpu_target.target_context
    context.refresh()
    magic = context.codegen().magic_tuple()

    def say(*words) -> None:
        print("\t".join(words), flush=True)

    for index in indexes:
        folder = os.path.dirname(index)
        say("index", index)
        try:
            read = read_index(index)
        except FileNotFoundError:
            say("done", index)
            continue
        except Exception as exc:  # noqa: BLE001
            say("index-bad", index, f"{type(exc).__name__}: {str(exc)[:160]}")
            continue
        if read is None:  # another Numba's: never loaded here
            say("done", index)
            continue
        _stamp, overloads = read
        for key, data_name in sorted(overloads.items(), key=lambda kv: str(kv[1])):
            if not (isinstance(key, tuple) and len(key) > 1 and key[1] == magic):
                continue  # another CPU's entry: never loaded here
            say("try", index, data_name)
            try:
                with open(os.path.join(folder, data_name), "rb") as fh:
                    raw = fh.read()
            except FileNotFoundError:
                say("ok", index, data_name)  # Numba takes it for a miss
                continue
            try:
                CompileResult._rebuild(context, *pickle.loads(raw))
            except ImportError as exc:
                say("unknown", index, f"{type(exc).__name__}: {str(exc)[:160]}")
                break
            except Exception as exc:  # noqa: BLE001
                say("bad", index, f"{data_name} {type(exc).__name__}: {str(exc)[:160]}")
                continue
            say("ok", index, data_name)
        else:
            say("done", index)
    return 0


if __name__ == "__main__":
    sys.exit(_child([line for line in sys.stdin.read().splitlines() if line]))


__all__ = ["CHILD_ENV", "VERIFIED_SUFFIX", "digest", "ensure_loadable", "install", "is_verified", "remove_entries",
           "remove_index", "warn_once"]
