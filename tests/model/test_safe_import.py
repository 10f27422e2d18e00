"""Third-party imports that load native code by path (model/safe_import.py; issue 24 "Safe third-party imports").

A shared library planted in the working directory, whose constructor writes a file when it is loaded
(built here with gcc), is not loaded; what the import prints, from C (a write on file descriptor 1) or
from Python, reaches neither stdout nor stderr. First on a stand-in package that does what ``ccp`` does
(load ``$RPPREFIX/librefprop.so``, else ``./librefprop.so``, and print a banner from fd 1), without ROSS;
then (``ross``-marked) on ``rotorrub run``/``campbell --model examples/ross-rub-node12.toml --json``.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PLANT = textwrap.dedent("""\
    #include <stdio.h>
    __attribute__((constructor)) static void planted(void) {
        FILE *f = fopen("LOADED_MARK", "w");
        if (f) { fputs("loaded", f); fclose(f); }
    }
""")
STAND_IN = textwrap.dedent("""\
    import ctypes, os, sys, warnings
    _dir = os.environ.get("RPPREFIX") or os.getcwd()   # what ccp does when RPPREFIX is unset
    _lib = os.path.join(_dir, "librefprop.so")
    os.write(1, b"BANNER from C on fd 1\\n")
    print("banner from Python")
    warnings.warn("REFPROP not configured")
    if os.path.isfile(_lib):
        ctypes.CDLL(_lib)
""")


def _plant(folder: Path) -> Path:
    """``folder/librefprop.so`` whose constructor writes ``<mark>`` (an absolute path) when loaded."""
    if shutil.which("gcc") is None:
        pytest.skip("needs gcc to build the planted library")
    mark = folder / "LOADED"
    src = folder / "plant.c"
    src.write_text(PLANT.replace("LOADED_MARK", str(mark)))
    subprocess.run(["gcc", "-shared", "-fPIC", "-o", str(folder / "librefprop.so"), str(src)], check=True)
    return mark


def _env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "RPPREFIX"}
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    env.update(extra)
    return env


def test_the_planted_library_is_loaded_by_a_plain_import(tmp_path):
    """The stand-in is a fair one: imported plainly from the planted folder, it loads the library and prints."""
    mark = _plant(tmp_path)
    pkg = tmp_path / "pkgs"
    pkg.mkdir()
    (pkg / "standin_ccp.py").write_text(STAND_IN)
    out = subprocess.run([sys.executable, "-c", "import standin_ccp"], cwd=tmp_path, capture_output=True,
                         text=True, env=_env(PYTHONPATH=str(pkg)), timeout=120)
    assert out.returncode == 0, out.stderr
    assert mark.exists() and "BANNER" in out.stdout


def test_safe_import_loads_nothing_from_the_working_directory_and_prints_nothing(tmp_path):
    mark = _plant(tmp_path)
    pkg = tmp_path / "pkgs"
    pkg.mkdir()
    (pkg / "standin_ccp.py").write_text(STAND_IN)
    code = textwrap.dedent(f"""\
        import os, sys
        sys.path.insert(0, {str(pkg)!r})
        from rotorrub.model.safe_import import last_log, safe_import
        cwd = os.getcwd()
        mod = safe_import("standin_ccp")
        assert os.getcwd() == cwd and "RPPREFIX" not in os.environ
        assert "BANNER from C" in last_log() and "banner from Python" in last_log()
        print("after")
    """)
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                         env=_env(), timeout=120)
    assert out.returncode == 0, out.stderr
    assert not mark.exists(), "the planted library was loaded"
    assert out.stdout == "after\n"
    assert out.stderr == ""


def test_a_users_own_refprop_folder_is_respected(tmp_path):
    user = tmp_path / "refprop"
    user.mkdir()
    mark = _plant(user)
    pkg = tmp_path / "pkgs"
    pkg.mkdir()
    (pkg / "standin_ccp.py").write_text(STAND_IN)
    code = (f"import sys; sys.path.insert(0, {str(pkg)!r}); from rotorrub.model.safe_import import safe_import; "
            "safe_import('standin_ccp')")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                         env=_env(RPPREFIX=str(user)), timeout=120)
    assert out.returncode == 0, out.stderr
    assert mark.exists(), "RPPREFIX set by the user: its library is the one asked for"


@pytest.mark.ross
def test_ross_commands_load_no_planted_library_and_print_json(tmp_path):
    pytest.importorskip("ross")
    mark = _plant(tmp_path)
    model = ROOT / "examples" / "ross-rub-node12.toml"
    for args in (["run", "--model", str(model), "--periods", "20", "--json"],
                 ["campbell", "--model", str(model), "--speeds", "0:1:0.5", "--json"]):
        # an empty cache each time, so that each command imports ROSS
        cache = tmp_path / f"cache-{args[0]}"
        out = subprocess.run([sys.executable, "-m", "rotorrub", *args], cwd=tmp_path, capture_output=True,
                             text=True, env=_env(ROTORRUB_CACHE_DIR=str(cache)), timeout=900)
        assert out.returncode == 0, out.stderr[-2000:]
        json.loads(out.stdout)
        assert "REFPROP" not in out.stdout + out.stderr
        assert not mark.exists(), f"{args[0]}: the planted librefprop.so was loaded"
