"""Where the segments of a study run: in this process, on local worker processes, or on Dask.

Every backend has the one interface of :class:`Backend`: ``start`` (start
the workers and warm their Numba kernels, so timings separate start-up),
``submit`` a segment, ``wait`` for some of the submitted ones, take their
``result``, and ``close``. :func:`make_backend` picks one:

* :class:`InlineBackend` — ``workers=0``: everything in the calling process;
* :class:`ProcessBackend` — local processes (``concurrent.futures``), each
  warmed once, exiting when the sweep that started them is gone; inside
  :func:`shared_workers` the sweeps of one process (the reproduction's
  studies) use one set of worker processes instead of starting their own;
* :class:`DaskBackend` — a Dask distributed cluster; :func:`connect_scheduler`
  checks the address and connects (within :data:`CONNECT_TIMEOUT_S`) before
  anything is written.

Every segment is computed with one BLAS thread
(:func:`rotorrub.study.segment.single_threaded_blas`), whatever the backend, so
that no result depends on where it ran.
"""

from __future__ import annotations

import contextlib
import os
import re
import socket
import threading
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor
from concurrent.futures import wait as _wait_futures
from typing import Any

from ..model.parameters import ParameterError
from .plan import Segment
from .segment import SegmentResult, compute_segment, study_analyses, warm_up
from .spec import Study
from .store import _pid_alive

#: seconds to reach a Dask scheduler before giving up
CONNECT_TIMEOUT_S = 8.0

BLAS_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS",
                         "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")


class SweepError(RuntimeError):
    """A task could not be run (a worker died, the cluster went away); finished points are kept."""


class Backend:
    """The interface every backend implements (module docstring); ``slots`` is how many tasks run at once."""

    name = "backend"
    slots = 1

    def start(self) -> None:
        """Start the workers and warm them; raises :class:`SweepError` if one cannot start."""

    def submit(self, segment: Segment):
        """Start computing ``segment``; returns a handle for :meth:`wait` and :meth:`result`."""
        raise NotImplementedError

    def wait(self, handles) -> set:
        """Block until at least one of ``handles`` has finished; return the finished ones."""
        raise NotImplementedError

    def result(self, handle) -> SegmentResult:
        """The :class:`SegmentResult` of a finished handle (raises the task's error)."""
        raise NotImplementedError

    def close(self, cancel: bool = False) -> None:
        """Release the workers; ``cancel``: do not wait for tasks still running."""


# ---------------------------------------------------------------- worker-side state and helpers


_WORKER: dict[str, Any] = {}

_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # glibc mallopt parameters


def tune_allocator() -> bool:
    """Let glibc keep freed memory for reuse (trim above 64 MiB, ``mmap`` only above 32 MiB).

    A run allocates and frees a few arrays of ~0.4 MB. Dask's nannies start
    their workers with ``MALLOC_TRIM_THRESHOLD_=65536``, which also freezes
    glibc's adaptive ``mmap`` threshold, so every such array is a fresh
    ``mmap`` with its pages faulted in: about 25 % slower per point. This
    restores heap reuse in the worker (glibc only; elsewhere a no-op).
    """
    if _WORKER.get("allocator_tuned"):
        return True
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6")
        ok = bool(libc.mallopt(_M_TRIM_THRESHOLD, 64 << 20)) and bool(libc.mallopt(_M_MMAP_THRESHOLD, 32 << 20))
    except (OSError, AttributeError):
        ok = False
    _WORKER["allocator_tuned"] = True
    return ok


def _watch_parent(parent: int, sweep_pid: int) -> None:
    """Exit this worker when the sweep that started it is gone (a SIGKILLed sweep leaves no orphans).

    ``parent`` is this process's parent (the fork server), ``sweep_pid`` the sweep itself.
    """
    while True:
        time.sleep(0.5)
        if os.getppid() != parent or not _pid_alive(sweep_pid):
            os._exit(1)


def _init_worker(sweep_pid: int) -> None:
    tune_allocator()
    threading.Thread(target=_watch_parent, args=(os.getppid(), sweep_pid), daemon=True).start()


