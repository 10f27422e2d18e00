"""Compiled kernels ahead of use: the kernel families, loading them in this process, compiling them all in parallel.

Numba compiles :func:`rotorrub.solver.driver.integrate` once per field (the
field's branches are built into it, see :mod:`rotorrub.solver.kernels`) and
caches the machine code on disk (``cache=True``; a new process loads it, see
:func:`rotorrub.solver.registry.cacheable`). A *kernel family* is what one
feature needs compiled. Each family has *warm* functions that call its
entry points once on tiny inputs, with the argument types the library
passes, so that they are loaded from the cache, or compiled and written to
it.

**Each room declares its own families** (:func:`register_family`, called
when its module is imported), and a family may have parts in several rooms:
the solver declares ``trajectory`` (the integrator for the rub field) and
``monodromy`` (for its 20-state tangent field) here; :mod:`rotorrub.analysis.spectrum`
and :mod:`rotorrub.transients.early_stop` add their kernels to
``trajectory``; :mod:`rotorrub.analysis.lyapunov` declares ``lyapunov``;
:mod:`rotorrub.continuation.frame` ``rotating`` and ``rotating_tangent``.
:data:`FAMILIES` holds what the rooms imported in this process declared (a
process loads the parts of the rooms it uses); ``rotorrub compile``
(:func:`rotorrub.cli.compile.collect_families`, above every room) imports
them all. This module imports nothing above the solver.

* :func:`load` loads (or compiles) families in this process and says, per
  family, how long it took and what had to be compiled: commands call it
  before their work, so that the time of their work is reported apart from
  the time of loading the kernels (``rotorrub run`` prints both);
* :func:`prepare` is :func:`load` for a parent process about to start
  workers: the cache is then written once, by this process, and the
  workers only read it;
* :func:`compile_families` (``rotorrub compile``, run by ``make setup``)
  fills the cache for every family, one process per family on all cores,
  then checks that every family loads from the cache in a new process
  (:func:`check_families`, ``rotorrub compile --check`` alone).

A cache written by another version of Numba or of rotorrub's sources, or
for another CPU, does not match (Numba keys its entries on its version, the
source files' stamps and the CPU; :func:`~rotorrub.solver.registry.cacheable`
on a hash of the sources): it is compiled again and overwritten, with no
error. A damaged entry (truncated, garbled) is found before it is loaded,
removed and compiled again, with one warning line
(:mod:`rotorrub.solver.cache_heal`). Several processes that write the cache at once are serialised by
:func:`rotorrub.solver.compat.serialise_cache_writes`.

Another model registers its own families with :func:`register_family`; its
warm function calls :func:`integrate_once` with its field (and whatever else
it compiles), e.g. ``register_family("nrotor", "…", "mymodel:warm_kernels")``.
Worker processes get the family itself (its warm functions, by name), not
just its name, so they need not import the rooms that declared it.
"""

from __future__ import annotations

import importlib
import os
import time
from dataclasses import dataclass, field
from typing import Callable

from . import cache_heal
from .compat import is_dispatcher, serialise_cache_writes


@dataclass(frozen=True)
class KernelFamily:
    """What one feature needs compiled: each of ``warms`` (``"module:function"``) calls some of its entry points.

    ``weight``: roughly the seconds of CPU it takes to compile (the longest
    families start first, so that the cores stay busy).
    """

    name: str
    description: str
    warms: tuple[str, ...]
    weight: float = 0.0

    @property
    def warm(self) -> str:
        """The first warm function (the family's own; the others are parts added by other rooms)."""
        return self.warms[0]

    def warm_functions(self) -> list[Callable[[], None]]:
        return [_resolve(spec) for spec in self.warms]

    def to_dict(self) -> dict:
        return {"name": self.name, "description": self.description, "warms": list(self.warms),
                "weight": self.weight}


def _resolve(spec: str) -> Callable[[], None]:
    module, _, func = spec.partition(":")
    return getattr(importlib.import_module(module), func)


