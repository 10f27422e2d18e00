"""ROSS's rub simulation against rotorrub on the bridged model (needs the extra: pip install 'rotorrub[ross]').

The issue's case: ROSS's ``rotor_example_with_damping()`` (33 Timoshenko
elements), rub at node 12, clearance 7.95e-5 m, contact stiffness 1.1e6 N/m,
contact damping 40 N s/m, μ = 0.3, unbalance 5e-4 kg m at node 12, 1200 rpm,
from rest. ROSS ``run_rubbing`` on the full model (Newmark, dt = 1e-4 s) and
pseudo-modal with 12 modes, against rotorrub on the model of
:func:`rotorrub.bridges.ross.reduce_rotor`, over the same number of forcing
periods. Each is run once first (setup: ROSS's caches, Numba's compilation;
reported apart), then timed (median of ``--repeat``); the cost per forcing
period is compared as ratios in the same run. The responses over the second
half of the window are set side by side: contact share, whirl direction, the
radius range at the rub node and the strongest full-spectrum peaks.

    python benchmarks/bench_ross.py [--periods 20] [--repeat 3] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time

import numpy as np

CASE = dict(n=12, distance=7.95e-5, contact_stiffness=1.1e6, contact_damping=40.0, friction_coeff=0.3)
UNBALANCE = dict(node=12, magnitude=5e-4)
SPEED = 1200 * math.pi / 30  # rad/s
DT = 1e-4  # ROSS's time step (its rubbing example's)


def full_spectrum_peaks(z: np.ndarray, dt: float, count: int = 3) -> list[float]:
    """Frequencies [Hz] of the ``count`` strongest local maxima of ``|FFT(z)|`` (signed: + forward)."""
    z = z - z.mean()
    spec = np.abs(np.fft.fftshift(np.fft.fft(z * np.hanning(len(z)))))
    freq = np.fft.fftshift(np.fft.fftfreq(len(z), dt))
    peaks = [i for i in range(1, len(spec) - 1) if spec[i] >= spec[i - 1] and spec[i] > spec[i + 1]]
    peaks.sort(key=lambda i: -spec[i])
    return [float(freq[i]) for i in peaks[:count]]


def node_response(x: np.ndarray, y: np.ndarray, dt: float, clearance: float) -> dict:
    """Contact share, whirl direction, radius range [µm] and peaks [Hz] of a node's orbit (ROSS axes: spin x → y)."""
    r = np.hypot(x, y)
    xd, yd = np.gradient(x, dt), np.gradient(y, dt)
    momentum = float(np.mean(x * yd - y * xd))
    return {
        "contact_share": float(np.mean(r >= clearance)),
        "whirl": "forward" if momentum > 0 else "backward",
        "r_um": [float(r.min() * 1e6), float(r.max() * 1e6)],
        "peaks_hz": full_spectrum_peaks(x + 1j * y, dt),
    }


def run_ross(rotor, periods: int, reduction: dict | None):
    t = np.arange(0.0, periods * 2 * math.pi / SPEED, DT)
    kwargs = {} if reduction is None else {"model_reduction": reduction}
    start = time.perf_counter()
    res = rotor.run_rubbing(**CASE, node=[UNBALANCE["node"]], unbalance_magnitude=[UNBALANCE["magnitude"]],
                            unbalance_phase=[0.0], speed=SPEED, t=t, **kwargs)
    elapsed = time.perf_counter() - start
    yout = np.asarray(res.yout)
    at = 6 * CASE["n"]
    half = len(t) // 2
    return elapsed, node_response(yout[half:, at], yout[half:, at + 1], DT, CASE["distance"])


def run_rotorrub(reduction, periods: int):
    from rotorrub.analysis.pipeline import analyse
    from rotorrub.model.parameters import SimulationSettings
    from rotorrub.solver.simulate import simulate

    settings = SimulationSettings(periods=periods, keep=periods // 2)
    start = time.perf_counter()
    res = simulate(reduction.params, settings)
    elapsed = time.perf_counter() - start
    c, wn = reduction.clearance, reduction.natural_frequency
    summary = analyse(res)
    whirl = float(summary.get("whirl_speed", 0.0) or 0.0)
    return elapsed, {
        "status": res.status,
        "contact_share": float(res.contact_fraction),
        "whirl": "forward" if whirl > 0 else "backward",
        "motion": summary.get("motion"),
        "r_um": [float(res.r_min * c * 1e6), float(res.r_max * c * 1e6)],
        "peaks_hz": [pk["frequency"] * wn / (2 * math.pi) for pk in summary.get("peaks", [])[:3]],
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--periods", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()

    import ross

    from rotorrub.bridges.ross import reduce_rotor

    rotor = ross.rotor_example_with_damping()
    t0 = time.perf_counter()
    reduction = reduce_rotor(rotor, **CASE, node=UNBALANCE["node"], unbalance_magnitude=UNBALANCE["magnitude"],
                             speed=SPEED)
    bridge_s = time.perf_counter() - t0
    print(f"bridged model ({bridge_s:.1f} s, two ROSS modal analyses): {reduction.params}")

    setups, timings, responses = {}, {}, {}
    cases = {"ROSS full (Newmark)": None, "ROSS pseudo-modal 12": {"method": "pseudomodal", "num_modes": 12}}
    for name, red in cases.items():
        setups[name], _ = run_ross(rotor, 1, red)
        runs = [run_ross(rotor, args.periods, red) for _ in range(args.repeat)]
        timings[name] = statistics.median(r[0] for r in runs) / args.periods
        responses[name] = runs[-1][1]
    setups["rotorrub"], _ = run_rotorrub(reduction, 2)  # Numba's compilation (cached on disk after the first run)
    runs = [run_rotorrub(reduction, args.periods) for _ in range(args.repeat)]
    timings["rotorrub"] = statistics.median(r[0] for r in runs) / args.periods
    responses["rotorrub"] = runs[-1][1]

    base = timings["rotorrub"]
    print(f"\n{args.periods} forcing periods at 1200 rpm from rest, median of {args.repeat}; response over the last half\n")
    print("| run | setup [s] | ms / period | × rotorrub | contact share | whirl | r at node 12 [µm] | peaks [Hz] |")
    print("|---|---|---|---|---|---|---|---|")
    for name in timings:
        r = responses[name]
        peaks = ", ".join(f"{f:+.1f}" for f in r["peaks_hz"])
        print(f"| {name} | {setups[name]:.2f} | {1e3 * timings[name]:.2f} | {timings[name] / base:.0f} | "
              f"{100 * r['contact_share']:.0f} % | {r['whirl']} | {r['r_um'][0]:.1f} – {r['r_um'][1]:.1f} | {peaks} |")
    print(f"\nclearance {CASE['distance'] * 1e6:.1f} µm; first critical of the bridged model "
          f"{reduction.first_critical * 30 / math.pi:.0f} rpm")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"periods": args.periods, "repeat": args.repeat, "setup_s": setups,
                       "s_per_period": timings, "responses": responses, "params": reduction.params.to_dict(),
                       "neglected": reduction.neglected}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