def _worker_warm(study: Study) -> float:
    """In a worker: load the kernels and analyses ``study`` needs (once per kind of study and process); seconds taken."""
    model = None if study.model is None else getattr(study.model, "name", type(study.model).__name__)
    key = (model, study.analysis.lyapunov, study.analysis.motion, study.analysis.peaks)
    warmed = _WORKER.setdefault("warmed", set())
    if key in warmed:
        return 0.0
    seconds = warm_up(study)
    warmed.add(key)
    time.sleep(0.05)  # so that the warm-up tasks of start() spread over the workers
    return seconds


def _worker_segment(study: Study, segment: Segment) -> SegmentResult:
    return compute_segment(study, segment, study_analyses(study))


def _dask_segment(study: Study, segment: Segment) -> SegmentResult:
    tune_allocator()
    return compute_segment(study, segment)


def _dask_warm(study: Study) -> float:
    tune_allocator()
    return warm_up(study)


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


# ---------------------------------------------------------------- the backends


class InlineBackend(Backend):
    """Everything in the calling process (``workers=0``): for debugging and tiny studies."""

    name = "inline"

    def __init__(self, study: Study):
        self.study = study
        self.analyses = study_analyses(study)
        self.slots = 1

    def start(self) -> None:
        warm_up(self.study)

    def submit(self, segment: Segment) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(compute_segment(self.study, segment, self.analyses))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller through the future
            fut.set_exception(exc)
        return fut

    def wait(self, handles) -> set:
        return set(handles)

    def result(self, handle) -> SegmentResult:
        return handle.result()


#: modules the fork server imports once, so that every worker it forks starts with them (a caller that
#: starts other processes from the same server, e.g. the reproduction's figure processes, may add to it
#: before the first sweep)
FORKSERVER_PRELOAD = ["rotorrub.study.backends", "rotorrub.solver.simulate"]

_SHARED: dict[int, ProcessPoolExecutor] = {}  # workers -> the pool kept by shared_workers()
_SHARING = [0]  # depth of nested shared_workers() blocks
# sweeps of one process may run in threads (the reproduction's studies): the pool registry and the
# environment that start() sets for new workers are changed under this lock
_START_LOCK = threading.RLock()


@contextlib.contextmanager
def shared_workers(prestart: tuple[int, Study] | None = None):
    """Within this block, local sweeps with the same number of workers share one set of worker processes.

    Each sweep otherwise starts its own processes and loads its kernels in
    them (about 0.7 s on 2 cores); the reproduction runs eight studies in a
    row. ``prestart = (workers, study)`` starts that pool at once and has it
    load what ``study`` needs, without waiting, so that the workers start
    while the caller goes on (imports, its first store). The pool is shut
    down when the outermost block ends, or at once if a sweep had to cancel
    its tasks (a broken pool is never handed on). Results do not depend on it:
    a segment's result depends only on the study and the segment.
    """
    with _START_LOCK:
        _SHARING[0] += 1
        if prestart is not None and prestart[0] > 0 and prestart[0] not in _SHARED:
            _SHARED[prestart[0]] = pool = _new_pool(prestart[0])
            _submit_warm(pool, prestart[1], prestart[0])
    try:
        yield
    finally:
        with _START_LOCK:
            _SHARING[0] -= 1
            pools = list(_SHARED.values()) if not _SHARING[0] else []
            if not _SHARING[0]:
                _SHARED.clear()
        for pool in pools:
            pool.shutdown(wait=True)


def shared_pool(workers: int) -> ProcessPoolExecutor | None:
    """Inside a :func:`shared_workers` block, its pool of ``workers`` processes (started now if there is none); else ``None``.

    For other work of the same process that runs on local workers (the basin maps of
    :mod:`rotorrub.transients.execute`): its tasks then go to the processes the sweeps use.
    """
    with _START_LOCK:
        if not _SHARING[0] or workers < 1:
            return None
        pool = _SHARED.get(workers)
        if pool is None:
            _SHARED[workers] = pool = _new_pool(workers)
        return pool


