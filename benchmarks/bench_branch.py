"""Cost of a continued branch against a continued-down sweep over the same speeds (issue 10).

For each case it times, in the same run,

* a whole branch over Ω 8 → 1 (:func:`rotorrub.continuation.continue_branch`):
  the backward-whirl periodic orbit started from the run at Ω = 8 (shooting,
  Floquet multipliers, event location), and the synchronous-whirl equilibrium
  branch;
* a continued-down sweep over exactly the branch's speeds (the same number of
  points): each speed integrated for the paper's 1000 forcing periods from the
  last state of the previous one (:func:`rotorrub.solver.simulate.run_point`,
  the core of the ``continue-down`` study strategy, without the store and the
  analyses, so the sweep's cost is a lower bound).

Compile (or cache load) time is the first call of each kind, reported apart;
run times are medians of ``--repeat``, branch and sweep interleaved so that
both see the same load of a shared machine, in wall and in CPU time. Target:
the branch at least 20× cheaper.
Not a test: run it by hand::

    .venv/bin/python benchmarks/bench_branch.py [--repeat 3] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import numpy as np

CASES = [  # (label, start, e, mu, start speed, end speed)
    ("backward whirl (orbit)", "orbit", 0.353, 0.1, 8.0, 1.0),
    ("synchronous whirl (equilibrium)", "synchronous", 0.494, 0.1, 1.0, 8.0),
]


def _branch(start, e, mu, s0, s1, max_points=2000):
    from rotorrub.continuation import continue_branch
    from rotorrub.model.parameters import RotorParameters

    return continue_branch(RotorParameters(speed=s0, e=e, mu=mu), start=start, vary="speed", to=s1, max_points=max_points)


def _sweep(speeds, e, mu):
    from rotorrub.model.parameters import RotorParameters, SimulationSettings
    from rotorrub.solver.simulate import run_point

    settings = SimulationSettings()
    x = None
    for speed in speeds:
        res = run_point(RotorParameters(speed=float(speed), e=e, mu=mu), settings, x)
        x = res.final_state
    return x


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)

    t0 = time.perf_counter()
    _branch("orbit", 0.353, 0.1, 8.0, 7.9, max_points=3)
    _branch("synchronous", 0.494, 0.1, 1.0, 1.1, max_points=3)
    _sweep([8.0], 0.353, 0.1)
    compile_s = time.perf_counter() - t0

    results = {"compile_or_cache_load_s": compile_s, "machine": platform.processor() or platform.machine(), "cases": []}
    print(f"compile / cache load (first calls): {compile_s:.2f} s")
    for label, start, e, mu, s0, s1 in CASES:
        wall = {"branch": [], "sweep": []}
        cpu = {"branch": [], "sweep": []}
        branch = _branch(start, e, mu, s0, s1)
        speeds = np.sort(np.unique(branch.values))
        if s1 < s0:
            speeds = speeds[::-1]
        # interleaved, so that both see the same load of a shared machine; CPU time beside wall time
        for _ in range(args.repeat):
            for kind, call in (("branch", lambda: _branch(start, e, mu, s0, s1)), ("sweep", lambda: _sweep(speeds, e, mu))):
                t, c = time.perf_counter(), time.process_time()
                call()
                wall[kind].append(time.perf_counter() - t)
                cpu[kind].append(time.process_time() - c)
        b, s = statistics.median(wall["branch"]), statistics.median(wall["sweep"])
        bc, sc = statistics.median(cpu["branch"]), statistics.median(cpu["sweep"])
        case = {
            "case": label, "e": e, "mu": mu, "from": s0, "to": s1, "status": branch.status, "reason": branch.reason,
            "points": len(branch.points), "special": [(sp.type, round(sp.value, 6)) for sp in branch.special],
            "branch_s_median": b, "sweep_s_median": s, "ratio": s / b,
            "branch_cpu_s_median": bc, "sweep_cpu_s_median": sc, "ratio_cpu": sc / bc, "wall_s": wall, "cpu_s": cpu,
        }
        results["cases"].append(case)
        print(f"{label:<34} {len(branch.points):4d} points  branch {b:7.3f} s   continued-down sweep {s:7.2f} s"
              f"   ratio {s / b:6.1f}x (CPU time: {sc / bc:6.1f}x)   ({branch.status}: {branch.reason})")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
    return results


if __name__ == "__main__":
    main()
