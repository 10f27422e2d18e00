"""docs/models.md runs as written: its model listing is examples/jeffcott.py, and its Python example executes."""

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "models.md"


def _blocks():
    return re.findall(r"```python([^\n]*)\n(.*?)```", DOC.read_text(encoding="utf-8"), flags=re.S)


def test_the_listing_is_the_example_file():
    listings = [(tag, code) for tag, code in _blocks() if "file=" in tag]
    assert listings, "docs/models.md lists no model file"
    for tag, code in listings:
        path = ROOT / tag.split("file=")[1].strip()
        assert code == path.read_text(encoding="utf-8"), f"docs/models.md's listing of {path.name} differs"


def test_the_python_example_runs(monkeypatch):
    examples = [code for tag, code in _blocks() if "file=" not in tag]
    assert examples
    monkeypatch.chdir(ROOT)
    for code in examples:
        exec(compile(code, str(DOC), "exec"), {"__name__": "docs_models"})


def test_every_command_of_the_doc_names_a_file_that_exists():
    text = DOC.read_text(encoding="utf-8")
    for name in set(re.findall(r"examples/[\w.-]+", text)):
        assert (ROOT / name).exists(), name
    assert os.path.exists(ROOT / "examples" / "jeffcott-study.toml")