def drop_shared_pool(pool: ProcessPoolExecutor) -> None:
    """Take ``pool`` out of the :func:`shared_workers` registry and shut it down, its pending tasks cancelled."""
    with _START_LOCK:
        for workers, kept in list(_SHARED.items()):
            if kept is pool:
                del _SHARED[workers]
    pool.shutdown(wait=False, cancel_futures=True)


class ProcessBackend(Backend):
    """Local worker processes (``concurrent.futures``), warmed by :meth:`start`; the study goes with each segment."""

    name = "processes"

    def __init__(self, study: Study, workers: int):
        self.study = study
        self.slots = workers
        self.families = ["trajectory"] + (["lyapunov"] if study_analyses(study).lyapunov else [])
        with _START_LOCK:
            self.shared = bool(_SHARING[0])
            self.pool = _SHARED.get(workers) if self.shared else None
            if self.pool is None:
                self.pool = _new_pool(workers)
                if self.shared:
                    _SHARED[workers] = self.pool

    def start(self) -> None:
        """Start every worker now (and wait for their warm-up).

        The study's kernels are loaded here first, or compiled and written to
        the cache (:func:`rotorrub.solver.warmup.prepare`): the cache is written
        once, by this process, and the workers only read it.
        The workers (and the fork server) inherit one-thread BLAS settings
        (:data:`BLAS_THREAD_VARIABLES`); the environment of this process is restored.
        """
        from ..solver.warmup import prepare

        if "lyapunov" in self.families:
            from ..analysis import lyapunov as _declares_its_family  # noqa: F401 - registers "lyapunov" on import
        with _START_LOCK:
            prepare(self.families)
            futs = _submit_warm(self.pool, self.study, self.slots)
        try:
            for f in futs:
                f.result()
        except Exception as exc:
            self._drop_shared()
            raise SweepError(f"a worker process failed to start ({type(exc).__name__}: {exc})") from exc

    def submit(self, segment: Segment) -> Future:
        return self.pool.submit(_worker_segment, self.study, segment)

    def wait(self, handles) -> set:
        return _wait_futures(list(handles), return_when=FIRST_COMPLETED).done

    def result(self, handle) -> SegmentResult:
        return handle.result()

    def close(self, cancel: bool = False) -> None:
        if self.shared and not cancel:
            return  # kept for the next sweep of the shared_workers() block
        self._drop_shared()
        if cancel:
            workers = list((getattr(self.pool, "_processes", None) or {}).values())
            self.pool.shutdown(wait=False, cancel_futures=True)
            for p in workers:
                with contextlib.suppress(Exception):
                    p.terminate()
        else:
            self.pool.shutdown(wait=True)

    def _drop_shared(self) -> None:
        with _START_LOCK:
            if self.shared and _SHARED.get(self.slots) is self.pool:
                del _SHARED[self.slots]


def _submit_warm(pool: ProcessPoolExecutor, study: Study, slots: int) -> list[Future]:
    """``slots`` warm-up tasks for ``study``, submitted with one-thread BLAS settings for any worker they start.

    The workers (and the fork server) inherit the environment at their start;
    this process's own is restored at once.
    """
    saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARIABLES}
    os.environ.update({k: "1" for k in BLAS_THREAD_VARIABLES})
    try:
        return [pool.submit(_worker_warm, study) for _ in range(slots)]
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _new_pool(workers: int) -> ProcessPoolExecutor:
    import multiprocessing as mp

    method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
    ctx = mp.get_context(method)
    if method == "forkserver":
        ctx.set_forkserver_preload(FORKSERVER_PRELOAD)
    return ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker,
                               initargs=(os.getpid(),))


_ADDRESS = re.compile(r"(?:(?P<scheme>tcp|tls|inproc|ucx|ws|wss)://)?(?P<host>[A-Za-z0-9._\-]+|\[[0-9A-Fa-f:.]+\])"
                      r"(?::(?P<port>[0-9]{1,5}))?/?")


def check_scheduler_address(address: str) -> str:
    """``address`` if it reads as a Dask scheduler address (``[tcp://]host[:port]``), else ParameterError."""
    if isinstance(address, str) and re.fullmatch(r"inproc://\S+", address.strip()):
        return address.strip()
    m = _ADDRESS.fullmatch(address.strip()) if isinstance(address, str) else None
    if m is None or (m["port"] is not None and not 0 < int(m["port"]) < 65536):
        raise ParameterError("scheduler", f"got {address!r}; allowed: a Dask scheduler address such as "
                                          "tcp://host:8786 (scheme tcp, tls, ws, wss, ucx or inproc; port 1-65535)")
    return address.strip()


