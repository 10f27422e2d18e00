"""rotorrub's N-DOF rotor against ROSS on the same finite-element rotor (needs the extra: pip install 'rotorrub[ross]').

The issue's case (issue 15): ROSS's ``rotor_example_with_damping()`` (33
Timoshenko elements, 204 dofs) saved with ``Rotor.save`` and read back as a
``kind = "ross"`` model file; rub at node 12 (clearance 7.95e-5 m, contact
stiffness 1.1e6 N/m, no contact damping, μ = 0), unbalance 5e-4 kg m at node
12, phase 0. For each speed (default 1200 rpm, where the steady orbit just
fails to reach the clearance, and 1500 rpm, a steady full-annular rub):

1. the kept natural frequencies (damped, at the speed) against ROSS's ``run_modal``;
2. the linear unbalance response at node 12 against ROSS's ``run_unbalance_response``;
3. ROSS's ``run_rubbing`` (Newmark, its pseudo-modal reduction with
   ``--ross-modes`` modes and the full model) at two time steps, to see its own
   convergence;
4. rotorrub with N = 2, 5, 9, 19 modes, from rest, sampled on ROSS's grid:
   the r range at node 12 over the same window (the last ``--window`` s of
   ``--t-end`` s), its contact share, whirl and peaks;
5. μ = 0.3: rotorrub's friction (opposing the slip of the rotor surface)
   against ROSS's (built from absolute values: ``ross_friction_direction.py``).

rotorrub's modes are lateral modes: the rotor's axial and torsional dofs are
exactly decoupled from the lateral ones and left out of its basis
(docs/ndof.md §2), while ROSS's pseudo-modal basis keeps the lowest modes of
every dof. Its 12 are the rigid axial and torsional modes, the first torsional
one (149.5 Hz) and 9 lateral modes: rotorrub's N = 9 is the same basis (N =
2, 5, 9, 19 are the lateral parts of ROSS's 4, 8, 12, 24). The rotorrub N
that matches ``--ross-modes`` is counted from ROSS's own basis and added to
``--modes``.

ROSS's runs are slow (a Python callback a step): they are cached in
``--cache`` (JSON) and reused when the same case is asked again.

    python benchmarks/bench_ross_compare.py [--speeds 1200 1500] [--t-end 6] [--window 1]
        [--dt 1e-4 5e-5] [--modes 2 5 9 19] [--markdown table.md] [--json out.json]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_ross import node_response  # noqa: E402  (the same response analysis for both codes)

from rotorrub.bridges.ross import unbalance_speed_keyword  # noqa: E402
from rotorrub.model.ndof import NDofRotor  # noqa: E402
from rotorrub.solver.simulate import prepare  # noqa: E402

prepare(NDofRotor)  # its piecewise fields, registered before the first integration below

NODE = 12
CLEARANCE = 7.95e-5
STIFFNESS = 1.1e6
UNBALANCE = 5e-4
RETRY_TOL = 1e-4  # ROSS's Newton tolerance [N] after a failure with its default 1e-6 (contact forces are ~1 N)


def model_table(rotor_file: str, modes: int | None, rpm: float, mu: float) -> dict:
    return {
        "model": {"kind": "ross", "rotor": rotor_file, **({"modes": modes} if modes else {}), "speed": f"{rpm} rpm"},
        "contact": [{"node": NODE, "clearance": f"{CLEARANCE} m", "stiffness": f"{STIFFNESS} N/m", "mu": mu}],
        "unbalance": [{"node": NODE, "value": f"{UNBALANCE} kg*m", "phase": "0 deg"}],
    }


def run_ross(rotor, rpm, modes, dt, t_end, window, mu, tol=None):
    """ROSS's run_rubbing from rest; ``tol``: its Newton tolerance [N] (None: ROSS's 1e-6)."""
    t = np.arange(0.0, t_end + 0.5 * dt, dt)
    kw = {} if modes is None else {"model_reduction": {"num_modes": modes}}
    if tol is not None:
        kw["tol"] = tol
    start = time.perf_counter()
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            res = rotor.run_rubbing(n=NODE, distance=CLEARANCE, contact_stiffness=STIFFNESS, contact_damping=0.0,
                                    friction_coeff=mu, node=[NODE], unbalance_magnitude=[UNBALANCE],
                                    unbalance_phase=[0.0], speed=rpm * math.pi / 30, t=t, **kw)
    except Warning as exc:  # ROSS's Newmark gives up with a Warning raised as an exception
        return {"failed": f"{type(exc).__name__}: {exc}", "elapsed_s": time.perf_counter() - start, "tol": tol}
    elapsed = time.perf_counter() - start
    yout = np.asarray(res.yout)
    at = rotor.number_dof * NODE
    keep = t >= t_end - window - 1e-12
    out = node_response(yout[keep, at], yout[keep, at + 1], dt, CLEARANCE)
    out.update(elapsed_s=elapsed, steps=len(t) - 1, tol=tol)
    return out


def end_state(model, t_end):
    """The state of ``model`` at ``t_end`` [s] from rest."""
    from rotorrub.solver.driver import integrate

    out = np.zeros((1, model.n_states))
    integrate(model.rhs, 0.0, model.x0(), np.array([t_end / model.scales.time_s]), model.pack(), 1e-8, 1e-10, 0.0,
              10**9, out, np.zeros(4, dtype=np.int64))
    return out[0].copy()


def run_ours(model, dt, t_end, window, x0=None):
    """rotorrub from ``x0`` (default rest) to ``t_end`` [s], the node's response over the last ``window`` s."""
    from rotorrub.solver.driver import integrate

    T = model.scales.time_s
    k0 = int(round((t_end - window) / dt))
    t_si = np.arange(k0, int(round(t_end / dt)) + 1) * dt
    out = np.zeros((t_si.size, model.n_states))
    stats = np.zeros(4, dtype=np.int64)
    start = time.perf_counter()
    status, _, _ = integrate(model.rhs, 0.0, model.x0() if x0 is None else x0, t_si / T, model.pack(), 1e-8, 1e-10, 0.0, 10**9, out, stats)
    elapsed = time.perf_counter() - start
    x, y = model.displacement(out, model.contact_dofs[0]).T
    res = node_response(x, y, dt, CLEARANCE)
    res.update(elapsed_s=elapsed, status=int(status), steps=int(stats[0]), evaluations=int(stats[2]))
    return res


