"""Benchmark: rotorrub's compiled integrator against SciPy's solve_ivp(RK45), in one run.

For each operating point (mu = 0.1, the model defaults otherwise; from rest,
1000 forcing periods, the last 200 kept at 64 samples a period, rtol 1e-8,
atol 1e-10 — the defaults of :class:`rotorrub.model.parameters.SimulationSettings`):

* rotorrub: :func:`rotorrub.solver.integrator.integrate` on :func:`rotorrub.model.field.rub_rhs`,
  the call :func:`rotorrub.solver.simulate.simulate` makes, timed over ``--repeats``
  runs after a warm-up (median reported, min alongside);
* SciPy: ``solve_ivp(rhs_reference, method=RK45, rtol, atol, t_eval=<the same
  sample times>)`` on the pure-Python field :func:`rotorrub.model.field.rhs_reference`,
  once (RK45 subclassed only to count its accepted steps; rejected steps follow
  from ``nfev = 2 + 6·(accepted + rejected)``).

It prints a table (times, speed ratio, accepted/rejected steps of both, ns per
accepted step), the median ratio over the points, physics checks (kept-window
radius range), an accuracy check against SciPy DOP853 at rtol 1e-12 over a
shorter run, and the Numba compile time measured apart from run time: a fresh
subprocess with ``NUMBA_CACHE_DIR`` pointing to an empty folder times import
and first call (compilation), a second one with the same folder shows that
the compiled code is loaded from the cache, not compiled again.

Run unattended (about a minute or two)::

    python benchmarks/bench_integrator.py [--json results.json] [--repeats 5]

Times are wall clock (``time.perf_counter``); on a shared machine quote the
medians. This is a benchmark, not a test: it asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time

import numpy as np

POINTS = [(3.0, 0.494), (3.39, 0.353), (6.9, 0.353), (4.0, 0.494)]
MU = 0.1
RTOL, ATOL = 1e-8, 1e-10
PERIODS, KEEP, SAMPLES = 1000, 200, 64
ACCURACY_PERIODS = 50


def trajectory_inputs(speed: float, e: float):
    """Parameters and sample times exactly as :func:`rotorrub.solver.simulate.run_point` builds them."""
    from rotorrub.model.parameters import RotorParameters
    from rotorrub.solver.simulate import sample_times

    params = RotorParameters(speed=speed, e=e, mu=MU)
    first = (PERIODS - KEEP) * SAMPLES + 1
    t_samples = sample_times(params, first, KEEP * SAMPLES, SAMPLES)
    return params, t_samples


def run_rotorrub(params, t_samples, rtol=RTOL, atol=ATOL, cpu=None):
    """One trajectory from rest; returns (seconds, samples, stats[steps, rejected, evals, events], status).

    ``cpu``, a list, receives the process CPU seconds of the call (steadier than wall time on a shared machine).
    """
    from rotorrub.solver.integrator import integrate
    from rotorrub.model.field import rub_rhs

    out = np.zeros((t_samples.size, 4))
    stats = np.zeros(4, dtype=np.int64)
    p = params.pack()
    start, cpu_start = time.perf_counter(), time.process_time()
    status, _, _ = integrate(rub_rhs, 0.0, np.zeros(4), t_samples, p, rtol, atol, 0.0, 50_000_000, out, stats)
    elapsed = time.perf_counter() - start
    if cpu is not None:
        cpu.append(time.process_time() - cpu_start)
    return elapsed, out, stats, status


def run_scipy(params, t_samples, method="RK45", rtol=RTOL, atol=ATOL):
    """solve_ivp on the pure-Python field; returns (seconds, samples, nfev, accepted, rejected, status)."""
    from scipy.integrate import solve_ivp
    from scipy.integrate._ivp.rk import DOP853, RK45

    from rotorrub.model.field import rhs_reference

    base = {"RK45": RK45, "DOP853": DOP853}[method]
    solvers = []

    class Counting(base):  # the same solver; counts the calls of _step_impl that succeed
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.accepted = 0
            solvers.append(self)

        def _step_impl(self):
            result = super()._step_impl()
            if result[0]:
                self.accepted += 1
            return result

    start = time.perf_counter()
    sol = solve_ivp(
        lambda t, y: rhs_reference(t, y, params),
        (0.0, float(t_samples[-1])),
        np.zeros(4),
        method=Counting,
        rtol=rtol,
        atol=atol,
        t_eval=t_samples,
    )
    elapsed = time.perf_counter() - start
    accepted = solvers[0].accepted
    stages = 6 if method == "RK45" else 12
    rejected = (sol.nfev - 2 - stages * accepted) // stages
    return elapsed, sol.y.T, sol.nfev, accepted, rejected, sol.status


_CHILD = textwrap.dedent(
    """
    import json, time
    t0 = time.perf_counter()
    import numpy as np
    from rotorrub.solver.integrator import integrate
    from rotorrub.model.field import rub_rhs
    from rotorrub.model.parameters import RotorParameters
    t1 = time.perf_counter()
    p = RotorParameters(speed=6.9, e=0.353, mu=0.1).pack()
    def call():
        out = np.zeros((1, 4)); stats = np.zeros(4, dtype=np.int64)
        integrate(rub_rhs, 0.0, np.zeros(4), np.array([20.0]), p, 1e-8, 1e-10, 0.0, 10**6, out, stats)
    call()
    t2 = time.perf_counter()
    call()
    t3 = time.perf_counter()
    print(json.dumps({"import_s": t1 - t0, "first_call_s": t2 - t1, "second_call_s": t3 - t2}))
    """
)


def compile_times() -> dict:
    """Import and first-call times in two fresh processes sharing one empty NUMBA_CACHE_DIR."""
    with tempfile.TemporaryDirectory(prefix="rotorrub-numba-cache-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        runs = []
        for _ in range(2):
            done = subprocess.run([sys.executable, "-c", _CHILD], env=env, capture_output=True, text=True, check=True)
            runs.append(json.loads(done.stdout.strip().splitlines()[-1]))
    cold, warm = runs
    return {
        "cold": cold,
        "warm": warm,
        "compile_s": cold["first_call_s"] - cold["second_call_s"],
        "cache_load_s": warm["first_call_s"] - warm["second_call_s"],
    }


def accuracy(speed: float, e: float) -> dict:
    """Max relative deviation of our samples from SciPy DOP853 at rtol 1e-12 over a shorter run."""
    from rotorrub.model.parameters import RotorParameters
    from rotorrub.solver.simulate import sample_times

    params = RotorParameters(speed=speed, e=e, mu=MU)
    t_samples = sample_times(params, (ACCURACY_PERIODS - 10) * SAMPLES + 1, 10 * SAMPLES, SAMPLES)
    _, ours, _, status = run_rotorrub(params, t_samples)
    _, ref, _, _, _, _ = run_scipy(params, t_samples, method="DOP853", rtol=1e-12, atol=1e-14)
    scale = float(np.max(np.abs(ref)))
    return {
        "periods": ACCURACY_PERIODS,
        "status": int(status),
        "max_rel_deviation": float(np.max(np.abs(ours - ref)) / scale),
        "final_rel_deviation": float(np.max(np.abs(ours[-1] - ref[-1])) / scale),
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", help="write the results to this JSON file")
    parser.add_argument("--repeats", type=int, default=5, help="timed rotorrub runs per point (median reported)")
    parser.add_argument("--no-compile", action="store_true", help="skip the compile-time subprocesses")
    parser.add_argument("--no-write", action="store_true", help="do not rewrite benchmarks/RESULTS.md")
    args = parser.parse_args(argv)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from results_table import load_average, markdown_table, write_section

    load_before = load_average()

    import numba
    import scipy

    print(f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}, numba {numba.__version__}")
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    print(f"mu={MU}, from rest, {PERIODS} periods, last {KEEP} kept at {SAMPLES}/period, rtol={RTOL:g}, atol={ATOL:g}\n")

    results = {"settings": {"mu": MU, "rtol": RTOL, "atol": ATOL, "periods": PERIODS, "keep": KEEP,
                            "samples_per_period": SAMPLES, "repeats": args.repeats},
               "environment": {"python": platform.python_version(), "numpy": np.__version__,
                               "scipy": scipy.__version__, "numba": numba.__version__,
                               "cpus": os.cpu_count(), "machine": platform.machine()},
               "points": []}

    if not args.no_compile:
        ct = compile_times()
        results["compile"] = ct
        print(
            f"Numba compile (fresh process, empty cache): import {ct['cold']['import_s']:.2f} s, "
            f"first call {ct['cold']['first_call_s']:.2f} s, compile ≈ {ct['compile_s']:.2f} s"
        )
        print(
            f"second process, same cache:               import {ct['warm']['import_s']:.2f} s, "
            f"first call {ct['warm']['first_call_s']:.3f} s (loaded from cache, not compiled)\n"
        )

    # warm-up: compile (or load) in this process before timing
    params, t_samples = trajectory_inputs(*POINTS[0])
    run_rotorrub(params, t_samples[:1])

    header = (
        f"{'point':>16} | {'rotorrub s':>10} {'(min)':>7} | {'SciPy s':>7} | {'ratio':>6} | "
        f"{'ours acc/rej':>13} {'events':>6} {'ns/acc':>6} | {'SciPy acc/rej':>13} {'ns/acc':>7} | r range"
    )
    print(header)
    print("-" * len(header))
    for speed, e in POINTS:
        params, t_samples = trajectory_inputs(speed, e)
        times, cpu = [], []
        for _ in range(args.repeats):
            elapsed, out, stats, status = run_rotorrub(params, t_samples, cpu=cpu)
            times.append(elapsed)
        median = statistics.median(times)
        s_time, s_out, s_nfev, s_acc, s_rej, s_status = run_scipy(params, t_samples)
        r = np.hypot(out[:, 0], out[:, 1])
        point = {
            "speed": speed, "e": e, "status": int(status),
            "rotorrub_s_median": median, "rotorrub_s_min": min(times), "rotorrub_s_all": times,
            "rotorrub_cpu_s_median": statistics.median(cpu), "rotorrub_cpu_s_min": min(cpu),
            "accepted": int(stats[0]), "rejected": int(stats[1]), "evaluations": int(stats[2]),
            "events": int(stats[3]),
            "ns_per_accepted_step": median / stats[0] * 1e9,
            "scipy_s": s_time, "scipy_status": int(s_status), "scipy_nfev": int(s_nfev),
            "scipy_accepted": int(s_acc), "scipy_rejected": int(s_rej),
            "scipy_ns_per_accepted_step": s_time / s_acc * 1e9,
            "ratio": s_time / median,
            "r_min": float(r.min()), "r_max": float(r.max()),
            "final_state": out[-1].tolist(), "scipy_final_state": s_out[-1].tolist(),
        }
        results["points"].append(point)
        print(
            f"{f'Ω={speed} e={e}':>16} | {median:10.4f} {min(times):7.4f} | {s_time:7.2f} | {point['ratio']:6.0f} | "
            f"{stats[0]:>6}/{stats[1]:<6} {stats[3]:>6} {point['ns_per_accepted_step']:6.0f} | "
            f"{s_acc:>6}/{s_rej:<6} {point['scipy_ns_per_accepted_step']:7.0f} | {r.min():.4f}–{r.max():.4f}"
        )
    ratios = [pt["ratio"] for pt in results["points"]]
    results["median_ratio"] = statistics.median(ratios)
    print(f"\nmedian speed ratio over the points: {results['median_ratio']:.0f}×  (min {min(ratios):.0f}×, max {max(ratios):.0f}×)")
    results["rotorrub_cpu_s_min_total"] = sum(pt["rotorrub_cpu_s_min"] for pt in results["points"])
    print(f"rotorrub CPU time, sum over the points of the fastest run: {results['rotorrub_cpu_s_min_total'] * 1e3:.1f} ms")
    print("(ours: evaluations include the located switching events; SciPy RK45 steps across the kinks)")

    print(f"\naccuracy: samples of the last 10 of {ACCURACY_PERIODS} periods vs SciPy DOP853 rtol 1e-12, atol 1e-14")
    results["accuracy"] = []
    for speed, e in POINTS:
        acc = accuracy(speed, e)
        acc.update(speed=speed, e=e)
        results["accuracy"].append(acc)
        print(f"{f'Ω={speed} e={e}':>16} | max |Δy|/max|y| = {acc['max_rel_deviation']:.2e}, at the end {acc['final_rel_deviation']:.2e}")

    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
        print(f"\nwrote {args.json}")
    if not args.no_write:
        write_section("integrator", "Single trajectory against SciPy", _table(results), _notes(results, args),
                      load_before=load_before)
    return 0


_KIND = {(3.0, 0.494): "no contact", (3.39, 0.353): "no contact", (6.9, 0.353): "backward whirl",
         (4.0, 0.494): "backward whirl"}


def _table(results: dict) -> str:
    from results_table import markdown_table

    rows = []
    for pt in results["points"]:
        kind = _KIND.get((pt["speed"], pt["e"]), "")
        rows.append([f"Ω = {pt['speed']}, ê = {pt['e']}" + (f" ({kind})" if kind else ""),
                     f"{pt['rotorrub_s_median'] * 1e3:.1f} ms", f"{pt['rotorrub_cpu_s_min'] * 1e3:.1f} ms",
                     f"{pt['scipy_s']:.2f} s", f"{pt['ratio']:.0f}×",
                     f"{pt['accepted']} / {pt['rejected']}", f"{pt['ns_per_accepted_step']:.0f}"])
    return markdown_table(["point", "rotorrub (median wall)", "rotorrub (best CPU)", "SciPy RK45", "ratio",
                           "accepted / rejected steps", "ns per accepted step"], rows)


def _notes(results: dict, args) -> str:
    ratios = [pt["ratio"] for pt in results["points"]]
    acc = results["accuracy"]
    lines = [f"Median ratio {results['median_ratio']:.0f}× (min {min(ratios):.0f}×, max {max(ratios):.0f}×), "
             f"rotorrub median of {args.repeats} runs against one SciPy run, in the same process; "
             f"rotorrub CPU, sum of the best runs: {results['rotorrub_cpu_s_min_total'] * 1e3:.1f} ms. "
             f"{PERIODS} periods from rest, the last {KEEP} kept at {SAMPLES} a period, rtol {RTOL:g}, atol {ATOL:g}, "
             f"μ = {MU}.",
             f"Accuracy against SciPy DOP853 at rtol 1e-12 over {ACCURACY_PERIODS} periods: largest relative "
             f"deviation {min(a['max_rel_deviation'] for a in acc):.1e} to {max(a['max_rel_deviation'] for a in acc):.1e}."]
    if "compile" in results:
        ct = results["compile"]
        lines.append(f"Fresh process, empty cache: first call {ct['cold']['first_call_s']:.1f} s (compiling the "
                     f"trajectory kernels); a second process on that cache: {ct['warm']['first_call_s']:.2f} s "
                     "(loaded, not compiled).")
    return "\n\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