def _reachable(address: str, timeout: float) -> None:
    """Open and close a TCP connection to a ``[tcp|tls://]host[:port]`` address (a refusal fails at once)."""
    m = _ADDRESS.fullmatch(address)
    if m is None or (m["scheme"] or "tcp") not in ("tcp", "tls"):
        return
    host = m["host"].strip("[]")
    with socket.create_connection((host, int(m["port"] or 8786)), timeout=timeout):
        pass


#: the loggers whose records about a lost scheduler (reconnect attempts, closed streams, tracebacks) rotorrub
#: replaces by its own one line (:class:`SweepError`)
DASK_LOGGERS = ("distributed", "tornado.application", "tornado.general", "asyncio")


def quiet_dask_logs() -> None:
    """Keep Dask's own error records (and their tracebacks) off stderr; once a client is made, for the process.

    A scheduler that dies makes the client log each reconnect attempt, each
    closed stream and finally the failure, with tracebacks, from its event
    loop and again when the client is collected. :class:`DaskBackend` turns
    the loss into one :class:`SweepError` line instead; records above
    ``CRITICAL`` only still pass.
    """
    import logging

    names = set(DASK_LOGGERS) | {n for n in list(logging.Logger.manager.loggerDict)
                                 if n.split(".")[0] in {d.split(".")[0] for d in DASK_LOGGERS}}
    for name in names:  # Dask configures levels per logger (distributed.client, ...): each one is set
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def scheduler_lost(exc: BaseException, client=None) -> bool:
    """Whether ``exc`` (a task's error) means the connection to the scheduler is gone, not the task's own fault."""
    import asyncio

    names = {type(e).__name__ for e in _chain(exc)}
    if names & {"CommClosedError", "StreamClosedError", "ConnectionRefusedError", "ConnectionResetError",
                "CancelledError", "FutureCancelledError"}:
        return True
    if isinstance(exc, (asyncio.CancelledError, ConnectionError)) or "scheduler-connection-lost" in str(exc):
        return True
    status = str(getattr(client, "status", "running"))
    return status not in ("running", "newly-created")


def _chain(exc: BaseException):
    seen = set()
    while exc is not None and id(exc) not in seen:
        seen.add(id(exc))
        yield exc
        exc = exc.__cause__ or exc.__context__


def connect_scheduler(address: str, timeout: float = CONNECT_TIMEOUT_S):
    """A :class:`distributed.Client` of the scheduler at ``address``, or ParameterError within ``timeout`` s.

    The address is checked first (:func:`check_scheduler_address`), then a
    plain TCP connection is tried (a refused or unroutable address fails
    here), then the client connects with ``timeout``.
    """
    address = check_scheduler_address(address)
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover - optional dependency
        raise ParameterError("scheduler", "needs dask[distributed] (pip install 'dask[distributed]')") from None
    import dask

    advice = "allowed: the address of a running Dask scheduler (`dask scheduler` prints it)"
    try:
        _reachable(address, timeout)
    except OSError as exc:
        raise ParameterError("scheduler", f"cannot reach {address!r} within {timeout:g} s "
                                          f"({type(exc).__name__}: {exc}); {advice}") from None
    quiet_dask_logs()
    try:
        with dask.config.set({"distributed.comm.timeouts.connect": f"{timeout}s"}):
            return Client(address, timeout=timeout, set_as_default=False)
    except ValueError as exc:
        raise ParameterError("scheduler", f"got {address!r} ({exc}); allowed: an address such as tcp://host:8786") from None
    except Exception as exc:  # noqa: BLE001 - whatever answered there, it is not a scheduler we can use
        raise ParameterError("scheduler", f"no Dask scheduler answered at {address!r} within {timeout:g} s "
                                          f"({type(exc).__name__}: {exc}); {advice}") from None


