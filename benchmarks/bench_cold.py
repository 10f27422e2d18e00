"""The cold path: the first commands a new user runs, with an empty compiled-code cache, and after ``rotorrub compile``.

Every command runs in a fresh process with ``NUMBA_CACHE_DIR`` pointing to a
temporary folder that starts empty (so nothing compiled before is used):

1. **cold**: the first ``rotorrub run`` (the README's point), the first
   ``run --lyapunov``, the first sweep point (a one-point study on two
   workers) and the first branch (``branch --from orbit``), in that order,
   each compiling what the one before did not;
2. **ahead**: a second empty cache filled by ``rotorrub compile`` (timed),
   then the same four commands;
3. **warm**: the four commands once more on that cache.

Wall seconds are per command, CPU seconds are those of the command's process
and its children (``RUSAGE_CHILDREN``; a sweep's workers are the children of
a fork server, so their CPU is not counted; ``rotorrub compile``'s processes
are added from its own ``--json`` report). The machine is shared: the load
average is recorded with the table.

    python benchmarks/bench_cold.py [--json out.json] [--no-write]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

POINT = ["--speed", "6.9", "--e", "0.353", "--mu", "0.1"]
STUDY = """
[study]
name = "bench-cold"
[parameters]
e = 0.353
mu = 0.1
[grid]
speed = [6.9]
[initial]
strategy = "rest"
[analysis]
motion = true
spectrum = true
"""


def commands(work: Path) -> list[tuple[str, list[str]]]:
    study = work / "one_point.toml"
    study.write_text(STUDY)
    return [
        ("first run", ["run", *POINT]),
        ("first run --lyapunov", ["run", *POINT, "--lyapunov"]),
        ("first sweep point", ["sweep", str(study), "--out", str(work / "{tag}.zarr"), "--workers", "2", "--quiet"]),
        ("first branch", ["branch", "--from", "orbit", "--speed", "8", "--e", "0.353", "--mu", "0.1", "--vary", "speed",
                          "--to", "7"]),
    ]


def timed(args: list[str], cache: Path) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "rotorrub", *args], env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if done.returncode != 0:
        raise SystemExit(f"rotorrub {' '.join(args)} failed ({done.returncode}):\n{done.stderr[-3000:]}")
    return {"wall_s": wall, "cpu_s": cpu, "stdout": done.stdout}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", help="write the results to this JSON file")
    ap.add_argument("--no-write", action="store_true", help="do not rewrite benchmarks/RESULTS.md")
    args = ap.parse_args(argv)
    from results_table import load_average, markdown_table, write_section

    load_before = load_average()
    results: dict = {"cold": {}, "ahead": {}, "warm": {}}
    with tempfile.TemporaryDirectory(prefix="rotorrub-bench-cold-") as tmp:
        work = Path(tmp)
        cmds = commands(work)
        for phase, cache in (("cold", work / "cache-cold"), ("ahead", work / "cache-ahead"), ("warm", work / "cache-ahead")):
            if phase == "ahead":
                comp = timed(["compile", "--json"], cache)
                report = json.loads(comp.pop("stdout"))
                # the compiling processes are the fork server's children, not ours: their CPU comes from the report
                comp["cpu_s"] += sum(f["cpu_s"] for f in report["families"])
                comp["families"] = report["families"]
                results["compile"] = comp
                print(f"rotorrub compile: {comp['wall_s']:.1f} s wall, {comp['cpu_s']:.1f} s CPU "
                      f"({len(report['families'])} families on {report['jobs']} processes)")
            for label, argv_ in cmds:
                argv_ = [a.replace("{tag}", f"{phase}") for a in argv_]
                r = timed(argv_, cache)
                results[phase][label] = r
                print(f"{phase:6} {label:22} {r['wall_s']:7.2f} s wall {r['cpu_s']:7.2f} s CPU")
    for phase in ("cold", "ahead", "warm"):
        for r in results[phase].values():
            r.pop("stdout", None)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
    if not args.no_write:
        rows = []
        for label, _ in cmds:
            c, a, w = (results[p][label] for p in ("cold", "ahead", "warm"))
            rows.append([label, f"{c['wall_s']:.1f} ({c['cpu_s']:.1f})", f"{a['wall_s']:.1f} ({a['cpu_s']:.1f})",
                         f"{w['wall_s']:.1f} ({w['cpu_s']:.1f})"])
        comp = results["compile"]
        rows.append(["`rotorrub compile` (all families)", "", f"{comp['wall_s']:.1f} ({comp['cpu_s']:.1f})", ""])
        body = markdown_table(["command (fresh process)", "empty cache: s wall (CPU)",
                               "after `rotorrub compile`: s wall (CPU)", "again: s wall (CPU)"], rows)
        notes = ("`run` is `rotorrub run --speed 6.9 --e 0.353 --mu 0.1` (with `--lyapunov` for the second row); the "
                 "sweep is a one-point study on 2 workers; the branch is `branch --from orbit --speed 8 --e 0.353 "
                 "--mu 0.1 --vary speed --to 7`. The cold column runs the four in order on one empty cache, so each "
                 "compiles only what the ones before it did not. A sweep's CPU column is its main process only (its "
                 "workers run under a fork server).")
        write_section("cold", "The cold path: first commands on an empty cache", body, notes, load_before=load_before)
    return 0


if __name__ == "__main__":
    sys.exit(main())
