"""Throughput of a parameter study: points per second on 1 and 2 local workers, and on Dask.

Runs one study (a 2-D speed × mu grid from rest, the paper's run length:
1000 periods, the last 200 kept at 64 samples a period, motion and spectrum
analyses on) several ways, each into a fresh store:

* ``workers=1`` and ``workers=N`` local processes: throughput in operating
  points per second of compute time and the parallel efficiency
  ``T1 / (N·TN)``;
* the same points on ``1`` and ``N`` bare processes started together (no
  store, no scheduler, no inter-process traffic): the machine's own scaling of
  the kernel, which bounds the sweep's (a virtual machine's cores may share
  hardware);
* a Dask ``LocalCluster`` with ``N`` single-threaded worker processes: the
  overhead of Dask against the local run, ``T_dask / T_N − 1``;

and checks that all stores hold the same results bit for bit. Start-up (worker
processes, loading or compiling the Numba kernels) is reported apart from the
compute time. ``--plan-only`` times the planning of a 10⁷-point grid instead
(:func:`rotorrub.study.plan.plan`: time to the first segment, and to hand out
every segment). Not a test: run it by hand::

    .venv/bin/python benchmarks/bench_sweep.py [--speeds 80] [--workers 2] [--repeat 3] [--json out.json]
    .venv/bin/python benchmarks/bench_sweep.py --plan-only
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

STUDY = """
[study]
name = "bench-sweep"
[parameters]
e = 0.353
[grid]
speed = {{ start = 1.5, stop = 8.0, num = {speeds} }}
mu = [0.0, 0.1]
[settings]
periods = {periods}
keep = {keep}
samples_per_period = 64
[initial]
strategy = "rest"
[analysis]
motion = true
spectrum = true
lyapunov = false
[execution]
batch = {batch}
"""


def run(study_text: str, out: Path, **kwargs):
    from rotorrub.study.execute import execute

    if out.exists():
        shutil.rmtree(out)
    return execute(study_text, out, progress=False, **kwargs)


def _raw_worker(text, points, barrier, queue):
    """Compute ``points`` (grid indices) with no store, no scheduler: the kernel alone."""
    from rotorrub.study.spec import load_study
    from rotorrub.study.plan import Segment
    from rotorrub.study.segment import compute_segment, warm_up

    study = load_study(text)
    warm_up(study)
    ld = study.line_dim
    segments = [Segment(idx, ld, idx[ld], idx[ld] + 1) for idx in points]
    compute_segment(study, segments[0])  # the analyses' first call
    barrier.wait()
    t0 = time.perf_counter()
    for seg in segments:
        compute_segment(study, seg)
    queue.put(time.perf_counter() - t0)


def raw_scaling(text: str, n: int) -> float:
    """Wall time of ``n`` independent processes sharing the grid's points round-robin (started together)."""
    import multiprocessing as mp

    import numpy as np

    from rotorrub.study.spec import load_study

    study = load_study(text)
    points = [tuple(int(i) for i in idx) for idx in np.ndindex(*study.shape)]
    ctx = mp.get_context("spawn")
    barrier, queue = ctx.Barrier(n), ctx.Queue()
    procs = [ctx.Process(target=_raw_worker, args=(text, points[k::n], barrier, queue)) for k in range(n)]
    for p in procs:
        p.start()
    times = [queue.get() for _ in procs]
    for p in procs:
        p.join()
    return max(times)


def planning(speeds: int = 10_000, mus: int = 1_000, batch: int = 16) -> dict:
    """Seconds to plan a ``speeds × mus`` grid from rest: to the first segment, and to every segment."""
    import numpy as np

    from rotorrub.study.plan import plan
    from rotorrub.study.spec import load_study

    text = STUDY.format(speeds=speeds, periods=100, keep=10, batch=batch).replace(
        "mu = [0.0, 0.1]", f"mu = {{ start = 0.0, stop = 0.3, num = {mus} }}")
    study = load_study(text)
    done = np.zeros(study.shape, bool)
    t0 = time.perf_counter()
    work = plan(study, done)
    next(work.independent)
    first = time.perf_counter() - t0
    count = 1 + sum(1 for _ in work.independent)
    total = time.perf_counter() - t0
    return {"points": study.size, "segments": count, "first_segment_s": first, "all_segments_s": total}


