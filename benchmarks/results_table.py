"""The benchmarks' tables file, ``benchmarks/RESULTS.md``: each benchmark rewrites its own named section.

A section is delimited by ``<!-- begin NAME -->`` and ``<!-- end NAME -->``
and starts with its title and the machine, date, load and command it was
measured with; :func:`write_section` replaces the section of that name (or
appends it) and leaves every other section as it was. The README quotes
this file: where README.md holds ``<!-- begin results:NAME -->`` …
``<!-- end results:NAME -->``, the same table is written there too, with
its date and load, so nobody copies figures by hand.

    from results_table import markdown_table, write_section
    write_section("integrator", "Single trajectory", markdown_table(["point", "ms"], rows), notes="...")
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import re
import shlex
import sys
from pathlib import Path

RESULTS = Path(__file__).resolve().parent / "RESULTS.md"
README = Path(__file__).resolve().parent.parent / "README.md"

HEADER = """# Benchmark results

Written by the benchmark scripts themselves (`make bench` runs them all; each
rewrites its own section below with the machine, date, load and command it
ran with). Do not edit by hand: run the benchmark again.
"""


def machine() -> str:
    """CPU model, cores, Python and Numba versions: one line."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        import numba

        numba_version = numba.__version__
    except ImportError:  # pragma: no cover
        numba_version = "?"
    return f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}, Numba {numba_version}"


def calibration(n: int = 20_000_000) -> float:
    """Seconds a fixed pure-Python loop (``n`` additions) takes now: the machine's speed at the time of a table.

    The machines are shared; one core's speed changes by 1.5× from hour to
    hour. Each table records this figure, so that two tables can be compared
    (about 0.6 s on a quiet core of the 2-core Xeon these figures come from).
    """
    import time

    t0 = time.perf_counter()
    total = 0
    for i in range(n):
        total += i
    return time.perf_counter() - t0


def load_average() -> str:
    try:
        one, five, fifteen = os.getloadavg()
    except OSError:  # pragma: no cover
        return "unknown"
    return f"{one:.2f} / {five:.2f} / {fifteen:.2f} (1 / 5 / 15 min)"


def command() -> str:
    """The command line of this benchmark, as it was run (from the repository root)."""
    script = Path(sys.argv[0])
    try:
        script = script.resolve().relative_to(Path(__file__).resolve().parent.parent)
    except ValueError:
        pass
    return " ".join(["python", shlex.quote(str(script)), *map(shlex.quote, sys.argv[1:])])


def markdown_table(headers, rows) -> str:
    """A Markdown table from a header row and rows of cells (anything ``str`` can write)."""
    lines = ["| " + " | ".join(map(str, headers)) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(map(str, row)) + " |" for row in rows]
    return "\n".join(lines)


def write_section(name: str, title: str, body: str, notes: str = "", path: Path = RESULTS, load_before: str = None) -> Path:
    """Replace (or append) section ``name`` of the tables file with ``title``, the context lines, ``body`` and ``notes``.

    ``load_before``: the load average when the benchmark started (the one at
    the end is added); quote both so that a reader can judge the figures.
    """
    if not re.fullmatch(r"[a-z0-9_\-]+", name):
        raise ValueError(f"section name {name!r}: lowercase letters, digits, '_' and '-' only")
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load = load_average()
    if load_before:
        load = f"{load_before} at the start, {load} at the end"
    context = [f"- machine: {machine()}", f"- date: {now}", f"- load average: {load}",
               f"- speed check: a fixed Python loop of 20 M additions took {calibration():.2f} s (0.6 s on a quiet core of this machine)",
               f"- command: `{command()}`"]
    block = "\n".join([f"<!-- begin {name} -->", f"## {title}", "", *context, "", body.strip()]
                      + (["", notes.strip()] if notes.strip() else []) + [f"<!-- end {name} -->"])
    text = path.read_text(encoding="utf-8") if path.exists() else HEADER
    pattern = re.compile(rf"<!-- begin {re.escape(name)} -->.*?<!-- end {re.escape(name)} -->", re.S)
    if pattern.search(text):
        text = pattern.sub(lambda _: block, text)
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    _replace_file(path, text)
    print(f"wrote section {name!r} of {path}")
    if path == RESULTS and README.exists():
        quote_in_readme(name)
    return path


def sections(path: Path = RESULTS) -> dict[str, dict[str, str]]:
    """The sections of the tables file: ``{name: {"date", "load", "body"}}`` (body: the table and notes)."""
    found = {}
    text = path.read_text(encoding="utf-8") if path.exists() else ""
    for m in re.finditer(r"<!-- begin ([a-z0-9_\-]+) -->\n(.*?)<!-- end \1 -->", text, re.S):
        lines = m.group(2).splitlines()
        context = {k: v for k, _, v in (line[2:].partition(": ") for line in lines if line.startswith("- "))}
        start = max(i for i, line in enumerate(lines) if line.startswith("- command:")) + 1
        found[m.group(1)] = {"date": context.get("date", "?"), "load": context.get("load average", "?"),
                             "body": "\n".join(lines[start:]).strip()}
    return found


def quote_in_readme(name: str, readme: Path = README, results: Path = RESULTS) -> bool:
    """Copy section ``name`` of the tables file between README's ``results:NAME`` markers (if it has them)."""
    section = sections(results).get(name)
    text = readme.read_text(encoding="utf-8")
    pattern = re.compile(rf"(<!-- begin results:{re.escape(name)} -->\n).*?(<!-- end results:{re.escape(name)} -->)", re.S)
    if section is None or not pattern.search(text):
        return False
    source = (f"*From [benchmarks/RESULTS.md](benchmarks/RESULTS.md), measured {section['date']}, "
              f"load average {section['load']}.*")
    text = pattern.sub(lambda m: m.group(1) + section["body"] + "\n\n" + source + "\n" + m.group(2), text)
    _replace_file(readme, text)
    print(f"quoted section {name!r} in {readme}")
    return True


def _replace_file(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


if __name__ == "__main__":  # quote every section of RESULTS.md in the README again (e.g. after a merge)
    for _name in sections():
        quote_in_readme(_name)

__all__ = ["README", "RESULTS", "calibration", "command", "load_average", "machine", "markdown_table", "quote_in_readme",
           "sections", "write_section"]
