"""Wall time of the full paper reproduction (``rotorrub reproduce``, full grids) on this machine.

Target (issue: reproduce the paper): within 5 minutes on 2 cores. Runs the real
command in a fresh output folder (so nothing is resumed) and prints the total
and the per-part timings the report records. Unattended; not a test.

    python benchmarks/bench_reproduce.py [--workers N] [--quick] [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--keep", default=None, help="write the reproduction here instead of a temporary folder")
    ap.add_argument("--no-write", action="store_true", help="do not rewrite benchmarks/RESULTS.md")
    args = ap.parse_args()
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from results_table import load_average, markdown_table, write_section

    load_before = load_average()
    out = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="rotorrub-reproduce-")) / "paper"
    cmd = [sys.executable, "-m", "rotorrub", "reproduce", "--out", str(out), "--quiet"]
    if args.quick:
        cmd.append("--quick")
    if args.workers:
        cmd += ["--workers", str(args.workers)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.exit(proc.stderr[-4000:])
    report = (out / "report.html").read_text(encoding="utf-8")
    parts = re.search(r"total time</td><td>([^<]*)", report)
    claims = json.loads((out / "claims.json").read_text())["claims"]
    print(f"rotorrub reproduce{' --quick' if args.quick else ''} on {os.cpu_count()} cores: {wall:.1f} s wall "
          f"(target 300 s); report says: {parts.group(1) if parts else '?'}")
    print(f"{len(claims)} claims, output in {out}")
    if not args.no_write:
        target = 30 if args.quick else 75
        table = markdown_table(["command", "wall s", "report's total", "claims", "target (warm, 2 cores)"],
                               [[f"`rotorrub reproduce{' --quick' if args.quick else ''}`", f"{wall:.1f}",
                                 parts.group(1) if parts else "?", len(claims), f"{target} s"]])
        notes = ("A fresh output folder (nothing resumed), the compiled kernels already in the cache "
                 "(`rotorrub compile`), every core.")
        write_section("reproduce-quick" if args.quick else "reproduce",
                      f"Paper reproduction{' (quick)' if args.quick else ''}", table, notes, load_before=load_before)


if __name__ == "__main__":
    main()
