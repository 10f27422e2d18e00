"""The version has one place (rotorrub.__version__): pyproject reads it, --version prints it, the changelog names it."""

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import rotorrub

ROOT = Path(__file__).resolve().parents[1]


def test_the_version_is_read_from_one_place():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in project["project"] and "version" in project["project"]["dynamic"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "rotorrub.__version__"}
    assert re.fullmatch(r"\d+\.\d+\.\d+", rotorrub.__version__)
    out = subprocess.run([sys.executable, "-m", "rotorrub", "--version"], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and rotorrub.__version__ in out.stdout


def test_the_changelog_opens_with_this_version():
    first = next(line for line in (ROOT / "CHANGELOG.md").read_text().splitlines() if line.startswith("## "))
    assert first == f"## {rotorrub.__version__}"
