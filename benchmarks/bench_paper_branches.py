"""What the paper's branches add to ``rotorrub reproduce``: ``paper_branch_set`` into a fresh folder, timed.

The first call (compile or Numba cache load, and the start runs) is reported
apart; then ``--repeat`` fresh runs, median, wall and CPU time. The same study
runs in ``--quick`` and full reproductions, so this is the cost in both.

    .venv/bin/python benchmarks/bench_paper_branches.py --repeat 3
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path


def one() -> tuple[float, float, int]:
    from rotorrub.paper.branches import paper_branch_set

    with tempfile.TemporaryDirectory() as tmp:
        w0, c0 = time.perf_counter(), time.process_time()
        bs, _ = paper_branch_set(Path(tmp))
        return time.perf_counter() - w0, time.process_time() - c0, sum(len(b.points) for b in bs.branches)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    w, c, n = one()
    print(f"first call (compile / cache load included): {w:.2f} s wall, {c:.2f} s CPU, {n} branch points")
    runs = [one() for _ in range(args.repeat)]
    walls, cpus = [r[0] for r in runs], [r[1] for r in runs]
    print(f"paper branches, median of {args.repeat}: {statistics.median(walls):.2f} s wall "
          f"({min(walls):.2f}-{max(walls):.2f}), {statistics.median(cpus):.2f} s CPU, {runs[0][2]} branch points")


if __name__ == "__main__":
    main()
