"""Cost of a Lyapunov spectrum per trajectory, relative to a plain run of the same point.

For each operating point (the paper's run length by default: 1000 forcing
periods, the last 200 kept / measured) it times

* a plain run (:func:`rotorrub.solver.simulate.run_point`, 4 states, 64 samples a
  period landed on in the kept window);
* :func:`rotorrub.analysis.lyapunov.lyapunov_spectrum` (4-state transient, then the
  21-state tangent system with a QR every period over the alignment and the
  measuring window), once with one QR a period and once with four; the
  alignment is the adaptive one (a pilot of ``keep // 2`` periods, redone
  from further back when the measured gaps ask for it), so its length is
  reported; ``--fixed-align N`` also times a fixed alignment of N periods
  (100 was the old default) for comparison;
* a SciPy reference of the same tangent integration, ``solve_ivp(DOP853)``
  on :func:`rotorrub.model.field.rub_tangent_rhs` with a QR every period, over a
  short window (``--scipy-periods``) and scaled to the measuring window: what
  the compiled driver saves.

Compile (or cache load) time is reported apart from run time (the first call
of each kind); run times are the best of ``--repeat``. Not a test: run it by hand::

    .venv/bin/python benchmarks/bench_lyapunov.py [--repeat 5] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

POINTS = [  # (speed, e, mu): no contact, backward full rub (Fig. 6), backward full rub (Fig. 9)
    (3.0, 0.494, 0.1),
    (6.9, 0.353, 0.1),
    (4.0, 0.494, 0.1),
]


def scipy_tangent_seconds_per_period(params, settings, periods: int) -> tuple[float, np.ndarray]:
    """Seconds per forcing period of ``solve_ivp(DOP853)`` on the 20-state system, QR every period."""
    from scipy.integrate import solve_ivp

    from rotorrub.model.field import rub_tangent_rhs
    from rotorrub.solver.simulate import run_point

    p = params.pack()
    start_state = run_point(params, settings.replace(keep=1)).y[-1]
    y = np.concatenate([start_state, np.eye(4).ravel(order="F")])
    buf = np.empty(20)

    def f(t, yy):
        rub_tangent_rhs(t, yy, p, buf)
        return buf.copy()

    period = params.forcing_period
    t = settings.periods * period
    logs = np.zeros(4)
    start = time.perf_counter()
    for _ in range(periods):
        sol = solve_ivp(f, (t, t + period), y, method="DOP853", rtol=settings.rtol, atol=settings.atol)
        y = sol.y[:, -1].copy()
        q, r = np.linalg.qr(y[4:].reshape(4, 4, order="F"))
        sign = np.sign(np.diag(r))
        logs += np.log(np.abs(np.diag(r)))
        y[4:] = (q * sign).ravel(order="F")
        t += period
    return (time.perf_counter() - start) / periods, logs / (periods * period)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--periods", type=int, default=1000)
    ap.add_argument("--keep", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scipy-periods", type=int, default=5, help="periods of the SciPy reference (0: skip)")
    ap.add_argument("--fixed-align", type=int, default=100, help="also time this fixed alignment (0: skip)")
    ap.add_argument("--json", type=Path, default=None, help="also write the numbers as JSON")
    ap.add_argument("--no-write", action="store_true", help="do not rewrite benchmarks/RESULTS.md")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from results_table import load_average, markdown_table, write_section

    load_before = load_average()

    from rotorrub import RotorParameters, SimulationSettings
    from rotorrub.analysis.lyapunov import lyapunov_spectrum
    from rotorrub.solver.simulate import run_point

    settings = SimulationSettings(periods=args.periods, keep=args.keep)
    first = RotorParameters(speed=POINTS[0][0], e=POINTS[0][1], mu=POINTS[0][2])
    t0 = time.perf_counter()
    run_point(first, settings.replace(periods=2, keep=1))
    compile_plain = time.perf_counter() - t0
    t0 = time.perf_counter()
    lyapunov_spectrum(first, settings.replace(periods=2, keep=1))
    compile_lyap = time.perf_counter() - t0

    rows = []
    for speed, e, mu in POINTS:
        params = RotorParameters(speed=speed, e=e, mu=mu)
        plain = min(run_point(params, settings).elapsed_s for _ in range(args.repeat))
        results = [lyapunov_spectrum(params, settings) for _ in range(args.repeat)]
        lyap = min(r.elapsed_s for r in results)
        quad = min(lyapunov_spectrum(params, settings, qr_every=0.25).elapsed_s for _ in range(args.repeat))
        res = results[0]
        fixed = None
        if args.fixed_align > 0:
            fixed = min(
                lyapunov_spectrum(params, settings, align_periods=args.fixed_align).elapsed_s for _ in range(args.repeat)
            )
        row = {
            "speed": speed,
            "e": e,
            "mu": mu,
            "plain_s": plain,
            "lyapunov_s": lyap,
            "ratio": lyap / plain,
            "lyapunov_qr4_s": quad,
            "ratio_qr4": quad / plain,
            "align_periods": res.align_periods,
            "ratio_fixed_align": None if fixed is None else fixed / plain,
            "exponents": res.exponents.tolist(),
            "error": res.error.tolist(),
            "sum": float(res.exponents.sum()),
            "divergence_mean": res.divergence_mean,
            "tangent_steps": res.steps,
        }
        if args.scipy_periods > 0:
            per_period, _ = scipy_tangent_seconds_per_period(params, settings, args.scipy_periods)
            measured = res.align_periods + res.periods
            row["scipy_tangent_s_scaled"] = per_period * measured
            row["scipy_over_compiled"] = per_period * measured / lyap
        rows.append(row)

    report = {
        "python": sys.version.split()[0],
        "machine": platform.machine(),
        "processor": platform.processor() or platform.platform(),
        "periods": args.periods,
        "keep": args.keep,
        "compile_or_load_s": {"plain": compile_plain, "lyapunov": compile_lyap},
        "points": rows,
    }
    print(f"compile/load: plain run {compile_plain:.2f} s, lyapunov {compile_lyap:.2f} s")
    print(f"{'speed':>6} {'e':>6} {'mu':>5} {'plain ms':>9} {'lyap ms':>9} {'ratio':>6} {'qr×4':>6}"
          f" {'fixed':>6} {'align':>5} {'max err':>8} {'scipy×':>7}  exponents (sum | <div>)")
    for r in rows:
        exps = " ".join(f"{v:+.5f}" for v in r["exponents"])
        scipy = f"{r['scipy_over_compiled']:7.0f}" if "scipy_over_compiled" in r else "      -"
        print(f"{r['speed']:6.2f} {r['e']:6.3f} {r['mu']:5.2f} {1e3 * r['plain_s']:9.1f} {1e3 * r['lyapunov_s']:9.1f}"
              f" {r['ratio']:6.2f} {r['ratio_qr4']:6.2f} {r['ratio_fixed_align'] or 0:6.2f} {r['align_periods']:5d}"
              f" {max(r['error']):8.1e} {scipy}  {exps}"
              f" ({r['sum']:+.5f} | {r['divergence_mean']:+.5f})")
    if args.json:
        args.json.write_text(json.dumps(report, indent=2))
    if not args.no_write:
        table = markdown_table(
            ["point", "plain run", "Lyapunov", "× plain", "× plain, 4 QR a period",
             f"× plain, {args.fixed_align} periods aligned", "aligned periods", "largest error", "SciPy DOP853 ×"],
            [[f"Ω = {r['speed']}, ê = {r['e']}, μ = {r['mu']}", f"{1e3 * r['plain_s']:.1f} ms",
              f"{1e3 * r['lyapunov_s']:.1f} ms", f"{r['ratio']:.2f}", f"{r['ratio_qr4']:.2f}",
              f"{r['ratio_fixed_align']:.2f}" if r["ratio_fixed_align"] else "–", r["align_periods"],
              f"{max(r['error']):.1e}", f"{r['scipy_over_compiled']:.0f}" if "scipy_over_compiled" in r else "–"]
             for r in rows])
        notes = (f"Best of {args.repeat} wall-clock runs each, {args.periods} periods with the last {args.keep} "
                 "measured, one QR a period unless said; the alignment is the adaptive one. The SciPy column is "
                 f"solve_ivp(DOP853) on the 20-state system over {args.scipy_periods} periods, scaled to the "
                 f"measured periods. Kernels loaded (or compiled) before timing: plain {compile_plain:.2f} s, "
                 f"Lyapunov {compile_lyap:.2f} s in this run.")
        write_section("lyapunov", "Lyapunov spectrum per trajectory", table, notes, load_before=load_before)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
