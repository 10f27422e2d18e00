"""Attractor shares along a parameter: early stopping against running every start to the full length.

The paper's rotor at ê = 0.353, μ = 0.1, the speed ``--along`` (default
``speed=2:8:1``, 7 values), ``--n`` starts (default 50) drawn from the box
|φx|, |φy| ≤ 2 (seed 1), the paper's run length (1000 periods, the last 200
kept), computed twice on ``--workers`` local processes
(:func:`rotorrub.transients.shares.attractor_shares`):

* with early stopping (the default: each start stops once it has settled on a
  reference attractor, the basin map's capture);
* with every start run for the full 1000 periods (``early_stop=False``).

Reported: runs (starts × values), the time of the starts and of the reference
runs (the same in both), the total, the speed-up, the mean periods, the share
stopped early, and the **labels that differ** between the two (global,
matched labels; target 0) and whether the matched tracks agree. Not a test:
run it by hand (about a minute at the default size on 2 cores)::

    .venv/bin/python benchmarks/bench_shares.py [--along speed=2:8:1] [--n 50] [--workers 2] [--json out.json]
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
    ap.add_argument("--along", default="speed=2:8:1", help="NAME=START:STOP:STEP")
    ap.add_argument("--n", type=int, default=50, help="starts drawn at every value")
    ap.add_argument("--e", type=float, default=0.353)
    ap.add_argument("--mu", type=float, default=0.1)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None, help="write the numbers to this file")
    args = ap.parse_args(argv)

    from rotorrub.model.parameters import RotorParameters
    from rotorrub.solver.simulate import simulate
    from rotorrub.transients.shares import attractor_shares, parse_along

    t0 = time.perf_counter()
    simulate(speed=2.0, periods=2, keep=1)  # load or compile the kernels in this process
    compile_s = time.perf_counter() - t0
    name, values = parse_along(args.along)
    base = {"speed": 3.39, "e": args.e, "mu": args.mu, name: float(values[0])}
    point = RotorParameters(**base)
    runs = {}
    for mode, early in (("early_stop", True), ("full_length", False)):
        t0 = time.perf_counter()
        runs[mode] = attractor_shares(point, name, values, n=args.n, seed=1, workers=args.workers,
                                      early_stop=early)
        runs[mode].timing["wall_s"] = time.perf_counter() - t0
    early, full = runs["early_stop"], runs["full_length"]
    differ = int(np.sum(early.labels != full.labels))
    same_tracks = [(t["motion"], t["whirl"], t["index"]) for t in early.tracks] == \
                  [(t["motion"], t["whirl"], t["index"]) for t in full.tracks]
    out = {
        "along": args.along, "n": args.n, "values": values.tolist(), "runs": int(early.labels.size),
        "workers": args.workers, "kernels_load_s": compile_s, "labels_differ": differ, "tracks_agree": same_tracks,
        "attractors": len(early.tracks),
        "speedup_starts": full.timing["compute_s"] / early.timing["compute_s"],
        "speedup_total": full.timing["wall_s"] / early.timing["wall_s"],
        "host": {"python": sys.version.split()[0], "machine": platform.machine(), "cores": os.cpu_count()},
    }
    for mode, res in runs.items():
        out[mode] = {"compute_s": res.timing["compute_s"], "reference_s": res.timing["reference_s"],
                     "startup_s": res.timing["startup_s"], "wall_s": res.timing["wall_s"],
                     "mean_periods": float(res.periods.mean()),
                     "early_stopped": float(res.early_stopped.mean())}
    print(f"{out['runs']} runs ({args.n} starts x {values.size} values of {name}), {args.workers} workers")
    print(f"{'':<13}{'starts s':>10}{'refs s':>9}{'wall s':>9}{'mean periods':>14}{'stopped early':>15}")
    for mode in runs:
        m = out[mode]
        print(f"{mode:<13}{m['compute_s']:>10.2f}{m['reference_s']:>9.2f}{m['wall_s']:>9.2f}"
              f"{m['mean_periods']:>14.0f}{100 * m['early_stopped']:>14.1f}%")
    print(f"speed-up: {out['speedup_starts']:.2f}x on the starts, {out['speedup_total']:.2f}x in all; "
          f"labels that differ: {differ} of {out['runs']}; tracks agree: {same_tracks}; "
          f"{len(early.tracks)} attractors")
    share, low, high = early.shares()
    for k, t in enumerate(early.tracks):
        cells = " ".join(f"{100 * share[j, k]:5.1f}" if j in t["index"] else "    -" for j in range(values.size))
        print(f"  {k:>2} motion {t['motion']} whirl {t['whirl']:+d}: {cells}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1)
    return 0 if differ == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
