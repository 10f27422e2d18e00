"""Basin map throughput: early stopping against full-length runs, in the same run, at identical labels.

The map: Ω = 3.39, ê = 0.353, μ = 0.1 (the paper's Fig. 6 point, three
coexisting attractors), the slice φx, φy ∈ [−2, 2] (the other states 0), an
``N × N`` grid (default 101 × 101), the paper's run length (1000 periods, the
last 200 kept). It is computed

* with early stopping (:func:`rotorrub.transients.basins.basin_map`, the default) on the whole grid;
* with every start run for the full 1000 periods (``early_stop=False``), on
  the whole grid or, with ``--full-stride K``, on every K-th row and column
  (a sub-grid, when the full runs would take too long on a shared machine);

both on ``--workers`` local processes, and compares the labels of the starts
both computed (they must be identical). Reported: points per second of compute
time, the speed-up ``T_full / T_early`` per point, the share of starts that
stopped early and their mean periods; start-up (worker processes, loading the
compiled kernels) and the reference runs are reported apart. Not a test: run
it by hand::

    .venv/bin/python benchmarks/bench_basin.py [--n 101] [--workers 2] [--full-stride 1] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=101, help="grid points per axis")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--full-stride", type=int, default=1, help="full runs on every K-th row and column")
    ap.add_argument("--json", default=None, help="write the numbers to this file")
    args = ap.parse_args(argv)

    from rotorrub.model.parameters import RotorParameters
    from rotorrub.solver.simulate import simulate
    from rotorrub.transients.basins import BasinAxis, BasinSlice, basin_map

    t0 = time.perf_counter()
    simulate(speed=2.0, periods=2, keep=1)  # load or compile the kernels in this process
    compile_s = time.perf_counter() - t0

    point = RotorParameters(speed=3.39, e=0.353, mu=0.1)
    n, k = args.n, args.full_stride
    grid = BasinSlice(BasinAxis("phi_x", -2.0, 2.0, n), BasinAxis("phi_y", -2.0, 2.0, n))
    early = basin_map(point, grid, workers=args.workers)
    xs, ys = grid.x.values[::k], grid.y.values[::k]
    sub = BasinSlice(BasinAxis("phi_x", float(xs[0]), float(xs[-1]), xs.size),
                     BasinAxis("phi_y", float(ys[0]), float(ys[-1]), ys.size))
    np.testing.assert_allclose(sub.x.values, xs, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sub.y.values, ys, rtol=0, atol=1e-12)
    full = basin_map(point, sub, workers=args.workers, early_stop=False)

    early_sub = early.labels[::k, ::k]
    mismatches = int(np.sum(early_sub != full.labels))
    # the labels are numbered in grid order: compare by attractor (motion, envelope), not by number
    same_attractors = [(a.motion, round(a.r_min, 3), round(a.r_max, 3)) for a in early.attractors[: len(full.attractors)]] == \
        [(a.motion, round(a.r_min, 3), round(a.r_max, 3)) for a in full.attractors]
    te, tf = early.timing, full.timing
    per_early = te["compute_s"] / early.labels.size
    per_full = tf["compute_s"] / full.labels.size
    result = {
        "machine": {"platform": platform.platform(), "python": sys.version.split()[0], "cpus": os.cpu_count()},
        "grid": [n, n],
        "full_grid": list(full.shape),
        "workers": args.workers,
        "compile_s": compile_s,
        "early": {"compute_s": te["compute_s"], "startup_s": te["startup_s"], "reference_s": te["reference_s"],
                  "points_per_s": te["points_per_s"], "early_stopped": early.early_stopped_share,
                  "mean_periods": float(np.mean(early.periods)), "attractors": early.shares()},
        "full": {"compute_s": tf["compute_s"], "startup_s": tf["startup_s"], "reference_s": tf["reference_s"],
                 "points_per_s": tf["points_per_s"]},
        "speedup_per_point": per_full / per_early,
        "label_mismatches": mismatches,
        "compared_points": int(full.labels.size),
        "same_attractor_numbering": bool(same_attractors),
    }
    print(f"basin map {n}x{n} at Ω=3.39, ê=0.353, μ=0.1 on {args.workers} workers "
          f"(kernels loaded in {compile_s:.2f} s in this process)")
    print(f"  early stopping: {te['compute_s']:.2f} s compute ({te['points_per_s']:.1f} points/s), "
          f"start-up {te['startup_s']:.2f} s, references {te['reference_s']:.2f} s; "
          f"{100 * early.early_stopped_share:.1f}% stopped early, mean {np.mean(early.periods):.0f} periods")
    print(f"  full runs ({full.shape[0]}x{full.shape[1]}): {tf['compute_s']:.2f} s compute "
          f"({tf['points_per_s']:.1f} points/s), start-up {tf['startup_s']:.2f} s")
    print(f"  speed-up per point: {result['speedup_per_point']:.2f}x; label mismatches: {mismatches} of "
          f"{full.labels.size}")
    for a in early.shares():
        print(f"    {a['label']}: {a['motion']:<18} {a['periodicity']:<15} share {a['share']:.4f} "
              f"[{a['share_low']:.4f}, {a['share_high']:.4f}]")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(result, fh, indent=2, default=float)
    return 0 if mismatches == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