@dataclass
class Loaded:
    """How a family came into this process: ``seconds`` of wall (``cpu_s`` of CPU) time, what was compiled.

    ``compiled`` names the functions Numba compiled (cache misses) while
    loading; empty when everything came from the cache.
    """

    family: str
    seconds: float
    cpu_s: float
    compiled: tuple[str, ...] = field(default_factory=tuple)
    pid: int = 0
    already_loaded: bool = False  # loaded by an earlier call in this process: nothing done now
    healed: tuple[str, ...] = ()  # warnings of cache entries that could not be loaded (removed, compiled again)
    folders: tuple[str, ...] = ()  # the cache folders Numba read or wrote for this family

    @property
    def from_cache(self) -> bool:
        return not self.compiled

    def to_dict(self) -> dict:
        return {"family": self.family, "seconds": self.seconds, "cpu_s": self.cpu_s,
                "from_cache": self.from_cache, "compiled": list(self.compiled),
                "already_loaded": self.already_loaded, "healed": list(self.healed), "folders": list(self.folders)}

    @classmethod
    def from_dict(cls, d: dict) -> "Loaded":
        return cls(d["family"], d["seconds"], d["cpu_s"], tuple(d["compiled"]), d.get("pid", 0),
                   d.get("already_loaded", False), tuple(d.get("healed", ())), tuple(d.get("folders", ())))


FAMILIES: dict[str, KernelFamily] = {}


def register_family(name: str, description: str, warm: str, weight: float = 0.0) -> KernelFamily:
    """Declare a kernel family, or add a part to one (``warm``: ``"module:function"``, called with no argument).

    A second call with the same ``name`` adds ``warm`` to the family (a room
    whose kernels a feature of another room also needs, e.g. the spectrum's
    peak refinement in ``trajectory``); an empty ``description`` keeps the
    family's, ``weight`` adds to it. Returns the family.
    """
    old = FAMILIES.get(name)
    if old is None:
        family = KernelFamily(name, description, (warm,), float(weight))
    elif warm in old.warms:
        family = old
    else:
        family = KernelFamily(name, description or old.description, old.warms + (warm,), old.weight + float(weight))
    FAMILIES[name] = family
    return family


def _adopt(family: KernelFamily | dict) -> KernelFamily:
    """In a worker or child: the family as the parent declared it (its parts by name; no room imported here)."""
    if isinstance(family, dict):
        family = KernelFamily(family["name"], family["description"], tuple(family["warms"]), family["weight"])
    FAMILIES[family.name] = family
    return family


register_family("trajectory", "one trajectory of the rub model: run, sweeps, basins, run-ups, branch starts",
                "rotorrub.solver.warmup:_warm_trajectory", weight=15.0)
register_family("monodromy", "the 20-state tangent system: the stroboscopic map of branch --from point",
                "rotorrub.solver.warmup:_warm_monodromy", weight=25.0)


def longest_first(names) -> list[str]:
    """``names`` ordered by their families' weights, the heaviest first (ties: as given)."""
    names = list(names)
    return sorted(names, key=lambda n: (-FAMILIES[n].weight, names.index(n)))


_LOADED: dict[str, Loaded] = {}
_LOADED_PARTS: set[str] = set()  # warm functions already run in this process


def family_names(names=None) -> list[str]:
    """``names`` checked against :data:`FAMILIES` (``None``: all of them), or ParameterError."""
    from ..model.parameters import ParameterError

    if names is None:
        return list(FAMILIES)
    names = [names] if isinstance(names, str) else list(names)
    unknown = [n for n in names if n not in FAMILIES]
    if unknown:
        raise ParameterError("family", f"got {', '.join(map(repr, unknown))}; allowed: {', '.join(FAMILIES)}")
    return names


class _CompileLog:
    """The functions Numba compiles (not loads) while it is installed (Numba's ``numba:compile`` event)."""

    def __init__(self):
        from numba.core import event

        self._event = event
        self.names: list[str] = []

        class Listener(event.Listener):
            def on_start(inner, ev):  # noqa: N805 - the log is the outer self
                dispatcher = (ev.data or {}).get("dispatcher")
                py_func = getattr(dispatcher, "py_func", None)
                if py_func is not None and not py_func.__module__.startswith("numba."):
                    self.names.append(f"{py_func.__module__}.{py_func.__qualname__}")

            def on_end(inner, ev):  # noqa: N805
                pass

        self._listener = Listener()

    def __enter__(self):
        self._event.register("numba:compile", self._listener)
        return self

    def __exit__(self, *exc):
        self._event.unregister("numba:compile", self._listener)