def best(results):
    """The repetition with the shortest compute time."""
    return min(results, key=lambda s: s.compute_s)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--speeds", type=int, default=80, help="speed values (the grid is speeds × 2 mu values)")
    ap.add_argument("--periods", type=int, default=1000)
    ap.add_argument("--keep", type=int, default=200)
    ap.add_argument("--batch", type=int, default=16, help="points per task")
    ap.add_argument("--workers", type=int, default=2, help="N of the parallel runs")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions of each configuration (best is reported)")
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask run")
    ap.add_argument("--json", type=Path, default=None, help="also write the numbers as JSON")
    ap.add_argument("--plan-only", action="store_true", help="only time the planning of a 10^7-point grid")
    ap.add_argument("--no-write", action="store_true", help="do not rewrite benchmarks/RESULTS.md")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from results_table import load_average, markdown_table, write_section

    load_before = load_average()
    if args.plan_only:
        r = planning()
        print(f"plan of {r['points']:,} points: first segment after {r['first_segment_s'] * 1e3:.1f} ms, "
              f"all {r['segments']:,} segments in {r['all_segments_s']:.2f} s")
        if args.json:
            args.json.write_text(json.dumps(r, indent=2))
        return 0

    text = STUDY.format(speeds=args.speeds, periods=args.periods, keep=args.keep, batch=args.batch)
    tmp = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    from rotorrub.study.store import open_results

    report: dict = {
        "study": {"points": 2 * args.speeds, "periods": args.periods, "keep": args.keep, "batch": args.batch},
        "machine": {"cpus": os.cpu_count(), "python": sys.version.split()[0], "platform": platform.platform()},
        "command": "python benchmarks/bench_sweep.py " + " ".join(argv if argv is not None else sys.argv[1:]),
    }
    try:
        raw = {n: min(raw_scaling(text, n) for _ in range(args.repeat)) for n in (1, args.workers)}
        report["raw"] = {"t1_s": raw[1], f"t{args.workers}_s": raw[args.workers],
                         "efficiency": raw[1] / (args.workers * raw[args.workers])}
        rows = {}
        for n in (1, args.workers):
            rows[f"local-{n}"] = [run(text, tmp / f"local-{n}-{k}.zarr", workers=n) for k in range(args.repeat)]
        if not args.no_dask:
            from distributed import LocalCluster

            with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                              dashboard_address=None, silence_logs=40) as cluster:
                rows[f"dask-{args.workers}"] = [run(text, tmp / f"dask-{k}.zarr", scheduler=cluster.scheduler_address)
                                                for k in range(args.repeat)]
        # the same bits everywhere
        reference = open_results(tmp / "local-1-0.zarr").load()
        for name, results in rows.items():
            for k in range(len(results)):
                path = tmp / (f"{name}-{k}.zarr" if name.startswith("local") else f"dask-{k}.zarr")
                ds = open_results(path).load()
                if not ds.identical(reference):
                    raise SystemExit(f"{name} repetition {k}: results differ from local-1")
        report["identical"] = True

        print(f"study: {2 * args.speeds} points (speed {args.speeds} × mu 2), {args.periods} periods, keep {args.keep}, "
              f"batch {args.batch}; best of {args.repeat}")
        print("start-up: worker processes and their kernels (first run: Numba compiling or loading its cache)")
        print(f"{'run':<10} {'workers':>7} {'first start-up s':>16} {'start-up s':>10} {'compute s':>10} {'points/s':>9}")
        for name, results in rows.items():
            b = best(results)
            report[name] = {"workers": b.workers, "startup_s": b.startup_s, "first_startup_s": results[0].startup_s,
                            "compute_s": b.compute_s, "points_per_s": b.throughput,
                            "all_compute_s": [r.compute_s for r in results]}
            print(f"{name:<10} {b.workers:>7} {results[0].startup_s:>16.2f} {b.startup_s:>10.2f} "
                  f"{b.compute_s:>10.2f} {b.throughput:>9.2f}")
        t1 = report["local-1"]["compute_s"]
        tn = report[f"local-{args.workers}"]["compute_s"]
        eff = t1 / (args.workers * tn)
        report["parallel_efficiency"] = eff
        print(f"parallel efficiency on {args.workers} workers: {100 * eff:.1f}%  (target >= 90%)")
        raw_eff = report["raw"]["efficiency"]
        print(f"  the machine's own scaling of the kernel ({args.workers} bare processes, no sweep): "
              f"{100 * raw_eff:.1f}%  -> sweep / bare: {100 * eff / raw_eff:.1f}%")
        if not args.no_dask:
            td = report[f"dask-{args.workers}"]["compute_s"]
            report["dask_overhead"] = td / tn - 1.0
            print(f"Dask overhead against the local run: {100 * (td / tn - 1.0):+.1f}%  (target <= 10%)")
        if args.json:
            args.json.write_text(json.dumps(report, indent=2))
        if not args.no_write:
            labels = {"local-1": "local processes", f"local-{args.workers}": "local processes",
                      f"dask-{args.workers}": "Dask `LocalCluster`"}
            table = markdown_table(
                ["run", "workers", "start-up s (first)", "compute s", "points/s"],
                [[labels[name], report[name]["workers"], f"{report[name]['first_startup_s']:.2f}",
                  f"{report[name]['compute_s']:.2f}", f"{report[name]['points_per_s']:.1f}"] for name in rows])
            notes = [f"{2 * args.speeds} points (speed × μ ∈ {{0, 0.1}}, ê = 0.353, from rest), {args.periods} periods "
                     f"with the last {args.keep} kept, motion and spectrum on, batches of {args.batch}; best of "
                     f"{args.repeat}; results bit-identical across the runs (checked). Start-up (worker processes, "
                     "loading the kernels) is apart from compute.",
                     f"Parallel efficiency on {args.workers} workers: {100 * eff:.1f}% (target 90%); the same points "
                     f"on {args.workers} bare processes, no sweep: {100 * raw_eff:.1f}% (the machine's own scaling)."]
            if not args.no_dask:
                notes.append(f"Dask overhead against the local run: {100 * report['dask_overhead']:+.1f}% (target 10%).")
            write_section("sweep", "Sweep throughput", table, "\n\n".join(notes), load_before=load_before)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
