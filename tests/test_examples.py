"""Every example of README.md and docs/*.md executed, and the lines it shows compared with what it prints.

The files are parsed when the test runs (everyone edits the README), so a new
example is tested the day it is written. What counts as an example:

* a ``console`` block: each ``$ command`` runs in a shell (``rotorrub`` and
  ``.venv/bin/rotorrub`` are this interpreter's ``-m rotorrub``) in a fresh
  folder holding links to ``src/`` and ``examples/``; the lines under it are its
  output: compared in order with what it printed, ``...`` standing for any
  lines, each number to the digits it shows (``0.404`` matches 0.4036…, not
  0.4046), the rest of the text up to white space. A command whose shown output
  starts with ``Error:`` must exit with code 2, any other with 0.
* an ``sh`` block: each line a command, run the same way (exit code 0).
* a ``python`` block: run as one script in such a folder; a top-level
  expression with a comment that begins with a value (``# 5.83, 6.64: …``,
  ``# 'full_rub_backward'``, ``# ≈ [0, −0.058]``) must show those numbers (to
  the digits shown, in any order) and quoted strings in its value.

An example that is meant not to run says so in an HTML comment right before
its block, with the reason: ``<!-- example: not run — <reason> -->`` (the whole
block), or ``<!-- example: not run "<text>" — <reason> -->`` (its commands that
contain ``<text>``; several such comments may stand before one block). They are
counted apart, and the counts are printed. ``<!-- example: needs <module> — <reason> -->``
runs the block only where ``<module>`` imports (an optional extra such as ROSS),
else counts it as not run.
"""

from __future__ import annotations

import ast
import importlib.util
import io
import math
import os
import re
import subprocess
import sys
import textwrap
import tokenize
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: a fence: ```` ```lang ```` with an optional info string (```` ```python file=examples/jeffcott.py ````)
FENCE = re.compile(r"^```(\w*)(?:[ \t]+(?P<info>\S.*?))?\s*$")
#: the fences of runnable blocks, counted independently of the parser (tests its pairing)
RUNNABLE_FENCE = re.compile(r"^```(?:console|sh|python)(?:[ \t].*)?$")
MARKER = re.compile(r'^<!--\s*example:\s*not run(?:\s+"(?P<text>[^"]+)")?\s*[—-]+\s*(?P<why>.+?)\s*-->\s*$')
NUMBER = r"[+\-−]?(?:\d+\.?\d*|\.\d+)(?:[eE][+\-]?\d+)?"
#: ``<!-- example: needs ross — <reason> -->``: the block runs only where the module imports (an extra), else not run
NEEDS = re.compile(r'^<!--\s*example:\s*needs\s+(?P<module>[\w.]+)\s*[—-]+\s*(?P<why>.+?)\s*-->\s*$')
RUN_TIMEOUT = 900


@dataclass
class Block:
    path: Path
    line: int
    lang: str
    text: str
    skip_all: str | None = None  # the reason, when the whole block is not run
    needs: str | None = None  # the module of its ``needs`` marker (an extra): run by the long test
    skip_lines: dict[str, str] = field(default_factory=dict)  # text -> reason
    file: str | None = None  # ``file=PATH``: the block shows that file of the repository, whole

    @property
    def where(self) -> str:
        return f"{self.path.relative_to(ROOT)}:{self.line}"


def doc_files() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def parse_blocks(path: Path) -> list[Block]:
    """The fenced ``console``, ``sh`` and ``python`` blocks of ``path``, with the markers before them."""
    lines = path.read_text(encoding="utf-8").splitlines()
    out, i = [], 0
    while i < len(lines):
        m = FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        lang, start = m.group(1), i
        j = i + 1
        while j < len(lines) and not FENCE.match(lines[j]):
            j += 1
        if lang in ("console", "sh", "python"):
            info = dict(part.split("=", 1) for part in (m.group("info") or "").split() if "=" in part)
            block = Block(path, start + 1, lang, "\n".join(lines[start + 1:j]), file=info.get("file"))
            k = start - 1
            while k >= 0 and (MARKER.match(lines[k].strip()) or NEEDS.match(lines[k].strip()) or not lines[k].strip()):
                mk = MARKER.match(lines[k].strip())
                need = NEEDS.match(lines[k].strip())
                if need:
                    block.needs = need.group("module")
                if need and importlib.util.find_spec(need.group("module")) is None:
                    block.skip_all = f"needs {need.group('module')} ({need.group('why')}), not installed"
                elif mk and mk.group("text"):
                    block.skip_lines[mk.group("text")] = mk.group("why")
                elif mk:
                    block.skip_all = mk.group("why")
                k -= 1
            out.append(block)
        i = j + 1
    return out