def load(names=None) -> dict[str, Loaded]:
    """Load (or compile) the kernel families ``names`` (default: all) in this process; once per process.

    Returns each family's :class:`Loaded` for this call: a family an earlier
    call loaded costs nothing now (``already_loaded``, 0 s; its first record
    is :data:`_LOADED`).
    """
    serialise_cache_writes()
    done = {}
    for name in family_names(names):
        pending = [spec for spec in FAMILIES[name].warms if spec not in _LOADED_PARTS]
        if not pending:
            done[name] = Loaded(name, 0.0, 0.0, (), os.getpid(), already_loaded=True)
            continue
        t0, c0 = time.perf_counter(), time.process_time()
        healed_before = len(cache_heal._WARNED)
        with _CompileLog() as log:
            for spec in pending:  # parts a room imported since an earlier load declared are loaded now
                _resolve(spec)()
                _LOADED_PARTS.add(spec)
        _LOADED[name] = done[name] = Loaded(name, time.perf_counter() - t0, time.process_time() - c0,
                                            tuple(dict.fromkeys(log.names)), os.getpid(),
                                            healed=tuple(cache_heal._WARNED[healed_before:]),
                                            folders=tuple(cache_folders()))
    return done


def prepare(names=None) -> float:
    """Before starting worker processes: load (or compile, and so write to the cache) ``names`` here; seconds taken."""
    t0 = time.perf_counter()
    load(names)
    return time.perf_counter() - t0


def _load_one(family: KernelFamily | dict) -> Loaded:
    """In a worker of :func:`compile_families`: load or compile one family, as the parent declared it."""
    family = _adopt(family)
    return load([family.name])[family.name]


def compile_families(names=None, jobs: int | None = None, on_done: Callable[[Loaded], None] | None = None,
                     check: bool = True) -> dict:
    """Fill the compiled-code cache for ``names`` (default: all families), one process per family on ``jobs`` cores.

    ``on_done(loaded)`` is called as each family finishes. With ``check``,
    every family is then loaded in a new process of its own
    (:func:`check_families`), as a run would load it: anything that still
    had to be compiled there, or healed, is reported (``"checked"``), and a
    family whose check process fails or dies is in ``"failed"``. A family whose compilation fails is reported in
    ``"failed"`` (name: error) and the others go on. Returns ``{"families":
    [Loaded...], "checked": {name: Loaded}, "failed": {name: str}, "jobs": n,
    "seconds": wall}``.
    """
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    order = longest_first(family_names(names))
    jobs = max(1, min(jobs or available_cores(), len(order)))
    t0 = time.perf_counter()
    results: list[Loaded] = []
    failed: dict[str, str] = {}

    def finished(name, get) -> None:
        try:
            results.append(get())
        except Exception as exc:  # noqa: BLE001 - reported per family; the others go on
            failed[name] = f"{type(exc).__name__}: {exc}"
            return
        if on_done:
            on_done(results[-1])

    if jobs == 1:
        for name in order:
            finished(name, lambda n=name: load([n])[n])
    else:
        method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        with ProcessPoolExecutor(max_workers=jobs, mp_context=mp.get_context(method), max_tasks_per_child=1) as pool:
            futures = {pool.submit(_load_one, FAMILIES[name]): name for name in order}
            for fut in as_completed(futures):
                finished(futures[fut], fut.result)
    checked, check_failed = check_families([n for n in order if n not in failed], jobs=jobs) if check else ({}, {})
    failed.update(check_failed)
    results.sort(key=lambda r: order.index(r.family))
    return {"families": results, "checked": checked, "failed": failed, "jobs": jobs,
            "seconds": time.perf_counter() - t0}


def check_families(names=None, jobs: int | None = None) -> tuple[dict[str, Loaded], dict[str, str]]:
    """Load each family in a new process of its own, as a run would: ``({name: Loaded}, {name: error})``.

    The child runs :func:`_main` with ``NAME``: what it had to
    compile, the cache entries it healed (:mod:`rotorrub.solver.cache_heal`)
    and the folders it used are in its :class:`Loaded`; a child that fails
    or dies is reported as an error, and this process is unharmed.
    """
    from concurrent.futures import ThreadPoolExecutor

    names = family_names(names)
    jobs = max(1, min(jobs or available_cores(), len(names) or 1))
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        answers = dict(zip(names, pool.map(_load_in_child, names)))
    loaded = {n: a for n, a in answers.items() if isinstance(a, Loaded)}
    return loaded, {n: a for n, a in answers.items() if not isinstance(a, Loaded)}


