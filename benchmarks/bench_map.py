"""``rotorrub map`` against a sweep grid from rest over the same box (docs/maps.md §5).

Computes the map (Ω 1..8 step 0.05 × μ 0..0.3 step 0.01 at ê = 0.353 by default)
and a 41 × 31 grid of runs from rest (1000 periods, the last 200 classified by
:func:`rotorrub.analysis.motion.classify_motion`), then counts the sweep cells
whose motion is one of the map's stable classes at the nearest map cell, and
checks every other cell: within one sweep cell of a continued curve, or in a
map cell marked coexistence. Wall and CPU seconds of both are printed.

    .venv/bin/python benchmarks/bench_map.py [--e 0.353] [--json OUT.json]
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from rotorrub import RotorParameters
from rotorrub.analysis.motion import classify_motion
from rotorrub.model.parameters import SimulationSettings
from rotorrub.solver.simulate import run_point
from rotorrub.transients.motion_map import REGIONS, motion_map


def sweep_grid(e, speeds, mus):
    labels = np.empty((len(mus), len(speeds)), dtype=object)
    settings = SimulationSettings()
    for j, mu in enumerate(mus):
        for i, om in enumerate(speeds):
            res = run_point(RotorParameters(speed=float(om), e=e, mu=float(mu)), settings)
            labels[j, i] = classify_motion(res)["motion"]
    return labels


def near_curve(mm, om, mu, d_om, d_mu) -> bool:
    for c in mm.curves:
        x, y = c.values("speed"), c.values("mu")
        if len(x) < 2:
            continue
        # distance to the polyline in cell units
        px, py = (x - om) / d_om, (y - mu) / d_mu
        ax, ay, bx, by = px[:-1], py[:-1], px[1:], py[1:]
        dx, dy = bx - ax, by - ay
        t = np.clip(-(ax * dx + ay * dy) / np.maximum(dx * dx + dy * dy, 1e-300), 0.0, 1.0)
        d = np.hypot(ax + t * dx, ay + t * dy)
        if np.min(d) <= 1.0:
            return True
    return False


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--e", type=float, default=0.353)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    speeds_map = np.round(np.arange(1.0, 8.0 + 1e-9, 0.05), 12)
    mus_map = np.round(np.arange(0.0, 0.3 + 1e-9, 0.01), 12)
    w, c = time.perf_counter(), time.process_time()
    mm = motion_map(RotorParameters(speed=1.0, e=args.e, mu=0.0), "speed", speeds_map, "mu", mus_map)
    map_wall, map_cpu = time.perf_counter() - w, time.process_time() - c
    speeds = np.linspace(1.0, 8.0, 41)
    mus = np.linspace(0.0, 0.3, 31)
    w, c = time.perf_counter(), time.process_time()
    labels = sweep_grid(args.e, speeds, mus)
    sweep_wall, sweep_cpu = time.perf_counter() - w, time.process_time() - c
    d_om, d_mu = speeds[1] - speeds[0], mus[1] - mus[0]
    regions = mm.regions
    agree, explained, unexplained, outside_classes = 0, 0, [], 0
    for j, mu in enumerate(mus):
        jm = int(np.argmin(np.abs(mus_map - mu)))
        for i, om in enumerate(speeds):
            im = int(np.argmin(np.abs(speeds_map - om)))
            classes = mm.classes_at(jm, im)
            if labels[j, i] in classes:
                agree += 1
                continue
            outside_classes += 1
            if regions[jm, im] == REGIONS.index("coexistence") or near_curve(mm, om, mu, d_om, d_mu):
                explained += 1
            else:
                unexplained.append({"speed": float(om), "mu": float(mu), "sweep": labels[j, i],
                                    "map": sorted(classes)})
    n = labels.size
    report = {
        "cells": n, "agree": agree, "agree_share": agree / n, "disagree_explained": explained,
        "disagree_unexplained": unexplained,
        "sweep_counts": {k: int(np.sum(labels == k)) for k in set(labels.ravel())},
        "map_counts": mm.to_dict()["counts"],
        "map_wall_s": round(map_wall, 1), "map_cpu_s": round(map_cpu, 1),
        "sweep_wall_s": round(sweep_wall, 1), "sweep_cpu_s": round(sweep_cpu, 1),
        "curves": [f"{c.kind} of {c.solution}" for c in mm.curves], "notes": mm.notes,
    }
    print(json.dumps(report, indent=1))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f)


if __name__ == "__main__":
    main()
