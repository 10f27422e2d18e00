"""Where the Numba compile time goes: per kernel family, and per function and signature inside each.

Each kernel family of :mod:`rotorrub.solver.warmup` is compiled in a fresh
process with an empty ``NUMBA_CACHE_DIR`` of its own (so nothing is shared
between families), with a listener on Numba's ``numba:compile`` event that
times every function compiled, its own time apart from the functions it
compiles inside it (exclusive CPU seconds: steadier than wall time on a
shared machine). The table gives, per family, the CPU and wall seconds and
the functions that cost most; the sum over the families is what
``rotorrub compile`` spreads over the cores.

    python benchmarks/bench_compile.py [--top 6] [--json out.json] [--no-write]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import textwrap

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

CHILD = textwrap.dedent(
    """
    import json, sys, time
    from collections import defaultdict
    from numba.core import event

    stack, own, total, count = [], defaultdict(float), defaultdict(float), defaultdict(int)

    class Timer(event.Listener):
        def on_start(self, ev):
            stack.append([time.process_time(), 0.0])

        def on_end(self, ev):
            t0, inner = stack.pop()
            spent = time.process_time() - t0
            data = ev.data or {}
            fn = getattr(data.get("dispatcher"), "py_func", None)
            name = f"{fn.__module__}.{fn.__qualname__}" if fn is not None else "?"
            args = data.get("args") or ()
            sig = ", ".join(type(a).__name__ if "Dispatcher" in type(a).__name__ else str(a) for a in args)
            key = f"{name}({sig})"
            own[key] += spent - inner
            total[key] += spent
            count[key] += 1
            if stack:
                stack[-1][1] += spent

    event.register("numba:compile", Timer())
    w0, c0 = time.perf_counter(), time.process_time()
    from rotorrub.cli.compile import collect_families
    from rotorrub.solver import warmup
    collect_families()  # each room declares its families
    imported = time.perf_counter() - w0
    loaded = warmup.load([sys.argv[1]])[sys.argv[1]]
    print(json.dumps({"family": sys.argv[1], "wall_s": time.perf_counter() - w0, "cpu_s": time.process_time() - c0,
                      "import_s": imported, "load_wall_s": loaded.seconds, "load_cpu_s": loaded.cpu_s,
                      "functions": sorted(([k, own[k], total[k], count[k]] for k in own), key=lambda r: -r[1])}))
    """
)


def family(name: str) -> dict:
    with tempfile.TemporaryDirectory(prefix="rotorrub-bench-compile-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        done = subprocess.run([sys.executable, "-c", CHILD, name], env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _short(key: str) -> str:
    name, _, sig = key.partition("(")
    name = name.replace("rotorrub.", "").replace(".<locals>", "")
    return f"`{name}`" + (" (literal method)" if "Literal" in sig else "")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", type=int, default=6, help="functions listed per family")
    ap.add_argument("--json", help="write the results to this JSON file")
    ap.add_argument("--no-write", action="store_true", help="do not rewrite benchmarks/RESULTS.md")
    args = ap.parse_args(argv)
    from results_table import load_average, markdown_table, write_section

    from rotorrub.cli.compile import collect_families

    FAMILIES = collect_families()
    load_before = load_average()
    results = []
    for name in FAMILIES:
        r = family(name)
        results.append(r)
        top = ", ".join(f"{_short(k)} {own:.2f}" for k, own, _, _ in r["functions"][: args.top])
        print(f"{name:18} CPU {r['load_cpu_s']:6.2f} s  wall {r['load_wall_s']:6.2f} s  "
              f"{len(r['functions'])} functions; {top}")
    cpu = sum(r["load_cpu_s"] for r in results)
    print(f"all families: {cpu:.1f} s of CPU (what `rotorrub compile` spreads over the cores)")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
    if not args.no_write:
        rows = [[f"`{r['family']}`", f"{r['load_cpu_s']:.1f}", f"{r['load_wall_s']:.1f}", len(r["functions"]),
                 "; ".join(f"{_short(k)} {own:.2f}" for k, own, _, _ in r["functions"][: args.top])]
                for r in results]
        rows.append(["all", f"**{cpu:.1f}**", "", sum(len(r["functions"]) for r in results), ""])
        body = markdown_table(["family", "compile CPU s", "wall s", "functions compiled",
                               f"costliest functions (own CPU s, first {args.top})"], rows)
        notes = ("Each family compiled alone in a fresh process with an empty `NUMBA_CACHE_DIR`; CPU seconds, "
                 "each function's own time apart from the functions compiled inside it. The `stages` closures are "
                 "the Runge–Kutta stage kernels with the field's branch inlined (one per tableau), `eval_` one "
                 "evaluation; `march` and `cross` inline the step attempt.")
        write_section("compile", "Numba compile time per kernel family", body, notes, load_before=load_before)
    return 0


if __name__ == "__main__":
    sys.exit(main())