# ---------------------------------------------------------------- comparing numbers to the digits shown


def _value(text: str) -> float:
    return float(text.replace("−", "-"))


def _half_unit(text: str) -> float:
    """Half a unit of the last digit shown: ``0.404`` → 5e-4, ``2e-3`` → 5e-4, ``100`` → 0.5."""
    mantissa, _, exponent = text.replace("−", "-").lower().partition("e")
    decimals = len(mantissa.split(".", 1)[1]) if "." in mantissa else 0
    return 0.5 * 10.0 ** (-decimals) * 10.0 ** (int(exponent) if exponent else 0)


def number_matches(shown: str, actual: float) -> bool:
    return math.isfinite(actual) and abs(actual - _value(shown)) <= _half_unit(shown) * (1 + 1e-9) + 1e-300


def line_matches(shown: str, actual: str) -> bool:
    """``actual`` reads as ``shown``: the same text up to white space, each number to the digits shown."""
    parts = re.split(f"({NUMBER})", " ".join(shown.split()))
    pattern = "".join(f"({NUMBER})" if k % 2 else r"\s*".join(re.escape(w) for w in p.split(" "))
                      for k, p in enumerate(parts))
    m = re.fullmatch(pattern, " ".join(actual.split()))
    if m is None:
        return False
    return all(number_matches(s, _value(a)) for s, a in zip(parts[1::2], m.groups()))


def output_matches(shown: list[str], actual: list[str]) -> str | None:
    """``None`` when ``actual`` shows ``shown`` (in order; ``...`` skips any lines), else what failed."""
    actual = [a for a in actual if a.strip()]
    pos, skipping = 0, False
    for s in shown:
        if s.strip() in ("...", "…"):
            skipping = True
            continue
        while pos < len(actual) and not line_matches(s, actual[pos]):
            if not skipping:
                return f"expected {s!r}, got {actual[pos]!r}"
            pos += 1
        if pos == len(actual):
            return f"expected {s!r}, not in the output"
        pos, skipping = pos + 1, False
    return None


# ---------------------------------------------------------------- running


@pytest.fixture(scope="module")
def counts():
    c = {"console commands": 0, "sh commands": 0, "python snippets": 0, "python values checked": 0,
         "output lines compared": 0, "files shown and compared": 0, "not run (marked)": 0}
    yield c
    print("\nexamples: " + ", ".join(f"{v} {k}" for k, v in c.items()))


def _workdir(tmp_path: Path) -> Path:
    work = tmp_path / "work"
    (work / ".venv" / "bin").mkdir(parents=True)
    (work / "bin").mkdir()
    for name in ("src", "examples", "benchmarks"):
        (work / name).symlink_to(ROOT / name)
    shim = f'#!/bin/sh\nexec "{sys.executable}" -m rotorrub "$@"\n'
    for path in (work / ".venv" / "bin" / "rotorrub", work / "bin" / "rotorrub"):
        path.write_text(shim)
        path.chmod(0o755)
    return work


def _commands(block: Block) -> list[tuple[str, list[str]]]:
    """``(command, shown output lines)`` of a console or sh block."""
    out: list[tuple[str, list[str]]] = []
    if block.lang == "sh":
        return [(line.strip(), []) for line in block.text.splitlines() if line.strip() and not line.startswith(" ")]
    for line in block.text.splitlines():
        if line.startswith("$ "):
            out.append((line[2:].strip(), []))
        elif out:
            out[-1][1].append(line)
    return out


