"""Running a study: :func:`execute` plans it, runs it on a backend and writes the store.

:func:`execute` (and :func:`run_study`, which returns the results as a Dataset)

1. checks the options and, with ``scheduler``, reaches the Dask scheduler
   before anything is written (a bad address leaves no store behind);
2. opens (or, with ``resume``, reopens) the study's Zarr store
   (:mod:`rotorrub.study.store`);
3. plans the work still to do (:func:`rotorrub.study.plan.plan`: segments,
   and chains of segments for a continuation);
4. runs the segments on a backend (:mod:`rotorrub.study.backends`), keeping
   two tasks per worker in flight, each chain's next segment submitted when
   its predecessor's state is known;
5. writes each segment's results as it arrives, data before the ``done``
   mask, so memory is bounded by the task size and a killed run resumes
   where it stopped.

With ``reuse`` (stores of other finished studies), the points they already
hold as the same runs are copied before planning, bit for bit what a run
would store (:mod:`rotorrub.study.reuse`), and only the others are computed.

**Determinism.** A point's result depends only on the study and, for a
continuation, on the state it starts from, which is the final state (stored
bit for bit) of the last successful point before it in its chain. Neither the
backend, nor the number of workers, nor the order in which tasks finish, nor
an interruption and ``resume`` changes a single bit of the stored data
(provided every worker runs the same build on the same kind of CPU: Numba
compiles for the host).
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..model.parameters import ParameterError
from ..vocabulary import PointStatus
from .backends import Backend, SweepError, check_workers, connect_scheduler, make_backend
from .plan import Segment, StudyPlan, guided_size, plan
from .segment import check_analyses
from .spec import Study, load_study
from .store import ResultStore, open_results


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
    points_reused: int = 0  # copied from the stores given as ``reuse``

    @property
    def throughput(self) -> float:
        """Operating points per second of compute time (start-up excluded)."""
        return self.points_computed / self.compute_s if self.compute_s > 0 else math.nan


def execute(
    study: Study | str | Path,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = True,
    reuse: Sequence[Any] = (),
) -> SweepStats:
    """Run (or resume) ``study`` into the store ``out``; returns :class:`SweepStats`.

    ``workers``: local processes (default: every core; ``0``: in this
    process). ``scheduler``: address of a Dask distributed scheduler
    (``tcp://host:8786``), reached before the store is created; ``workers`` is
    then ignored. ``progress``: show a progress bar when standard error is a terminal.
    ``reuse``: finished studies (their stores' paths, or the Datasets
    :func:`~rotorrub.study.store.open_results` gave) whose points that are the
    same runs are copied instead of computed (:mod:`rotorrub.study.reuse`;
    counted in ``points_reused``).
    """
    from .progress import Progress

    wall0 = time.perf_counter()
    if not isinstance(study, Study):
        study = load_study(study)
    check_workers(workers)
    check_analyses(study)
    client = connect_scheduler(scheduler) if scheduler is not None else None
    store = None
    backend: Backend | None = None
    try:
        store = ResultStore.open(out, study, resume=resume)
        study = store.study
        reused = 0
        if reuse:
            from .reuse import reuse_points

            reused = reuse_points(study, store, reuse)
        done = store.done()
        work = plan(study, done, store)
        before = int(np.sum(done)) - reused
        status = store.read("status", ...)
        failed_before = int(np.sum((status == PointStatus.FAILED) & _expand(done, status)))
        stats = SweepStats(str(out), "none", 0, study.size, before, 0, 0, 0, 0.0, 0.0, 0.0, reused)
        if not work.pending:
            stats.wall_s = time.perf_counter() - wall0
            return stats
        t_start = time.perf_counter()
        backend = make_backend(study, workers, client)
        backend.start()
        stats.backend, stats.workers = backend.name, backend.slots
        stats.startup_s = time.perf_counter() - t_start
        t_compute = time.perf_counter()
        with Progress(study.size, initial=before + reused, failed=failed_before, enabled=progress,
                      desc=study.name) as bar:
            _drive(backend, store, work, bar, stats)
        stats.compute_s = time.perf_counter() - t_compute
        backend.close()
        backend = None
        stats.wall_s = time.perf_counter() - wall0
        return stats
    finally:
        if backend is not None:
            backend.close(cancel=True)
        elif client is not None:
            client.close()
        if store is not None:
            store.close()


def _expand(done: np.ndarray, status: np.ndarray) -> np.ndarray:
    """``done`` broadcast over a trailing ``start`` axis of ``status``."""
    if status.ndim == done.ndim:
        return done
    return np.broadcast_to(done[..., None], status.shape)


def _drive(backend: Backend, store: ResultStore, work: StudyPlan, bar, stats: SweepStats) -> None:
    """Keep the backend busy (two tasks per slot), write results as they arrive, extend chains."""
    chains = work.chains
    ready: deque[Segment] = deque(s for s in (next(c, None) for c in chains) if s is not None)
    independent = work.independent
    remaining = work.independent_points  # independent points not yet submitted
    limit = max(2 * backend.slots, 1)
    in_flight: dict[Any, Segment] = {}
    while True:
        while len(in_flight) < limit:
            seg = ready.popleft() if ready else next(independent, None)
            if seg is None:
                break
            if seg.chain is None:
                size = guided_size(remaining, backend.slots, seg.size)
                if size < seg.size:
                    ready.appendleft(replace(seg, start=seg.start + size))
                    seg = replace(seg, stop=seg.start + size)
                remaining -= seg.size
            in_flight[backend.submit(seg)] = seg
        if not in_flight:
            return
        for fut in backend.wait(in_flight.keys()):
            seg = in_flight.pop(fut)
            try:
                res = backend.result(fut)
            except (ParameterError, SweepError):  # SweepError: the backend's own line (a lost scheduler)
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
            if seg.chain is not None:
                nxt = next(chains[seg.chain], None)
                if nxt is not None:
                    ready.appendleft(replace(nxt, x0=res.carry if res.carry is not None else seg.x0))


def run_study(
    study: Study | str | Path,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    progress: bool = True,
    reuse: Sequence[Any] = (),
):
    """Run (or resume) a study and return its results as an xarray Dataset (lazy, from the store).

    ``reuse``: as for :func:`execute`.

    >>> from rotorrub.study.spec import example_study_path
    >>> ds = run_study(example_study_path(), "example.zarr")   # doctest: +SKIP
    >>> ds.r_max.plot()                                          # doctest: +SKIP
    """
    execute(study, out, workers=workers, scheduler=scheduler, resume=resume, progress=progress, reuse=reuse)
    return open_results(out)


__all__ = ["SweepError", "SweepStats", "execute", "run_study"]
