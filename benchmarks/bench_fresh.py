"""A new user's first minutes: a fresh clone, ``make setup``, the first ``rotorrub run``, the first ``make run``.

Clones this repository's committed ``HEAD`` into a temporary folder (its own
``.venv``, an empty compiled-code cache: Numba writes beside the clone's
sources) and times, in order:

1. ``make setup`` — the install (pip, from the package index or its cache)
   and ``rotorrub compile`` (every kernel family, on every core), the
   latter apart as the ``compile`` line of its output says;
2. the README's first command, ``rotorrub run --speed 6.9 --e 0.353 --mu 0.1``;
3. ``make run`` — the full reproduction (setup is then up to date).

Targets (issue 17, 2 cores): compile ≤ 60 s with the first run then under
2 s; the first ``make run`` on a fresh clone under 3 minutes, install
included (the sum of rows 1 and 3). Unattended; not a test; it needs the
package index (or pip's cache) for the install.

    python benchmarks/bench_fresh.py [--keep DIR] [--no-write]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def timed(cmd: list[str], cwd: Path) -> tuple[float, str]:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}")
    return wall, proc.stdout + proc.stderr


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--keep", default=None, help="clone here (must not exist) instead of a temporary folder")
    ap.add_argument("--no-write", action="store_true", help="do not rewrite benchmarks/RESULTS.md")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from results_table import load_average, markdown_table, write_section

    load_before = load_average()
    base = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="rotorrub-fresh-")) / "rotorrub"
    if "NUMBA_CACHE_DIR" in os.environ:
        sys.exit("unset NUMBA_CACHE_DIR: the fresh clone's cache is the one beside its sources")
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(base)], check=True)
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=base, capture_output=True, text=True).stdout.strip()
    rows, walls = [], {}
    walls["setup"], out = timed(["make", "setup"], base)
    m = re.search(r"done in ([0-9.]+) s wall on (\d+) processes \(\d+ compiled, ([0-9.]+) s of CPU", out)
    compile_wall = float(m.group(1)) if m else float("nan")
    rows.append(["`make setup` (install + `rotorrub compile`)", f"{walls['setup']:.1f}",
                 f"compile {compile_wall:.1f} s wall" + (f", {float(m.group(3)):.1f} s CPU on {m.group(2)} processes"
                                                          if m else ""), "compile ≤ 60 s"])
    walls["run"], out = timed([str(base / ".venv" / "bin" / "rotorrub"), "run", "--speed", "6.9", "--e", "0.353",
                               "--mu", "0.1"], base)
    kernels = re.search(r"kernels\s+(.*)", out)
    rows.append(["first `rotorrub run --speed 6.9 --e 0.353 --mu 0.1`", f"{walls['run']:.2f}",
                 kernels.group(1).strip() if kernels else "", "< 2 s"])
    walls["make run"], out = timed(["make", "run"], base)
    total = re.search(r"report: \S+\s+\(([0-9.]+) s\)", out)
    rows.append(["first `make run` (setup up to date: the full reproduction)", f"{walls['make run']:.1f}",
                 f"reproduction {total.group(1)} s" if total else "", ""])
    first = walls["setup"] + walls["make run"]
    rows.append(["**a fresh clone's first `make run`**, install included (rows 1 + 3)", f"**{first:.1f}**", "",
                 "< 180 s"])
    for label, wall, *_ in rows:
        print(f"{label:70s} {wall}")
    if not args.keep:
        shutil.rmtree(base.parent, ignore_errors=True)
    if not args.no_write:
        write_section("fresh", "A fresh clone: install, compile, first run, first reproduction",
                      markdown_table(["step", "wall s", "of which", "target (2 cores)"], rows),
                      notes=f"A clone of commit {commit} in a new folder with its own `.venv` and an empty kernel "
                            "cache; pip installs from the package index or its local cache (no wheel of rotorrub).",
                      load_before=load_before)
    return 0


if __name__ == "__main__":
    sys.exit(main())
