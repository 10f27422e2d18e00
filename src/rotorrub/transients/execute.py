"""Running the starts of a basin map on local worker processes, in this process, or on a Dask cluster.

The same three backends as the sweeps (:mod:`rotorrub.study.sweep`): every
core by default (``forkserver`` processes, each warmed once), ``workers=0``
in the calling process, or a Dask distributed scheduler address. The starts
are cut into chunks of consecutive grid points; a chunk's result depends only
on its starts and the task (the operating point and the fixed reference
attractors), so the map is the same to the last bit whatever the backend and
the number of workers. One BLAS thread per task, as in the sweeps.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any

import numpy as np

from ..model.parameters import ParameterError

_WORKER: dict[str, Any] = {}


def _init_worker(task: dict) -> None:
    _WORKER["task"] = task
    task_run(task, np.zeros((1, 4)))  # load the compiled kernels once per worker


def task_run(task: dict, states: np.ndarray) -> dict[str, np.ndarray]:
    """Run a block of starts for a task description (a plain, picklable dict)."""
    from ..study.sweep import single_threaded_blas

    with single_threaded_blas():
        from .starts import run_starts

        return run_starts(task["params"], task["settings"], states, task["references"], task["early_stop"],
                          task["block"], task["settle_periods"])


def _worker_block(states: np.ndarray) -> dict[str, np.ndarray]:
    return task_run(_WORKER["task"], states)


def _default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover
        return max(1, os.cpu_count() or 1)


def _warm(task: dict) -> float:
    t0 = time.perf_counter()
    task_run(task, np.zeros((1, 4)))
    return time.perf_counter() - t0


def _run_pieces(submit, pieces, finished) -> None:
    """Submit every piece ``(a, b)`` with ``submit(a, b)`` and hand each result to ``finished`` as it arrives."""
    futs = {submit(a, b): (a, b) for a, b in pieces}
    pending = set(futs)
    while pending:
        done, pending = wait(pending, return_when=FIRST_COMPLETED)
        for fut in done:
            a, b = futs[fut]
            finished(a, b, fut.result())


def execute_starts(task: dict, flat: np.ndarray, workers: int | None, scheduler, chunk: int,
                   progress: bool, pieces=None, on_result=None,
                   initial: int = 0) -> tuple[dict[str, np.ndarray] | None, dict[str, Any]]:
    """Run the starts of ``flat`` ``(n, 4)`` in chunks on a backend; results in grid order.

    ``pieces``: the ``(a, b)`` flat ranges to run (default: all of ``flat`` in
    chunks of ``chunk``); ``on_result(a, b, part)`` is called in this process as
    each piece finishes (the store writes it), ``initial`` starts are already
    done (for the progress bar). Returns ``(results, info)`` (``results`` of
    the pieces concatenated in order, ``None`` when there were none);
    ``scheduler``: a Dask scheduler address or a connected ``distributed.Client`` (closed here);
    ``info`` holds ``backend``, ``workers``,
    ``startup_s`` (starting the workers and loading the compiled kernels in
    them) and ``compute_s`` (the starts themselves), measured apart.
    """
    from ..study.progress import Progress

    n = flat.shape[0]
    if pieces is None:
        pieces = [(a, min(a + chunk, n)) for a in range(0, n, chunk)]
    parts: dict[int, dict] = {}
    info: dict[str, Any] = {}

    def finished(a: int, b: int, part: dict) -> None:
        parts[a] = part
        if on_result is not None:
            on_result(a, b, part)
        bar.update(b - a)

    if not pieces:
        return None, {"backend": "none", "workers": 0, "startup_s": 0.0, "compute_s": 0.0}
    t0 = time.perf_counter()
    with Progress(n, initial=initial, enabled=progress, desc="basin") as bar:
        if scheduler:
            from distributed import as_completed

            from ..study.backends import connect_scheduler

            # a connected client (basin_map connects before any work), or an address reached here
            owned = isinstance(scheduler, str)
            client = connect_scheduler(scheduler) if owned else scheduler
            try:
                workers_info = client.scheduler_info().get("workers", {})
                info.update(backend="dask", workers=max(1, sum(int(w.get("nthreads", 1)) for w in workers_info.values())))
                remote = client.scatter(task, broadcast=True, hash=False)
                client.run(_warm, task)
                t1 = time.perf_counter()
                futs = {client.submit(task_run, remote, flat[a:b], pure=False): (a, b) for a, b in pieces}
                for fut in as_completed(list(futs), loop=client.loop):
                    a, b = futs[fut]
                    finished(a, b, fut.result())
            finally:
                if owned:
                    client.close()
        else:
            nw = _default_workers() if workers is None else int(workers)
            if nw < 0:
                raise ParameterError("workers", f"got {workers!r}; allowed: an integer >= 0 (0: in this process)")
            if nw == 0:
                info.update(backend="inline", workers=1)
                _warm(task)
                t1 = time.perf_counter()
                for a, b in pieces:
                    finished(a, b, task_run(task, flat[a:b]))
            else:
                import multiprocessing as mp

                from ..solver.warmup import prepare
                from ..study.backends import shared_pool

                prepare(["trajectory"])  # the cache is written here, once; the workers only read it
                info.update(backend="processes", workers=nw)
                shared = shared_pool(nw)  # the sweeps' processes, inside a shared_workers() block
                if shared is not None:
                    from ..study.backends import drop_shared_pool

                    t1 = time.perf_counter()
                    try:
                        _run_pieces(lambda a, b: shared.submit(task_run, task, flat[a:b]), pieces, finished)
                    except BaseException:
                        drop_shared_pool(shared)  # never handed on: its tasks may still run, or it is broken
                        raise
                else:
                    method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
                    with ProcessPoolExecutor(max_workers=nw, mp_context=mp.get_context(method),
                                             initializer=_init_worker, initargs=(task,)) as pool:
                        for f in [pool.submit(time.sleep, 0.05) for _ in range(nw)]:
                            f.result()  # every worker started and warmed
                        t1 = time.perf_counter()
                        _run_pieces(lambda a, b: pool.submit(_worker_block, flat[a:b]), pieces, finished)
    info["startup_s"] = t1 - t0
    info["compute_s"] = time.perf_counter() - t1
    merged = {key: np.concatenate([parts[a][key] for a, _ in pieces]) for key in parts[pieces[0][0]]}
    return merged, info


__all__ = ["execute_starts", "task_run"]
