"""Start-up time of the command line: `rotorrub --version`, `--help` and each subcommand's `--help`.

Target: under 0.3 s each (issue 8). Every command is run in a fresh
subprocess, REPEATS times, interleaved; the medians are printed with two
baselines measured in the same run:

* ``python -c pass`` — the interpreter's own start-up, the floor;
* ``import rotorrub.solver.simulate`` — what every command paid before the
  imports were made lazy (the simulator pulls in NumPy, Numba and SciPy).

Run: ``.venv/bin/python benchmarks/bench_cli.py [REPEATS]``. No Numba
compilation happens on these paths, so there is no compile time to report apart.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time

REPEATS = int(sys.argv[1]) if len(sys.argv) > 1 else 15
TARGET_S = 0.3
PY = sys.executable
CLI = [PY, "-m", "rotorrub"]

CASES = {
    "python -c pass (floor)": [PY, "-c", "pass"],
    "eager import of the simulator (before)": [PY, "-c", "import rotorrub.solver.simulate, rotorrub.cli"],
    "rotorrub --version": [*CLI, "--version"],
    "rotorrub --help": [*CLI, "--help"],
}


def _commands() -> list[str]:
    import rotorrub.cli  # noqa: F401  (registers every command)
    from rotorrub.cli.group import cli

    return sorted(cli.commands)


CASES.update({f"rotorrub {cmd} --help": [*CLI, cmd, "--help"] for cmd in _commands()})


def once(argv: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> int:
    for argv in CASES.values():  # warm the file cache and the byte-code cache
        once(argv)
    times: dict[str, list[float]] = {name: [] for name in CASES}
    for _ in range(REPEATS):
        for name, argv in CASES.items():
            times[name].append(once(argv))
    med = {name: statistics.median(v) for name, v in times.items()}
    floor = med["python -c pass (floor)"]
    before = med["eager import of the simulator (before)"]
    print(f"median of {REPEATS} runs each, in fresh subprocesses ({PY})")
    print(f"{'command':<42}{'median s':>10}{'min s':>9}{'÷ before':>10}")
    worst = 0.0
    for name, v in times.items():
        print(f"{name:<42}{med[name]:>10.3f}{min(v):>9.3f}{med[name] / before:>10.2f}")
        if name.startswith("rotorrub"):
            worst = max(worst, med[name])
    print(f"slowest command: {worst:.3f} s (target {TARGET_S} s: {'met' if worst < TARGET_S else 'MISSED'}); "
          f"interpreter floor {floor:.3f} s")
    import os

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from results_table import markdown_table, write_section

    table = markdown_table(["command", "median s", "min s"],
                           [[f"`{name}`" if name.startswith("rotorrub") else name, f"{med[name]:.3f}", f"{min(v):.3f}"]
                            for name, v in times.items()])
    write_section("cli", "Command-line start-up", table,
                  f"Median of {REPEATS} runs each in fresh processes. Slowest command {worst:.3f} s "
                  f"(target {TARGET_S} s); interpreter floor {floor:.3f} s.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
