"""Bearings and seals that follow the speed, against ROSS (docs/ndof.md §2; issue 23).

ROSS's ``compressor_example()`` (2 bearings, 12 seals, all speed-dependent; rub at node 28, the eye seal),
saved by ROSS's ``Rotor.save`` and read as a ``kind = "ross"`` model with the file's speed at 9000 rpm.
At 3000, 9000 and 15000 rpm the damped natural frequencies of the first four lateral modes of rotorrub's
model (``NDofRotor.linear_state_matrix``, the bearings' and seals' ``K(Ω), C(Ω)`` at the spin speed projected
on the 9000-rpm basis) against ROSS's own ``run_modal(speed, sparse=False)`` (every dof; its lateral modes
picked by their eigenvectors: more than 99 % of the norm on x, y, alpha, beta), beside the same model with
``bearings = "frozen"`` (every speed with the 9000-rpm coefficients: today's behaviour before the change).

    python benchmarks/bench_ross_bearings.py [--modes auto|N ...] [--markdown FILE]

Prints one table per ``modes`` value: speed, ROSS's four frequencies [Hz], rotorrub's (follow / frozen) and
their largest relative error. ROSS is imported in this process (the ROSS extra is needed).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from rotorrub.model.files import load_model  # noqa: E402
from rotorrub.model.safe_import import safe_import  # noqa: E402

SPEEDS_RPM = (3000.0, 9000.0, 15000.0)
LATERAL = ("x", "y", "alpha", "beta")
MODEL = """[model]
kind = "ross"
rotor = "compressor.toml"
modes = {modes}
speed = "9000 rpm"
bearings = "{bearings}"

[[contact]]
node = 28
clearance = "100 um"
stiffness = "1e7 N/m"

[[unbalance]]
node = 28
value = "1e-4 kg*m"
"""


def ross_lateral_hz(rotor, rpm: float, count: int = 4) -> np.ndarray:
    """ROSS's damped natural frequencies [Hz] of the lowest ``count`` lateral modes at ``rpm``."""
    modal = rotor.run_modal(speed=rpm * math.pi / 30, sparse=False)
    names = {}
    for elm in rotor.elements:
        for name, index in elm.dof_global_index.items():
            names[int(index)] = str(name).rsplit("_", 1)[0]
    lateral = np.array([names.get(i) in LATERAL for i in range(rotor.ndof)])
    vecs = np.asarray(modal.evectors)[:rotor.ndof]
    share = np.linalg.norm(vecs[lateral], axis=0) / np.linalg.norm(vecs, axis=0)
    wd = np.asarray(modal.wd)
    picked = sorted(float(w) for w, s in zip(wd, share) if s > 0.99 and w > 1e-6)
    return np.array(picked[:count]) / (2 * math.pi)


def rotorrub_hz(model, rpm: float, count: int = 4) -> np.ndarray:
    """rotorrub's damped natural frequencies [Hz] of the lowest ``count`` modes at ``rpm`` (linear part)."""
    w = rpm * math.pi / 30 * model.scales.time_s
    lam = np.linalg.eigvals(model.linear_state_matrix(w)) / model.scales.time_s
    return np.array(sorted(float(z.imag) for z in lam if z.imag > 1e-9)[:count]) / (2 * math.pi)


def compare(folder: Path, modes: str, rotor) -> list[dict]:
    rows = []
    models = {}
    for mode in ("follow", "frozen"):
        (folder / f"{mode}.toml").write_text(MODEL.format(modes=modes if modes == "auto" else int(modes),
                                                          bearings=mode).replace('modes = auto', 'modes = "auto"'))
        models[mode] = load_model(folder / f"{mode}.toml")
    for rpm in SPEEDS_RPM:
        ref = ross_lateral_hz(rotor, rpm)
        row = {"rpm": rpm, "ross": ref, "modes": models["follow"].n_modes}
        for mode, model in models.items():
            ours = rotorrub_hz(model, rpm)
            row[mode] = ours
            row[f"{mode}_error"] = float(np.max(np.abs(ours - ref) / ref))
        rows.append(row)
    return rows


def table(rows: list[dict], modes: str) -> str:
    out = [f"modes = {modes} (kept: {rows[0]['modes']})", "",
           "| speed [rpm] | ROSS run_modal [Hz] | follow [Hz] | max err | frozen [Hz] | max err |",
           "|---|---|---|---|---|---|"]
    fmt = lambda a: ", ".join(f"{x:.2f}" for x in a)  # noqa: E731
    for r in rows:
        out.append(f"| {r['rpm']:.0f} | {fmt(r['ross'])} | {fmt(r['follow'])} | {100 * r['follow_error']:.3f} % | "
                   f"{fmt(r['frozen'])} | {100 * r['frozen_error']:.2f} % |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--modes", nargs="+", default=["16", "auto"])
    ap.add_argument("--markdown", type=Path, default=None)
    args = ap.parse_args(argv)
    ross = safe_import("ross")
    rotor = ross.compressor_example()
    texts = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        os.environ.setdefault("ROTORRUB_CACHE_DIR", str(folder / "cache"))
        rotor.save(folder / "compressor.toml")
        for modes in args.modes:
            t0 = time.perf_counter()
            rows = compare(folder, modes, rotor)
            texts.append(table(rows, modes) + f"\n\n({time.perf_counter() - t0:.1f} s)")
            print(texts[-1], "\n", flush=True)
    if args.markdown is not None:
        args.markdown.write_text("\n\n".join(texts) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
