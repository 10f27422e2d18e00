"""Wall time of the full paper reproduction (``rotorrub reproduce``, full grids) on this machine.

Targets (issue 17, warm, 2 cores): quick ≤ 30 s, full ≤ 75 s. Runs the real
command ``--repeats`` times, each in a fresh output folder (so nothing is
resumed), and reports the median wall time, the machine's busy core-seconds
during the runs (``/proc/stat``: every process, the workers included) and the
per-part timings the report records. Unattended; not a test.

    python benchmarks/bench_reproduce.py [--workers N] [--quick] [--repeats N] [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def busy_core_seconds() -> float:
    """Core-seconds every process of the machine has used since boot (``/proc/stat``; 0 where it is missing)."""
    try:
        with open("/proc/stat", encoding="ascii") as fh:
            fields = fh.readline().split()[1:8]
    except OSError:  # pragma: no cover - not Linux
        return 0.0
    user, nice, system, _idle, _iowait, irq, softirq = map(int, fields)
    return (user + nice + system + irq + softirq) / os.sysconf("SC_CLK_TCK")


def one_run(args, out: Path) -> dict:
    cmd = [sys.executable, "-m", "rotorrub", "reproduce", "--out", str(out), "--quiet"]
    if args.quick:
        cmd.append("--quick")
    if args.workers:
        cmd += ["--workers", str(args.workers)]
    b0, t0 = busy_core_seconds(), time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall, busy = time.perf_counter() - t0, busy_core_seconds() - b0
    if proc.returncode != 0:
        sys.exit(proc.stderr[-4000:])
    report = (out / "report.html").read_text(encoding="utf-8")
    parts = re.search(r"total time</td><td>([^<]*)", report)
    claims = json.loads((out / "claims.json").read_text())["claims"]
    print(f"rotorrub reproduce{' --quick' if args.quick else ''}: {wall:.1f} s wall, {busy:.1f} busy core-s; "
          f"report says: {parts.group(1) if parts else '?'}")
    return {"wall": wall, "busy": busy, "parts": parts.group(1) if parts else "?", "claims": len(claims)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeats", type=int, default=1, help="runs (the median is reported)")
    ap.add_argument("--keep", default=None, help="write the (last) reproduction here instead of a temporary folder")
    ap.add_argument("--no-write", action="store_true", help="do not rewrite benchmarks/RESULTS.md")
    args = ap.parse_args()
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from results_table import load_average, markdown_table, write_section

    load_before = load_average()
    runs = []
    for k in range(max(1, args.repeats)):
        if args.keep and k == args.repeats - 1:
            out = Path(args.keep)
        else:
            out = Path(tempfile.mkdtemp(prefix="rotorrub-reproduce-")) / "paper"
        runs.append(one_run(args, out))
    walls = sorted(r["wall"] for r in runs)
    median = statistics.median(walls)
    middle = min(runs, key=lambda r: abs(r["wall"] - median))
    cores = os.cpu_count() or 1
    if not args.no_write:
        target = 30 if args.quick else 75
        table = markdown_table(
            ["command", "wall s (median)", "runs", "busy core-s", "cores busy", "report's total (median run)", "claims",
             "target (warm, 2 cores)"],
            [[f"`rotorrub reproduce{' --quick' if args.quick else ''}`", f"{median:.1f}",
              ", ".join(f"{w:.1f}" for w in walls), f"{middle['busy']:.0f}",
              f"{100 * middle['busy'] / middle['wall'] / cores:.0f} %", middle["parts"], middle["claims"],
              f"{target} s"]])
        notes = ("Each run in a fresh output folder (nothing resumed), the compiled kernels already in the cache "
                 "(`rotorrub compile`), every core. Busy core-s: what every process of the machine used during the "
                 "median run (workers and figure processes included; a quiet machine otherwise).")
        write_section("reproduce-quick" if args.quick else "reproduce",
                      f"Paper reproduction{' (quick)' if args.quick else ''}", table, notes, load_before=load_before)


if __name__ == "__main__":
    main()