class DaskBackend(Backend):
    """A Dask distributed cluster (a connected ``client``); the study is broadcast to the workers once."""

    name = "dask"

    def __init__(self, study: Study, client):
        self.client = client
        info = client.scheduler_info(n_workers=-1) if _accepts_n_workers(client) else client.scheduler_info()
        workers = info.get("workers", {})
        self.slots = max(1, sum(int(w.get("nthreads", 1)) for w in workers.values()))
        self._study = study
        self.study = client.scatter(study, broadcast=True, hash=False)
        from distributed import as_completed

        # results are fetched by the client's event loop as soon as a task ends
        self._completed = as_completed(loop=client.loop, with_results=True, raise_errors=False)
        self._results: dict[Any, Any] = {}

    def start(self) -> None:
        try:
            self.client.run(_dask_warm, self._study)
        except Exception as exc:
            if scheduler_lost(exc, self.client):
                raise self.lost(exc) from None
            raise SweepError(f"a Dask worker failed to warm up ({type(exc).__name__}: {exc})") from exc

    def lost(self, exc: BaseException) -> SweepError:
        """The one-line error of a scheduler that went away (the store keeps every point written so far)."""
        address = getattr(self.client, "scheduler", None)
        address = getattr(address, "address", None) or "the scheduler"
        first = str(exc).strip().splitlines()[0][:120] if str(exc).strip() else ""
        return SweepError(f"lost the Dask scheduler at {address} ({type(exc).__name__}{': ' + first if first else ''}); "
                          "the points finished so far are stored: rerun with --resume (on a running scheduler, "
                          "or with local workers)")

    def submit(self, segment: Segment):
        fut = self.client.submit(_dask_segment, self.study, segment, pure=False)
        self._completed.add(fut)
        return fut

    def wait(self, handles) -> set:
        batch = [next(self._completed)] + list(self._completed.next_batch(block=False))
        for fut, value in batch:
            self._results[fut] = value
        return {fut for fut, _ in batch}

    def result(self, handle) -> SegmentResult:
        value = self._results.pop(handle, None)
        if handle.status == "finished" and isinstance(value, SegmentResult):
            return value
        if handle.status == "cancelled" or scheduler_lost(value if isinstance(value, BaseException) else
                                                          Exception(str(value)), self.client):
            raise self.lost(value if isinstance(value, BaseException) else Exception(str(value)))
        try:
            return handle.result()  # raises the task's error
        except Exception as exc:
            if scheduler_lost(exc, self.client):
                raise self.lost(exc) from None
            raise

    def close(self, cancel: bool = False) -> None:
        """Close the client (within seconds, even when the scheduler is gone), so that nothing is left to collect."""
        with contextlib.suppress(Exception):
            self._completed.clear()
        with contextlib.suppress(Exception):
            self.client.close(timeout=2 if cancel else None)


def _accepts_n_workers(client) -> bool:
    import inspect

    try:
        return "n_workers" in inspect.signature(client.scheduler_info).parameters
    except (TypeError, ValueError):  # pragma: no cover
        return False


def check_workers(workers) -> int | None:
    """``workers`` as an int (``None``: every core), or ParameterError."""
    if workers is None:
        return None
    try:
        n = None if isinstance(workers, bool) else int(workers)
    except (TypeError, ValueError):
        n = None
    if n is None or n < 0:
        raise ParameterError("workers", f"got {workers!r}; allowed: an integer >= 0 (0: in this process)")
    return n


def make_backend(study: Study, workers: int | None = None, client=None) -> Backend:
    """The backend of a sweep: Dask when a connected ``client`` is given, else ``workers`` local processes."""
    if client is not None:
        return DaskBackend(study, client)
    n = default_workers() if workers is None else check_workers(workers)
    if n == 0:
        return InlineBackend(study)
    return ProcessBackend(study, n)


__all__ = ["Backend", "check_scheduler_address", "connect_scheduler", "DaskBackend", "default_workers", "drop_shared_pool",
           "quiet_dask_logs", "scheduler_lost",
           "InlineBackend", "make_backend", "ProcessBackend", "shared_pool", "shared_workers", "SweepError",
           "tune_allocator"]
