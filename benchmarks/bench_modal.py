"""Cost of the N-DOF rotor per forcing period against the number of kept modes, beside ROSS's pseudo-modal run_rubbing.

The issue's case (issue 15; ``bench_ross_compare.py``): ROSS's
``rotor_example_with_damping()`` read as a ``kind = "ross"`` model file, rub at
node 12, 1200 rpm, from rest, μ = ``--mu``. For each N, rotorrub integrates
``--periods`` forcing periods (rtol 1e-8, atol 1e-10, 64 samples a period)
and ROSS's ``run_rubbing`` with ``model_reduction={"num_modes": N}`` (Newmark,
dt = 1e-4 s, its rubbing example's) ``--ross-periods`` periods, in the same
run; the cost per period is their ratio. Compilation (the first call of the
integrator for the N-DOF field in this process; Numba caches it on disk) is
reported apart, and so are the steps and the cost per step over N², which
should not grow (O(N²) an evaluation, no Python in the inner loop).

rotorrub's N counts lateral modes (the rotor's axial and torsional dofs are
exactly decoupled and left out, docs/ndof.md §2), ROSS's every dof's: the same
N is a larger lateral basis in rotorrub (ROSS's 12 are rotorrub's 9 and three
axial/torsional modes). A model whose kept modes do not move node 12 is
refused (its reason is printed).

    python benchmarks/bench_modal.py [--modes 2 4 8 12 24 40] [--periods 200] [--ross-periods 4] [--json out.json]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from rotorrub.model.ndof import NDofRotor  # noqa: E402
from rotorrub.solver.simulate import prepare  # noqa: E402

prepare(NDofRotor)  # its piecewise fields, registered before the first integration below

RPM = 1200.0
DT_ROSS = 1e-4


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--modes", type=int, nargs="+", default=[2, 4, 8, 12, 24, 40])
    parser.add_argument("--periods", type=int, default=200)
    parser.add_argument("--ross-periods", type=int, default=4)
    parser.add_argument("--mu", type=float, default=0.0)
    parser.add_argument("--no-ross", action="store_true")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    warnings.filterwarnings("ignore", category=UserWarning)

    import ross

    from rotorrub.model.ndof import from_table
    from rotorrub.model.parameters import ParameterError
    from rotorrub.solver.driver import integrate

    rotor = ross.rotor_example_with_damping()
    tmp = Path(tempfile.mkdtemp())
    rotor.save(tmp / "rotor.toml")

    def table(n):
        return {"model": {"kind": "ross", "rotor": "rotor.toml", "modes": n, "speed": f"{RPM} rpm"},
                "contact": [{"node": 12, "clearance": "7.95e-5 m", "stiffness": "1.1e6 N/m", "mu": args.mu}],
                "unbalance": [{"node": 12, "value": "5e-4 kg*m"}]}

    def ours(model, periods):
        spp = 64
        t = np.arange(1, periods * spp + 1) / spp * model.forcing_period
        out = np.zeros((t.size, model.n_states))
        stats = np.zeros(4, dtype=np.int64)
        start = time.perf_counter()
        status, _, _ = integrate(model.rhs, 0.0, model.x0(), t, model.pack(), 1e-8, 1e-10, 0.0, 10**9, out, stats)
        return time.perf_counter() - start, int(status), int(stats[0]), int(stats[2])

    rows = []
    compile_s = None
    for n in args.modes:
        try:
            model = from_table(table(n), tmp)
        except ParameterError as exc:
            rows.append({"modes": n, "refused": str(exc)})
            print(f"N = {n}: refused: {exc}")
            continue
        if compile_s is None:
            compile_s = ours(model, 1)[0]
        elapsed, status, steps, evals = ours(model, args.periods)
        row = {"modes": n, "states": model.n_states, "status": status, "s_per_period": elapsed / args.periods,
               "steps_per_period": steps / args.periods, "ns_per_step": 1e9 * elapsed / max(steps, 1),
               "evals_per_step": evals / max(steps, 1)}
        row["ns_per_step_per_N2"] = row["ns_per_step"] / n**2
        if not args.no_ross:
            t = np.arange(0.0, args.ross_periods * 60.0 / RPM + 0.5 * DT_ROSS, DT_ROSS)
            start = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()):
                rotor.run_rubbing(n=12, distance=7.95e-5, contact_stiffness=1.1e6, contact_damping=0.0,
                                  friction_coeff=args.mu, node=[12], unbalance_magnitude=[5e-4], unbalance_phase=[0.0],
                                  speed=RPM * math.pi / 30, t=t, model_reduction={"num_modes": n})
            row["ross_s_per_period"] = (time.perf_counter() - start) / args.ross_periods
            row["ratio"] = row["ross_s_per_period"] / row["s_per_period"]
        rows.append(row)
        print(json.dumps(row), flush=True)

    print(f"\ncompile (first call in this process): {compile_s:.2f} s; {RPM:g} rpm, μ = {args.mu:g}, from rest; "
          f"rotorrub {args.periods} periods, ROSS {args.ross_periods} periods (dt {DT_ROSS:g} s)\n")
    print("| N | states | rotorrub ms / period | steps / period | ns / step | ns / step / N² | ROSS ms / period | ROSS / rotorrub |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        if "refused" in r:
            print(f"| {r['modes']} | – | refused: the kept modes do not move node 12 | | | | | |")
            continue
        ross_ms = f"{1e3 * r['ross_s_per_period']:.0f}" if "ross_s_per_period" in r else "–"
        ratio = f"{r['ratio']:.0f}×" if "ratio" in r else "–"
        print(f"| {r['modes']} | {r['states']} | {1e3 * r['s_per_period']:.3f} | {r['steps_per_period']:.0f} | "
              f"{r['ns_per_step']:.0f} | {r['ns_per_step_per_N2']:.1f} | {ross_ms} | {ratio} |")
    if args.json:
        Path(args.json).write_text(json.dumps({"compile_s": compile_s, "rows": rows, "args": vars(args)}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
