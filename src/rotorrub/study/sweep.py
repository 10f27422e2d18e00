"""Running a study: tasks over the grid, on local processes or a Dask cluster, into the store.

:func:`run_study` is the one entry point. It

1. opens (or, with ``resume``, reopens) the study's Zarr store (:mod:`rotorrub.study.store`);
2. plans the work still to do as **segments**: runs of consecutive grid points
   along the task axis (:attr:`~rotorrub.study.spec.Study.line_dim`), one stored
   chunk each (``batch`` points). With a continuation strategy the segments of
   one line form a **chain**, computed in order, each starting from the state
   its predecessor ended in; independent points (``rest``, ``multi-start``)
   have no order;
3. runs the segments on a backend: local worker processes (the default;
   Numba's cache is warmed once per worker) or a Dask distributed cluster
   (``scheduler=ADDRESS``), keeping at most two tasks per worker in flight;
4. writes each segment's results as it arrives, data before the ``done``
   mask, so memory is bounded by the task size and a killed run resumes
   where it stopped.

**Determinism.** A point's result depends only on the study and, for a
continuation, on the state it starts from, which is the final state (stored
bit for bit) of the last successful point before it in its chain. Neither the
backend, nor the number of workers, nor the order in which tasks finish, nor
an interruption and ``resume`` changes a single bit of the stored data
(provided every worker runs the same build on the same kind of CPU: Numba
compiles for the host).
"""

from __future__ import annotations

import contextlib
import math
import os
import threading
import time
from collections import deque
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor
from concurrent.futures import wait as _wait_futures
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from ..model.parameters import ParameterError
from .store import (
    STATUS_FAILED,
    STATUS_OK,
    ResultStore,
    StoreError,
    open_results,
    variables,
)
from .spec import Study, load_study

MOTION_CODES = {"no_contact": 1, "bouncing": 2, "full_rub_forward": 3, "full_rub_backward": 4}


class SweepError(RuntimeError):
    """A task could not be run (a worker died, the cluster went away); finished points are kept."""


# ---------------------------------------------------------------- segments


@dataclass(frozen=True)
class Segment:
    """Consecutive grid points ``start … stop−1`` along the task axis of one grid line.

    ``line`` is the grid index of the line (its entry on the task axis is
    ignored). ``direction`` is the order the points are computed in: ``+1``
    ascending index, ``−1`` descending (continuation chains), ``0`` for
    independent points (computed ascending). ``x0`` is the state the first
    point of a chain segment starts from.
    """

    line: tuple[int, ...]
    axis: int | None
    start: int
    stop: int
    direction: int = 0
    x0: tuple[float, ...] | None = None
    chain: int | None = None

    @property
    def size(self) -> int:
        return self.stop - self.start

    def positions(self) -> range:
        """Positions along the task axis in computing order."""
        if self.direction < 0:
            return range(self.stop - 1, self.start - 1, -1)
        return range(self.start, self.stop)

    def index(self, position: int) -> tuple[int, ...]:
        if self.axis is None:
            return ()
        idx = list(self.line)
        idx[self.axis] = position
        return tuple(idx)

    @property
    def slab(self) -> tuple:
        if self.axis is None:
            return ()
        s: list[Any] = list(self.line)
        s[self.axis] = slice(self.start, self.stop)
        return tuple(s)


def _lines(study: Study) -> Iterable[tuple[int, ...]]:
    """Grid indices of every line along the task axis (task-axis entry 0)."""
    shape = list(study.shape)
    ld = study.line_dim
    shape[ld] = 1
    for idx in np.ndindex(*shape):
        yield tuple(int(i) for i in idx)


def _chunk_ranges(length: int, batch: int) -> list[tuple[int, int]]:
    return [(a, min(a + batch, length)) for a in range(0, length, batch)]


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """Maximal runs ``[a, b)`` of True in a 1-D mask."""
    out = []
    i, n = 0, mask.shape[0]
    while i < n:
        if mask[i]:
            j = i
            while j < n and mask[j]:
                j += 1
            out.append((i, j))
            i = j
        else:
            i += 1
    return out