def _load_in_child(name: str):
    import json
    import subprocess
    import sys

    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    code = "import sys; from rotorrub.solver.warmup import _main; sys.exit(_main(sys.argv[1:]))"
    done = subprocess.run([sys.executable, "-c", code, json.dumps(FAMILIES[name].to_dict())], capture_output=True,
                          text=True, env=env, stdin=subprocess.DEVNULL)
    last = done.stdout.strip().splitlines()[-1:] or [""]
    if done.returncode == 0 and last[0].startswith("{"):
        return Loaded.from_dict(json.loads(last[0]))
    tail = (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1]
    died = done.returncode < 0 or done.returncode > 128
    return f"{'a process loading it died' if died else 'loading it failed'} (exit status {done.returncode}): {tail[-200:]}"


def cache_folders() -> list[str]:
    """The cache folders of the compiled functions rotorrub has loaded in this process (absolute, sorted)."""
    import sys

    found = set()
    for name, module in list(sys.modules.items()):
        if not name.startswith("rotorrub") or module is None:
            continue
        for value in list(vars(module).values()):
            path = getattr(getattr(value, "_cache", None), "cache_path", None) if is_dispatcher(value) else None
            if path and value.signatures:
                found.add(os.path.abspath(path))
    return sorted(found)


def available_cores() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def cache_location(folders=None) -> str:
    """Where Numba actually keeps the kernels' compiled code: the root of their cache folders.

    ``folders`` (default: :func:`cache_folders`, else the folder of
    :func:`~rotorrub.solver.driver.integrate`'s cache, which Numba's locator
    picks: ``NUMBA_CACHE_DIR`` if it can be written, else ``__pycache__``
    beside the sources if writable, else the user's cache). A folder under
    ``NUMBA_CACHE_DIR`` stands for that directory (absolute); ``__pycache__``
    folders for ``<package>/*/__pycache__``.
    """
    from numba.core import config

    folders = sorted(set(folders or ())) or cache_folders()
    if not folders:
        from .driver import integrate

        path = getattr(getattr(integrate, "_cache", None), "cache_path", None)
        if not path:
            return "none (Numba's cache is off)"
        folders = [os.path.abspath(path)]
    user_dir = os.path.abspath(config.CACHE_DIR) if config.CACHE_DIR else None
    roots = set()
    for folder in folders:
        if user_dir and os.path.commonpath([user_dir, folder]) == user_dir:
            roots.add(user_dir)
        elif os.path.basename(folder) == "__pycache__":
            roots.add(os.path.join(os.path.dirname(os.path.dirname(folder)), "*", "__pycache__"))
        else:
            roots.add(os.path.dirname(folder))
    return ", ".join(sorted(roots))


# ---------------------------------------------------------------- the solver's own families' entry points


def tiny_record():
    """The rub model's parameter record for warm calls that land on their only sample at once (nothing computed)."""
    from ..model.parameters import RotorParameters

    return RotorParameters(speed=2.0).pack()


def integrate_once(rhs, n_states: int, p=None) -> None:
    """Load (or compile) :func:`~rotorrub.solver.driver.integrate` for the field ``rhs`` of ``n_states`` states.

    With the argument types the library passes (``p``: the field's parameter
    record, default the rub model's); nothing is integrated (the only sample
    is the start). A model's own family calls this from its warm function.
    """
    import numpy as np

    from .driver import integrate

    p = tiny_record() if p is None else np.ascontiguousarray(p, dtype=np.float64)
    n = int(n_states)
    out = np.zeros((1, n))
    stats = np.zeros(3, dtype=np.int64)
    integrate(rhs, 0.0, np.zeros(n), np.zeros(1), p, 1e-8, 1e-10, 0.0, 10, out, stats)


def _warm_trajectory():
    from ..model.field import rub_rhs

    integrate_once(rub_rhs, 4)


def _warm_monodromy():
    from ..model.field import rub_tangent_rhs

    integrate_once(rub_tangent_rhs, 20)


def _main(argv) -> int:
    """In the child of :func:`check_families`: load the families here, print one JSON :class:`Loaded` a line."""
    import json

    for declared in argv:
        family = _adopt(json.loads(declared))
        print(json.dumps(load([family.name])[family.name].to_dict()), flush=True)
    return 0


__all__ = ["FAMILIES", "KernelFamily", "Loaded", "available_cores", "cache_folders", "cache_location",
           "check_families", "compile_families", "family_names", "integrate_once", "load", "longest_first", "prepare",
           "register_family", "tiny_record"]