def modal_table(model, rotor, rpm):
    w = rpm * math.pi / 30
    with contextlib.redirect_stdout(io.StringIO()):
        modal = rotor.run_modal(w, num_modes=2 * model.n_modes + 8)
    ross_wd = np.sort(np.asarray(modal.wd)) / (2 * math.pi)
    rows = []
    for row in model.modal_report()["eigenvalues"]:
        f = row["frequency_hz"]
        k = int(np.argmin(np.abs(ross_wd - f)))
        rows.append({"ours_hz": f, "ross_hz": float(ross_wd[k]), "error": (f - ross_wd[k]) / ross_wd[k],
                     "full_hz": row["full_frequency_hz"]})
    return rows


def lateral_modes_in_ross_basis(model, rotor, rpm, ross_modes: int) -> int:
    """How many of the ``ross_modes`` columns of ROSS's pseudo-modal basis are lateral (rotorrub's matching N)."""
    from ross.model_reduction import ModelReduction

    psi = np.asarray(ModelReduction(rotor=rotor, speed=rpm * math.pi / 30, method="pseudomodal",
                                    num_modes=ross_modes).transf_matrix)
    lateral = np.setdiff1d(np.arange(psi.shape[0]), np.asarray(model.basis.dropped, dtype=int))
    return int(np.count_nonzero(np.sum(psi[lateral] ** 2, axis=0) > 0.5 * np.sum(psi**2, axis=0)))