def chain_direction(study: Study) -> int:
    """Order along the task axis of a continuation: ``+1`` ascending index, ``−1`` descending."""
    axis = study.grid[study.line_dim]
    return study.initial.continuation * (axis.monotonic or 1)


def plan(study: Study, done: np.ndarray, store: ResultStore | None = None) -> tuple[list[Segment], list[list[Segment]]]:
    """The segments still to compute: ``(independent, chains)``.

    ``done`` is the stored mask. A chain resumes at each run of pending
    points from the final state of the last successful point before it (read
    from ``store``), or from ``x0`` when there is none.
    """
    x0 = tuple(study.initial.x0)
    if study.line_dim is None:
        return ([] if bool(done) else [Segment((), None, 0, 1, 0)]), []
    ld, batch = study.line_dim, study.batch
    length = study.shape[ld]
    independent: list[Segment] = []
    chains: list[list[Segment]] = []
    if not study.initial.continuation:
        for line in _lines(study):
            mask = done[_line_slab(line, ld)]
            for a, b in _chunk_ranges(length, batch):
                for r0, r1 in _runs(~mask[a:b]):
                    independent.append(Segment(line, ld, a + r0, a + r1, 0))
        return independent, chains
    d = chain_direction(study)
    for line in _lines(study):
        mask = done[_line_slab(line, ld)]
        order = list(range(length)) if d > 0 else list(range(length - 1, -1, -1))
        # every run of pending points (in computing order) is a chain of its own, started from the
        # stored final state of the last successful point before it: a killed run has one such run
        # per line, a repaired store (rotorrub.study.integrity) may have several; done points are kept
        for k0, k1 in _runs(np.array([not mask[pos] for pos in order], dtype=bool)):
            carry = x0
            if k0 > 0 and store is not None:
                carry = _resume_carry(study, store, line, order[:k0], x0)
            lo, hi = min(order[k0], order[k1 - 1]), max(order[k0], order[k1 - 1]) + 1
            segments = [(max(a, lo), min(b, hi)) for a, b in _chunk_ranges(length, batch) if a < hi and b > lo]
            if d < 0:
                segments.reverse()
            chain = [Segment(line, ld, a, b, d, None, len(chains)) for a, b in segments]
            chain[0] = replace(chain[0], x0=carry)
            chains.append(chain)
    return independent, chains