def _run(command: str, work: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PATH": f"{work / 'bin'}{os.pathsep}{os.environ.get('PATH', '')}", "COLUMNS": "100"}
    return subprocess.run(["bash", "-c", command], cwd=work, env=env, capture_output=True, text=True,
                          timeout=RUN_TIMEOUT)


def _shown_value_part(comment: str) -> str:
    """The leading value of a comment: ``"5.83, 6.64: full annular rub"`` → ``"5.83, 6.64"``."""
    m = re.match(r"""^\s*((?:≈\s*)?(?:[\[\](){},\s+\-−.\d eE]|'[^']*'|"[^"]*"|True|False|None|\.\.\.)+)""", comment)
    text = m.group(1).strip() if m else ""
    return text if re.search(r"\d|'|\"", text) else ""


def _numbers_of(value) -> list[float]:
    import numpy as np

    if isinstance(value, np.ndarray):
        return [float(n) for n in value.shape] + [float(v) for v in value.ravel()[:10000]]
    return [_value(t) for t in re.findall(NUMBER, repr(value))]


def _check_value(value, comment: str) -> str | None:
    shown = _shown_value_part(comment)
    if not shown:
        return None
    text = repr(value)
    for s in re.findall(r"'([^']*)'|\"([^\"]*)\"", shown):
        s = s[0] or s[1]
        if s not in text:
            return f"{s!r} not in {text[:200]}"
    pool = _numbers_of(value)
    for n in re.findall(NUMBER, re.sub(r"'[^']*'|\"[^\"]*\"", "", shown)):
        hit = next((k for k, v in enumerate(pool) if number_matches(n, v)), None)
        if hit is None:
            return f"{n} (to the digits shown) not in {text[:300]}"
        pool.pop(hit)
    return None


def _run_python(block: Block, work: Path, counts: dict) -> list[str]:
    problems = []
    source = textwrap.dedent(block.text)
    tree = ast.parse(source)
    comments = {tok.start[0]: tok.string.lstrip("#").strip()
                for tok in tokenize.generate_tokens(io.StringIO(source).readline) if tok.type == tokenize.COMMENT}
    namespace: dict = {"__name__": "__example__"}
    old = os.getcwd()
    os.chdir(work)
    try:
        for node in tree.body:
            code = compile(ast.Module([node], []), f"{block.where}", "exec")
            if isinstance(node, ast.Expr):
                value = eval(compile(ast.Expression(node.value), block.where, "eval"), namespace)
                comment = comments.get(node.end_lineno)
                if comment and _shown_value_part(comment):
                    counts["python values checked"] += 1
                    why = _check_value(value, comment)
                    if why:
                        problems.append(f"{block.where} line {node.lineno}: {why}")
            else:
                exec(code, namespace)
    finally:
        os.chdir(old)
    return problems


def all_blocks() -> list[Block]:
    return [b for path in doc_files() for b in parse_blocks(path)]


def test_a_needs_marker_skips_a_block_only_without_its_module(tmp_path):
    doc = tmp_path / "x.md"
    doc.write_text("<!-- example: needs json — stdlib -->\n```sh\nrotorrub --version\n```\n\n"
                   "<!-- example: needs no_such_module_xyz — an extra -->\n```sh\nrotorrub --version\n```\n")
    blocks = parse_blocks(doc)
    assert blocks[0].skip_all is None
    assert blocks[1].skip_all == "needs no_such_module_xyz (an extra), not installed"


def test_the_parser_reads_markers_and_numbers(tmp_path):
    doc = tmp_path / "x.md"
    doc.write_text('text\n<!-- example: not run — a synopsis -->\n```sh\nrotorrub sweep STUDY.toml\n```\n\n'
                   '<!-- example: not run "reproduce" — minutes -->\n```console\n$ rotorrub info a\n$ rotorrub reproduce\n```\n')
    blocks = [b for b in parse_blocks(doc)]
    assert blocks[0].skip_all == "a synopsis" and blocks[1].skip_lines == {"reproduce": "minutes"}
    assert line_matches("r_min 5.8280  r_max 6.6371", "r_min 5.82804 r_max   6.63709")
    assert not line_matches("r_min 5.8280", "r_min 5.8286")
    assert line_matches("peaks -1.0402 (6.23), +6.9000 (0.404)", "peaks -1.04019 (6.2341), +6.90000 (0.4036)")
    assert not line_matches("peaks -1.0402 (6.23)", "peaks -1.0402 (6.24)")
    assert not line_matches("motion full_rub_backward, quasi-periodic", "motion full_rub_backward, unsettled")
    assert output_matches(["a 1", "...", "c 3.0"], ["a 1.2", "b", "c 2.96"]) is None
    assert output_matches(["a 1", "c 3.0"], ["a 1.2", "b", "c 2.96"]) is not None
    assert _check_value((5.828, 6.637), "5.83, 6.64: full annular rub") is None
    assert _check_value((5.828, 6.637), "5.83, 6.65: full annular rub") is not None
    assert _check_value([0.0, -0.0578], "≈ [0, −0.058]") is None
    assert _shown_value_part("contact at 0.8720") == ""


def test_the_parser_finds_every_runnable_fence_of_every_doc(tmp_path):
    """Per file, the blocks found equal the runnable fences counted line by line (a fence with an info string,
    ```` ```python file=… ````, included: a miss would pair every later fence wrongly)."""
    doc = tmp_path / "x.md"
    doc.write_text("```python file=examples/x.py\nprint(1)\n```\n\n```sh\nrotorrub --version\n```\n")
    found = parse_blocks(doc)
    assert [(b.lang, b.file, b.text) for b in found] == [("python", "examples/x.py", "print(1)"),
                                                         ("sh", None, "rotorrub --version")]
    per_file = {}
    for path in doc_files():
        fences = sum(1 for line in path.read_text(encoding="utf-8").splitlines() if RUNNABLE_FENCE.match(line))
        per_file[path.name] = (len(parse_blocks(path)), fences)
    assert all(found == fences for found, fences in per_file.values()), per_file
    assert per_file["models.md"][0] >= 3  # its file, §4 and §5


def test_every_documented_example_runs_and_shows_what_it_prints(tmp_path_factory, counts):
    """Every block but those that need an extra (the ROSS examples: minutes; ``make test-long`` runs them)."""
    _check_blocks([b for b in all_blocks() if b.needs is None], tmp_path_factory, counts)
    assert counts["console commands"] > 0 and counts["python snippets"] > 0


@pytest.mark.long
def test_every_documented_example_that_needs_an_extra_runs_and_shows_what_it_prints(tmp_path_factory, counts):
    _check_blocks([b for b in all_blocks() if b.needs is not None], tmp_path_factory, counts)


def _check_blocks(blocks, tmp_path_factory, counts) -> None:
    problems = []
    for block in blocks:
        if block.skip_all is not None:
            counts["not run (marked)"] += max(1, len(_commands(block))) if block.lang != "python" else 1
            continue
        if block.file is not None:  # the file shown is the file: compared, not run (what uses it runs)
            counts["files shown and compared"] += 1
            shown = (ROOT / block.file).read_text(encoding="utf-8").rstrip("\n") if (ROOT / block.file).is_file() else None
            if shown != block.text.rstrip("\n"):
                problems.append(f"{block.where}: the block is not {block.file} as it is in the repository")
            continue
        work = _workdir(tmp_path_factory.mktemp("example"))
        if block.lang == "python":
            counts["python snippets"] += 1
            try:
                problems += _run_python(block, work, counts)
            except Exception as exc:  # an example that raises is a failure of the docs
                problems.append(f"{block.where}: {type(exc).__name__}: {exc}")
            continue
        for command, shown in _commands(block):
            if any(text in command for text in block.skip_lines):
                counts["not run (marked)"] += 1
                continue
            counts[f"{block.lang} commands"] += 1
            done = _run(command, work)
            printed = (done.stdout + done.stderr).splitlines()
            want = 2 if shown and shown[0].startswith("Error:") else 0
            if done.returncode != want:
                problems.append(f"{block.where}: `{command}` exited {done.returncode}, not {want}: "
                                f"{(done.stderr or done.stdout)[-600:]}")
                continue
            counts["output lines compared"] += sum(1 for s in shown if s.strip() not in ("...", "…", ""))
            why = output_matches(shown, printed)
            if why:
                problems.append(f"{block.where}: `{command}`: {why}")
    assert not problems, "\n".join(problems)