def linear_response(models, rotor, rpm):
    w = rpm * math.pi / 30
    with contextlib.redirect_stdout(io.StringIO()):
        res = rotor.run_unbalance_response(node=[NODE], unbalance_magnitude=[UNBALANCE], unbalance_phase=[0.0],
                                           **{unbalance_speed_keyword(rotor.run_unbalance_response): [w]})
    at = rotor.number_dof * NODE
    ross_amp = np.abs(np.asarray(res.forced_resp)[at:at + 2, 0])
    out = {"ross_um": (ross_amp * 1e6).tolist()}
    for name, model in models.items():
        amp = np.abs(model.unbalance_response(model.contact_dofs[0], w * model.scales.time_s))
        out[f"{name}_um"] = (amp * 1e6).tolist()
        out[f"{name}_error"] = float(np.max(np.abs(amp - ross_amp) / ross_amp))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=float, nargs="+", default=[1200.0, 1500.0])
    parser.add_argument("--t-end", type=float, default=6.0)
    parser.add_argument("--window", type=float, default=1.0)
    parser.add_argument("--dt", type=float, nargs="+", default=[1e-4, 5e-5, 2.5e-5])
    parser.add_argument("--full-dt", type=float, nargs="+", default=[1e-4])
    parser.add_argument("--modes", type=int, nargs="+", default=[2, 5, 9, 19], help="rotorrub's (lateral) modes")
    parser.add_argument("--ross-modes", type=int, default=12, help="ROSS's pseudo-modal modes (every dof)")
    parser.add_argument("--mu", type=float, default=0.3, help="the friction case (at the first speed)")
    parser.add_argument("--cache", default="ross_cache.json")
    parser.add_argument("--cached-only", action="store_true", help="ROSS cases not in --cache are left out")
    parser.add_argument("--markdown", default=None)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    warnings.filterwarnings("ignore", category=UserWarning)

    import ross

    from rotorrub.model.ndof import from_table

    rotor = ross.rotor_example_with_damping()
    tmp = Path(tempfile.mkdtemp())
    rotor.save(tmp / "rotor.toml")
    cache_path = Path(args.cache)
    cache = json.loads(cache_path.read_text()) if cache_path.is_file() else {}

    def ross_case(rpm, modes, dt, mu, tol=None):
        key = f"{rpm:g} rpm, modes {modes}, dt {dt:g}, mu {mu:g}, t_end {args.t_end:g}, window {args.window:g}"
        key += "" if tol is None else f", tol {tol:g}"
        if key not in cache and args.cached_only:
            return {"failed": "not run (--cached-only)", "elapsed_s": 0.0}
        if key not in cache:
            print(f"ROSS: {key} …", flush=True)
            cache[key] = run_ross(rotor, rpm, modes, dt, args.t_end, args.window, mu, tol)
            cache_path.write_text(json.dumps(cache, indent=1))
        if "failed" in cache[key] and tol is None:
            print(f"  {cache[key]['failed']}: again with Newton tolerance {RETRY_TOL:g} N", flush=True)
            return ross_case(rpm, modes, dt, mu, RETRY_TOL)
        return cache[key]

    lines: list[str] = []
    say = lambda s="": (print(s), lines.append(s))  # noqa: E731
    report: dict = {"speeds": {}, "args": vars(args)}
    dt0 = args.dt[0]
    # compile once (Numba), reported apart
    warm = from_table(model_table("rotor.toml", 4, args.speeds[0], 0.0), tmp)
    t0 = time.perf_counter()
    run_ours(warm, dt0, 0.01, 0.01)
    say(f"compile (first call of the integrator for the N-DOF field): {time.perf_counter() - t0:.1f} s\n")

    same = lateral_modes_in_ross_basis(warm, rotor, args.speeds[0], args.ross_modes)
    say(f"ROSS's pseudo-modal basis of {args.ross_modes}: {same} lateral modes (rotorrub's N = {same}) and "
        f"{args.ross_modes - same} axial/torsional ones\n")
    modes = sorted(set(args.modes) | {same})
    for rpm in args.speeds:
        models = {f"N={n}": from_table(model_table("rotor.toml", n, rpm, 0.0), tmp) for n in modes}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            models_lin = dict(models, all=from_table(model_table("rotor.toml", None, rpm, 0.0), tmp))
        ref = models[f"N={same}"]
        entry = {"modal": modal_table(ref, rotor, rpm), "linear": linear_response(models_lin, rotor, rpm)}
        say(f"### {rpm:g} rpm\n")
        say(f"Kept modes (N = {same}), damped natural frequencies at {rpm:g} rpm: rotorrub vs ROSS run_modal")
        say("")
        say("| rotorrub [Hz] | ROSS [Hz] | error |")
        say("|---|---|---|")
        for row in entry["modal"]:
            say(f"| {row['ours_hz']:.3f} | {row['ross_hz']:.3f} | {100 * row['error']:+.3f} % |")
        lin = entry["linear"]
        say("")
        say(f"Linear unbalance response at node {NODE} (|x|, |y| µm): ROSS {lin['ross_um'][0]:.2f}, "
            f"{lin['ross_um'][1]:.2f}; " + "; ".join(
                f"{k} {lin[f'{k}_um'][0]:.2f}, {lin[f'{k}_um'][1]:.2f} ({100 * lin[f'{k}_error']:.3f} %)"
                for k in models_lin))
        say("")
        say(f"r at node {NODE} over t = {args.t_end - args.window:g} … {args.t_end:g} s from rest, μ = 0 "
            f"(clearance {CLEARANCE * 1e6:.1f} µm)")
        say("")
        say("| run | dt [s] | r min [µm] | r max [µm] | contact share | whirl | peaks [Hz] | wall [s] |")
        say("|---|---|---|---|---|---|---|---|")
        rows = {}
        for dt in args.dt:
            rows[f"ROSS pseudo-modal {args.ross_modes}, dt {dt:g}"] = (dt, ross_case(rpm, args.ross_modes, dt, 0.0))
        for dt in args.full_dt:
            rows[f"ROSS full, dt {dt:g}"] = (dt, ross_case(rpm, None, dt, 0.0))
        for name, model in models.items():
            rows[f"rotorrub {name}"] = (dt0, run_ours(model, dt0, args.t_end, args.window))
        for name, (dt, r) in rows.items():
            if "failed" in r:
                if "not run" not in r["failed"]:
                    say(f"| {name} | {dt:g} | failed: {r['failed']} | | | | | {r['elapsed_s']:.1f} |")
                continue
            if r.get("tol") is not None:
                name = f"{name} (Newton tol {r['tol']:g} N)"
            peaks = ", ".join(f"{f:+.1f}" for f in r["peaks_hz"][:2])
            say(f"| {name} | {dt:g} | {r['r_um'][0]:.2f} | {r['r_um'][1]:.2f} | {100 * r['contact_share']:.0f} % | "
                f"{r['whirl']} | {peaks} | {r['elapsed_s']:.1f} |")
        ours = rows[f"rotorrub N={same}"][1]["r_um"]
        say("")
        for name, (dt, r) in rows.items():
            if name.startswith("ROSS") and "failed" not in r:
                d = [(a - b) / b for a, b in zip(ours, r["r_um"])]
                say(f"- rotorrub N={same} vs {name}: r min {100 * d[0]:+.2f} %, r max {100 * d[1]:+.2f} %")
        say("")
        entry["runs"] = {k: v[1] for k, v in rows.items()}
        report["speeds"][f"{rpm:g}"] = entry

    say(f"### μ = {args.mu:g} (ramp law, v_min = 0.01 clearance·ω1; ROSS: its abs()-based friction)\n")
    say("| speed [rpm] | run | dt [s] | r min [µm] | r max [µm] | contact share | whirl | peaks [Hz] |")
    say("|---|---|---|---|---|---|---|---|")
    fr = {}
    top = max(args.speeds)
    start_state = None
    for rpm in sorted(args.speeds, reverse=True):
        for dt in args.dt:
            fr[f"{rpm:g} rpm: ROSS pseudo-modal {args.ross_modes}"] = (dt, ross_case(rpm, args.ross_modes, dt, args.mu))
            row = fr.pop(f"{rpm:g} rpm: ROSS pseudo-modal {args.ross_modes}")
            fr[f"{rpm:g} rpm: ROSS pseudo-modal {args.ross_modes}, dt {dt:g}"] = row
        model = from_table(model_table("rotor.toml", same, rpm, args.mu), tmp)
        fr[f"{rpm:g} rpm: rotorrub N={same}, from rest"] = (dt0, run_ours(model, dt0, args.t_end, args.window))
        if rpm == top:
            start_state = end_state(model, args.t_end)
        else:  # the branch the highest speed reaches from rest, followed down: does it coexist here?
            fr[f"{rpm:g} rpm: rotorrub N={same}, from the {top:g} rpm state"] = (
                dt0, run_ours(model, dt0, args.t_end, args.window, start_state))
    for name, (dt, r) in fr.items():
        if "failed" in r:
            if "not run" not in r["failed"]:
                say(f"| {name.split(':')[0]} | {name.split(': ', 1)[1]} | {dt:g} | failed: {r['failed']} | | | | |")
            continue
        peaks = ", ".join(f"{f:+.1f}" for f in r["peaks_hz"][:2])
        rpm_s, run = name.split(": ", 1)
        say(f"| {rpm_s} | {run} | {dt:g} | {r['r_um'][0]:.2f} | {r['r_um'][1]:.2f} | {100 * r['contact_share']:.0f} % | "
            f"{r['whirl']} | {peaks} |")
    report["friction"] = {k: v[1] for k, v in fr.items()}
    if args.markdown:
        Path(args.markdown).write_text("\n".join(lines) + "\n", encoding="utf-8")
    if args.json:
        Path(args.json).write_text(json.dumps(report, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