def guided_size(remaining: int, slots: int, largest: int) -> int:
    """Points in the next independent task: ``⌈remaining / (2·slots)⌉`` within ``[1, largest]``.

    Guided self-scheduling: full chunks while there is plenty of work, smaller
    and smaller tasks as it runs out, so that the workers finish together. Task
    sizes never change a result (independent points); tasks smaller than a
    chunk are written into it by the one writer, chunk by chunk.
    """
    return max(1, min(largest, -(-remaining // (2 * max(1, slots)))))


def _line_slab(line: tuple[int, ...], ld: int) -> tuple:
    s: list[Any] = list(line)
    s[ld] = slice(None)
    return tuple(s)


def _resume_carry(study: Study, store: ResultStore, line, positions: list[int], x0) -> tuple:
    """Final state of the last successful point among ``positions`` (computing order), else ``x0``."""
    slab = _line_slab(line, study.line_dim)
    status = store.read("status", slab)
    final = store.read("final_state", slab)
    for pos in reversed(positions):
        if status[pos] == STATUS_OK:
            return tuple(float(v) for v in final[pos])
    return x0


# ---------------------------------------------------------------- one point


def _analysis_functions(study: Study) -> dict[str, Any]:
    """The analysis callables a study needs (imported once per worker)."""
    funcs: dict[str, Any] = {}
    a = study.analysis
    try:
        if a.motion:
            from ..analysis.pipeline import analyse

            funcs["analyse"] = analyse
        if a.spectrum:
            from ..analysis.spectrum import full_spectrum

            funcs["full_spectrum"] = full_spectrum
        if a.lyapunov:
            from ..analysis.lyapunov import lyapunov_spectrum

            funcs["lyapunov_spectrum"] = lyapunov_spectrum
    except ImportError as exc:  # pragma: no cover - depends on the installation
        key = "lyapunov" if "lyapunov" in str(exc) else ("spectrum" if "spectrum" in str(exc) else "motion")
        raise ParameterError(f"analysis.{key}", f"needs a module this installation lacks ({exc}); allowed: false") from None
    return funcs


def check_analyses(study: Study) -> None:
    """Fail early (in the calling process) when an analysis the study asks for is not available."""
    _analysis_functions(study)


def resample_spectrum(frequency: np.ndarray, amplitude: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """A spectrum on the common axis ``grid`` (equally spaced), keeping its peaks.

    Each grid bin ``[f − Δ/2, f + Δ/2)`` takes the largest native amplitude
    inside it; a grid bin with no native bin inside (the native bins
    ``2π/(keep·T) = Ω/keep`` are coarser there) takes the linear interpolation
    at ``f``; outside the native range (beyond the Nyquist frequency) ``NaN``.
    """
    frequency = np.asarray(frequency, dtype=np.float64)
    amplitude = np.asarray(amplitude, dtype=np.float64)
    out = np.interp(grid, frequency, amplitude, left=np.nan, right=np.nan)
    if grid.size > 1:
        step = grid[1] - grid[0]
        edges = np.concatenate([grid - 0.5 * step, [grid[-1] + 0.5 * step]])
        cell = np.searchsorted(edges, frequency, side="right") - 1
        inside = (cell >= 0) & (cell < grid.size)
        best = np.full(grid.size, -np.inf)
        np.maximum.at(best, cell[inside], amplitude[inside])
        has = np.isfinite(best)
        out[has] = best[has]
    return out.astype(np.float32)


def _empty_start(study: Study) -> dict[str, Any]:
    keep = study.settings.keep
    a = study.analysis
    r: dict[str, Any] = {
        "poincare": np.full((keep, 4), np.nan),
        "r_max": np.nan,
        "r_min": np.nan,
        "contact_fraction": np.nan,
        "initial_state": np.full(4, np.nan),
        "final_state": np.full(4, np.nan),
        "steps": 0,
        "rejected": 0,
        "status": STATUS_FAILED,
        "reason": "",
    }
    if a.motion:
        r.update(motion=0, periodicity="", whirl_speed=np.nan)
        if a.peaks:
            r.update(peak_frequency=np.full(a.peaks, np.nan), peak_amplitude=np.full(a.peaks, np.nan))
    if a.spectrum:
        r["spectrum"] = np.full(len(a.frequency), np.nan, dtype=np.float32)
    if a.lyapunov:
        r.update(lyapunov=np.full(4, np.nan), lyapunov_error=np.full(4, np.nan),
                 lyapunov_divergence=np.nan, lyapunov_status="")
    return r


def run_start(study: Study, params, x0, funcs: dict[str, Any]) -> dict[str, Any]:
    """One run from ``x0`` and its analyses: the per-start values of :func:`rotorrub.study.store.variables`."""
    from ..solver.simulate import run_point

    out = _empty_start(study)
    out["initial_state"] = np.asarray(x0, dtype=np.float64)
    a = study.analysis
    try:
        res = run_point(params, study.settings, x0)
    except Exception as exc:  # a point that cannot be run is recorded, the study goes on
        out["reason"] = f"{type(exc).__name__}: {exc}"
        return out
    out["steps"], out["rejected"] = res.steps, res.rejected
    if not res.ok:
        out["reason"] = res.status[len("failed: "):] if res.status.startswith("failed: ") else res.status
        return out
    out.update(
        poincare=np.array(res.poincare, dtype=np.float64),
        r_max=res.r_max,
        r_min=res.r_min,
        contact_fraction=res.contact_fraction,
        final_state=res.final_state,
        status=STATUS_OK,
    )
    stage = "analysis"
    try:
        lyap = None
        if a.lyapunov:
            stage = "lyapunov"
            lyap = funcs["lyapunov_spectrum"](params, study.settings, x0=x0)
            out["lyapunov_status"] = str(lyap.status)
            if lyap.status == "ok":
                out["lyapunov"] = np.asarray(lyap.exponents, dtype=np.float64)
                out["lyapunov_error"] = np.broadcast_to(np.asarray(lyap.error, dtype=np.float64), (4,)).copy()
                out["lyapunov_divergence"] = float(lyap.divergence_mean)
        if a.motion:
            stage = "analysis"
            info = funcs["analyse"](res, lyap, n_peaks=max(1, a.peaks))
            out["motion"] = MOTION_CODES.get(info.get("motion"), 0)
            out["periodicity"] = info.get("periodicity") or ""
            ws = info.get("whirl_speed")
            out["whirl_speed"] = np.nan if ws is None else float(ws)
            if a.peaks:
                peaks = info.get("peaks") or []
                for k, p in enumerate(peaks[: a.peaks]):
                    out["peak_frequency"][k] = p["frequency"]
                    out["peak_amplitude"][k] = p["amplitude"]
        if a.spectrum:
            stage = "spectrum"
            spec = funcs["full_spectrum"](res)
            out["spectrum"] = resample_spectrum(spec.frequency, spec.amplitude, a.frequency)
    except Exception as exc:
        out["status"] = STATUS_FAILED
        out["reason"] = f"{stage} failed: {type(exc).__name__}: {exc}"
    return out


def multi_start_states(study: Study, flat_index: int) -> np.ndarray:
    """The ``starts`` initial states of the point ``flat_index`` (seeded by study seed and index).

    Displacements uniform in the disc ``r ≤ radius``, velocities uniform in the
    disc ``|v| ≤ velocity``; with ``include_rest`` the first start is ``x0``.
    """
    init = study.initial
    rng = np.random.default_rng(np.random.SeedSequence([study.seed, int(flat_index)]))
    u = rng.random((init.starts, 4))
    rad = init.radius * np.sqrt(u[:, 0])
    ang = 2.0 * np.pi * u[:, 1]
    vel = init.velocity * np.sqrt(u[:, 2])
    vang = 2.0 * np.pi * u[:, 3]
    states = np.column_stack([rad * np.cos(ang), rad * np.sin(ang), vel * np.cos(vang), vel * np.sin(vang)])
    if init.include_rest:
        states[0] = init.x0
    return states


def label_attractors(starts: list[dict[str, Any]], tol: float) -> tuple[np.ndarray, int]:
    """Group the starts of one point by the attractor they landed on.

    Two successful starts found the same attractor when their motion class
    agrees and their ``r_max`` and ``r_min`` agree within ``tol·max(1, r)``;
    labels ``0, 1, …`` in order of first appearance, ``−1`` for failed starts.
    """
    labels = np.full(len(starts), -1, dtype=np.int16)
    reps: list[dict[str, Any]] = []
    for s, res in enumerate(starts):
        if res["status"] != STATUS_OK:
            continue
        for k, rep in enumerate(reps):
            if (res.get("motion", 0) == rep.get("motion", 0)
                    and abs(res["r_max"] - rep["r_max"]) <= tol * max(1.0, abs(rep["r_max"]))
                    and abs(res["r_min"] - rep["r_min"]) <= tol * max(1.0, abs(rep["r_min"]))):
                labels[s] = k
                break
        else:
            labels[s] = len(reps)
            reps.append(res)
    return labels, len(reps)


@dataclass
class SegmentResult:
    """A computed segment: arrays in ascending grid order, the chain's carried state, counts."""

    data: dict[str, np.ndarray]
    carry: tuple[float, ...] | None
    points: int
    failed: int
    elapsed_s: float
    pid: int = field(default_factory=os.getpid)


BLAS_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS",
                         "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")


def single_threaded_blas():
    """A context with BLAS/OpenMP on one thread (``threadpoolctl``), for bit-reproducible analyses.

    A threaded BLAS sums a long dot product in an order that depends on its
    thread count, so the spectral peak refinement would differ in the last bits
    between a process with 2 BLAS threads and a Dask worker with 1. Every point
    is therefore computed with one BLAS thread, whatever the backend (the
    parallelism is across points). Without ``threadpoolctl`` the local workers
    still get one thread through the environment (:data:`BLAS_THREAD_VARIABLES`).
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - optional
        return contextlib.nullcontext()
    return threadpool_limits(limits=1)


def compute_segment(study: Study, segment: Segment, funcs: dict[str, Any] | None = None) -> SegmentResult:
    """Compute every point of ``segment`` (in its order) and stack the results for one slab write."""
    with single_threaded_blas():
        return _compute_segment(study, segment, funcs)


def _compute_segment(study: Study, segment: Segment, funcs: dict[str, Any] | None) -> SegmentResult:
    t0 = time.perf_counter()
    funcs = _analysis_functions(study) if funcs is None else funcs
    n = segment.size
    per_point: dict[int, dict[str, Any]] = {}
    carry = None if segment.x0 is None else tuple(segment.x0)
    x0 = tuple(study.initial.x0)
    failed = 0
    for pos in segment.positions():
        index = segment.index(pos)
        params, error = None, None
        try:
            params = study.point_parameters(index)
        except ParameterError as exc:
            error = f"ParameterError: {exc}"
        if study.initial.multi_start:
            flat = int(np.ravel_multi_index(index, study.shape)) if index else 0
            states = multi_start_states(study, flat)
            starts = [_start_or_error(study, params, st, funcs, error) for st in states]
            labels, count = label_attractors(starts, study.initial.attractor_tol)
            point = {k: np.stack([np.asarray(s[k]) for s in starts]) for k in starts[0]}
            point["attractor"] = labels
            point["n_attractors"] = count
            failed += int(np.sum(point["status"] == STATUS_FAILED))
        else:
            start_state = carry if (segment.direction and carry is not None) else x0
            point = _start_or_error(study, params, start_state, funcs, error)
            if point["status"] == STATUS_OK:
                if segment.direction:
                    carry = tuple(float(v) for v in point["final_state"])
            else:
                failed += 1
        per_point[pos] = point
    data: dict[str, np.ndarray] = {}
    names = [v.name for v in variables(study) if v.name != "done"]
    for name in names:
        arr = np.stack([np.asarray(per_point[pos][name]) for pos in range(segment.start, segment.stop)])
        data[name] = arr[0] if segment.axis is None else arr
    return SegmentResult(data=data, carry=carry, points=n, failed=failed, elapsed_s=time.perf_counter() - t0)


def _start_or_error(study, params, x0, funcs, error):
    if error is not None:
        out = _empty_start(study)
        out["initial_state"] = np.asarray(x0, dtype=np.float64)
        out["reason"] = error
        return out
    return run_start(study, params, x0, funcs)


# ---------------------------------------------------------------- workers


_WORKER: dict[str, Any] = {}


def warm_up(study: Study | None = None) -> float:
    """Load (or compile) the Numba kernels and the analyses in this process; returns seconds taken."""
    from ..model.parameters import RotorParameters, SimulationSettings
    from ..solver.simulate import run_point

    t0 = time.perf_counter()
    settings = SimulationSettings(periods=2, keep=1, samples_per_period=8)
    res = run_point(RotorParameters(speed=2.0), settings)
    if study is not None:
        funcs = _analysis_functions(study)
        if "lyapunov_spectrum" in funcs:
            with contextlib.suppress(Exception):
                funcs["lyapunov_spectrum"](RotorParameters(speed=2.0), SimulationSettings(periods=4, keep=2, samples_per_period=8))
        if "analyse" in funcs and res.ok:
            with contextlib.suppress(Exception):
                funcs["analyse"](res, None)
    return time.perf_counter() - t0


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


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _watch_parent(parent: int, sweep_pid: int) -> None:
    """Exit this worker when the sweep that started it is gone (a SIGKILLed sweep leaves no orphans).

    ``parent`` is this process's parent (the fork server), ``sweep_pid`` the sweep itself.
    """
    while True:
        time.sleep(0.5)
        if os.getppid() != parent or not _alive(sweep_pid):
            os._exit(1)


def _init_worker(study: Study, sweep_pid: int) -> None:
    tune_allocator()
    _WORKER["study"] = study
    _WORKER["funcs"] = _analysis_functions(study)
    threading.Thread(target=_watch_parent, args=(os.getppid(), sweep_pid), daemon=True).start()
    _WORKER["warm_s"] = warm_up(study)


def _worker_segment(segment: Segment) -> SegmentResult:
    return compute_segment(_WORKER["study"], segment, _WORKER["funcs"])


def _dask_segment(study: Study, segment: Segment) -> SegmentResult:
    tune_allocator()
    funcs = _WORKER.get(("funcs", id(study)))
    if funcs is None:
        funcs = _analysis_functions(study)
        _WORKER[("funcs", id(study))] = funcs
    return compute_segment(study, segment, funcs)


def _dask_warm(study: Study) -> float:
    tune_allocator()
    return warm_up(study)


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


class _InlineBackend:
    """Everything in the calling process (``workers=0``): for debugging and tiny studies."""

    name = "inline"

    def __init__(self, study: Study):
        self.study = study
        self.funcs = _analysis_functions(study)
        self.slots = 1
        warm_up(study)

    def submit(self, segment: Segment) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(compute_segment(self.study, segment, self.funcs))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller through the future
            fut.set_exception(exc)
        return fut

    def wait(self, futures) -> set:
        return set(futures)

    def result(self, fut) -> SegmentResult:
        return fut.result()

    def close(self, cancel: bool = False) -> None:
        pass


class _ProcessBackend:
    """Local worker processes (``concurrent.futures``), each warmed once by its initializer."""

    name = "processes"

    def __init__(self, study: Study, workers: int):
        import multiprocessing as mp

        method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        ctx = mp.get_context(method)
        if method == "forkserver":
            ctx.set_forkserver_preload(["rotorrub.study.sweep", "rotorrub.solver.simulate"])
        self.slots = workers
        self.pool = ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                        initializer=_init_worker, initargs=(study, os.getpid()))

    def start(self) -> None:
        """Start every worker now (and wait for their warm-up), so timings separate start-up.

        The workers (and the fork server) inherit one-thread BLAS settings
        (:func:`single_threaded_blas`); the environment of this process is restored.
        """
        saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARIABLES}
        os.environ.update({k: "1" for k in BLAS_THREAD_VARIABLES})
        try:
            futs = [self.pool.submit(time.sleep, 0.05) for _ in range(self.slots)]
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        try:
            for f in futs:
                f.result()
        except Exception as exc:
            raise SweepError(f"a worker process failed to start ({type(exc).__name__}: {exc})") from exc

    def submit(self, segment: Segment) -> Future:
        return self.pool.submit(_worker_segment, segment)

    def wait(self, futures) -> set:
        return _wait_futures(list(futures), return_when=FIRST_COMPLETED).done

    def result(self, fut) -> SegmentResult:
        return fut.result()

    def close(self, cancel: bool = False) -> None:
        if cancel:
            procs = list(getattr(self.pool, "_processes", {}).values())
            self.pool.shutdown(wait=False, cancel_futures=True)
            for p in procs:
                with contextlib.suppress(Exception):
                    p.terminate()
        else:
            self.pool.shutdown(wait=True)


class _DaskBackend:
    """A Dask distributed cluster at ``address``; the study is broadcast to the workers once."""

    name = "dask"

    def __init__(self, study: Study, address: str, timeout: float = 30.0):
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - optional dependency
            raise ParameterError("scheduler", "needs dask[distributed] (pip install 'rotorrub[study]')") from None
        try:
            self.client = Client(address, timeout=timeout, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise ParameterError("scheduler", f"cannot connect to {address!r}: {exc}") from None
        info = self.client.scheduler_info(n_workers=-1) if _accepts_n_workers(self.client) else self.client.scheduler_info()
        workers = info.get("workers", {})
        self.slots = max(1, sum(int(w.get("nthreads", 1)) for w in workers.values()))
        self._study = study
        self.study = self.client.scatter(study, broadcast=True, hash=False)
        from distributed import as_completed

        # results are fetched by the client's event loop as soon as a task ends
        self._completed = as_completed(loop=self.client.loop, with_results=True, raise_errors=False)
        self._results: dict[Any, Any] = {}

    def start(self) -> None:
        try:
            self.client.run(_dask_warm, self._study)
        except Exception as exc:
            raise SweepError(f"a Dask worker failed to warm up ({type(exc).__name__}: {exc})") from exc

    def submit(self, segment: Segment):
        fut = self.client.submit(_dask_segment, self.study, segment, pure=False)
        self._completed.add(fut)
        return fut

    def wait(self, futures) -> set:
        batch = [next(self._completed)] + list(self._completed.next_batch(block=False))
        for fut, value in batch:
            self._results[fut] = value
        return {fut for fut, _ in batch}

    def result(self, fut) -> SegmentResult:
        value = self._results.pop(fut, None)
        if fut.status == "finished" and isinstance(value, SegmentResult):
            return value
        return fut.result()  # raises the task's error

    def close(self, cancel: bool = False) -> None:
        with contextlib.suppress(Exception):
            self.client.close()


def _accepts_n_workers(client) -> bool:
    import inspect

    try:
        return "n_workers" in inspect.signature(client.scheduler_info).parameters
    except (TypeError, ValueError):  # pragma: no cover
        return False


# ---------------------------------------------------------------- the sweep


@dataclass
class SweepStats:
    """How a sweep went: what it computed and how long each part took."""

    path: str
    backend: str
    workers: int
    points_total: int
    points_before: int
    points_computed: int
    failed: int
    tasks: int
    startup_s: float
    compute_s: float
    wall_s: float

    @property
    def throughput(self) -> float:
        """Operating points per second of compute time (start-up excluded)."""
        return self.points_computed / self.compute_s if self.compute_s > 0 else math.nan


def _make_backend(study: Study, workers: int | None, scheduler: str | None):
    if scheduler:
        return _DaskBackend(study, scheduler)
    n = default_workers() if workers is None else int(workers)
    if n < 0:
        raise ParameterError("workers", f"got {workers!r}; allowed: an integer >= 0 (0: in this process)")
    if n == 0:
        return _InlineBackend(study)
    return _ProcessBackend(study, n)


def execute(
    study: Study | str | Path,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = True,
) -> SweepStats:
    """Run (or resume) ``study`` into the store ``out``; returns :class:`SweepStats`.

    ``workers``: local processes (default: every core; ``0``: in this
    process). ``scheduler``: address of a Dask distributed scheduler
    (``tcp://host:8786``); ``workers`` is then ignored. ``progress``: show a
    progress bar when standard error is a terminal.
    """
    from .progress import Progress

    wall0 = time.perf_counter()
    if not isinstance(study, Study):
        study = load_study(study)
    if workers is not None and (isinstance(workers, bool) or int(workers) < 0):
        raise ParameterError("workers", f"got {workers!r}; allowed: an integer >= 0 (0: in this process)")
    check_analyses(study)
    store = ResultStore.open(out, study, resume=resume)
    backend = None
    try:
        study = store.study
        done = store.done()
        independent, chains = plan(study, done, store)
        before = int(np.sum(done))
        status = store.read("status", ...)
        failed_before = int(np.sum((status == STATUS_FAILED) & _expand(done, status)))
        pending = sum(s.size for s in independent) + sum(s.size for c in chains for s in c)
        stats = SweepStats(str(out), "none", 0, study.size, before, 0, 0, 0, 0.0, 0.0, 0.0)
        if pending == 0:
            stats.wall_s = time.perf_counter() - wall0
            return stats
        t_start = time.perf_counter()
        backend = _make_backend(study, workers, scheduler)
        if hasattr(backend, "start"):
            backend.start()
        stats.backend, stats.workers = backend.name, backend.slots
        stats.startup_s = time.perf_counter() - t_start
        t_compute = time.perf_counter()
        with Progress(study.size, initial=before, failed=failed_before, enabled=progress,
                      desc=study.name) as bar:
            _drive(backend, store, independent, chains, bar, stats)
        stats.compute_s = time.perf_counter() - t_compute
        backend.close()
        backend = None
        stats.wall_s = time.perf_counter() - wall0
        return stats
    finally:
        if backend is not None:
            backend.close(cancel=True)
        store.close()


def _expand(done: np.ndarray, status: np.ndarray) -> np.ndarray:
    """``done`` broadcast over a trailing ``start`` axis of ``status``."""
    if status.ndim == done.ndim:
        return done
    return np.broadcast_to(done[..., None], status.shape)


def _drive(backend, store: ResultStore, independent: list[Segment], chains: list[list[Segment]], bar, stats) -> None:
    """Keep the backend busy (two tasks per slot), write results as they arrive, extend chains."""
    queues = [deque(c) for c in chains]
    ready: deque[Segment] = deque(q.popleft() for q in queues)  # chains first: they are the long poles
    ready.extend(independent)
    remaining = sum(s.size for s in independent)  # independent points not yet submitted
    limit = max(2 * backend.slots, 1)
    in_flight: dict[Any, Segment] = {}
    while ready or in_flight:
        while ready and len(in_flight) < limit:
            seg = ready.popleft()
            if seg.chain is None:
                size = guided_size(remaining, backend.slots, seg.size)
                if size < seg.size:
                    ready.appendleft(replace(seg, start=seg.start + size))
                    seg = replace(seg, stop=seg.start + size)
                remaining -= seg.size
            in_flight[backend.submit(seg)] = seg
        for fut in backend.wait(in_flight.keys()):
            seg = in_flight.pop(fut)
            try:
                res = backend.result(fut)
            except ParameterError:
                raise
            except Exception as exc:
                raise SweepError(
                    f"a task of {seg.size} points failed ({type(exc).__name__}: {exc}); the points finished "
                    "so far are stored: fix the cause and rerun with --resume"
                ) from exc
            store.write(seg.slab, res.data)
            stats.points_computed += res.points
            stats.failed += res.failed
            stats.tasks += 1
            bar.update(res.points, res.failed)
            if seg.chain is not None and queues[seg.chain]:
                nxt = queues[seg.chain].popleft()
                ready.appendleft(replace(nxt, x0=res.carry if res.carry is not None else seg.x0))


def run_study(
    study: Study | str | Path,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = True,
):
    """Run (or resume) a study and return its results as an xarray Dataset (lazy, from the store).

    >>> from rotorrub.study.spec import example_study_path
    >>> ds = run_study(example_study_path(), "example.zarr")   # doctest: +SKIP
    >>> ds.r_max.plot()                                          # doctest: +SKIP
    """
    execute(study, out, workers=workers, scheduler=scheduler, resume=resume, progress=progress)
    return open_results(out)


__all__ = [
    "Segment",
    "SegmentResult",
    "SweepError",
    "SweepStats",
    "StoreError",
    "compute_segment",
    "execute",
    "label_attractors",
    "multi_start_states",
    "plan",
    "resample_spectrum",
    "run_start",
    "run_study",
]
