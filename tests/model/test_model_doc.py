"""docs/model.md, the model's specification, holds every section the code's docstrings point to.

Docstrings cite it as ``docs/model.md §N`` (or, until the references are
rewritten, ``MODEL.md §N``) and by heading (``docs/model.md, "Motion classes"``).
Each cited section must be a heading of the document.
"""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "model.md"


def _headings() -> tuple[set[str], set[str]]:
    numbers, titles = set(), set()
    for line in DOC.read_text(encoding="utf-8").splitlines():
        m = re.match(r"#{2,4} (?:(\d+(?:\.\d+)*)\.? )?(.*)$", line)
        if m:
            if m.group(1):
                numbers.add(m.group(1))
            titles.add(m.group(2).strip())
    return numbers, titles


def _citations():
    for path in sorted((ROOT / "src" / "rotorrub").rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        for m in re.finditer(r"(?:docs/model\.md|MODEL\.md) §(\d+(?:\.\d+)*)", text):
            yield path.relative_to(ROOT), "§", m.group(1)
        for m in re.finditer(r'docs/model\.md, "([^"]+)"', text):
            yield path.relative_to(ROOT), "title", m.group(1)


def test_sections_one_to_five_and_the_corrections():
    numbers, _ = _headings()
    assert {"1", "2", "3", "4", "5", "3.1", "3.2", "3.3"} <= numbers


def test_every_cited_section_exists():
    numbers, titles = _headings()
    cited = list(_citations())
    assert cited, "no docstring cites the model's specification"
    missing = [(str(p), kind, ref) for p, kind, ref in cited
               if (ref not in numbers if kind == "§" else ref not in titles)]
    assert not missing, missing


def test_the_closed_form_values_are_the_formulas():
    """The numbers quoted in §4 follow from the formulas quoted there (defaults of §2)."""
    text = DOC.read_text(encoding="utf-8")
    jp, beta, m, e, zeta = 0.143, 1.32, 0.9285, 0.494, 0.01

    def fw_bw(om, k):
        root = (jp**2 * om**2 + 4 * k) ** 0.5
        return (jp * om + root) / 2, (-jp * om + root) / 2

    quoted = {f"{v:.4f}" for v in (*fw_bw(6.9, 1.0), *fw_bw(6.9, 1 + beta), fw_bw(4.0, 1 + beta)[1])}
    amp = m * e * 9.0 / abs(complex(1 - (1 - jp) * 9.0, 2 * zeta * 3.0))
    om, R = 6.9, 1.0
    b = beta + jp * R * om**2
    r = (b + (b * b + 4 * (1 + beta) * R**2 * om**2) ** 0.5) / (2 * (1 + beta))
    quoted |= {f"{amp:.4f}", f"{r:.2f}", f"{R * om / r:.3f}", f"{1 / (1 - jp) ** 0.5:.2f}"}
    for value in sorted(quoted):
        assert value in text, value
