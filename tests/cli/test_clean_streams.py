"""Clean streams: ordinary commands print no library warnings on stderr (rotorrub.cli._warnings).

Each command runs as a user types it (``rotorrub.cli.main``, every warning
enabled and recorded, the file descriptors captured, so that worker processes
count too),
on the built-in rotor and on the matrices model of ``examples/``; stderr must
be empty. On main at b30a259 ``basin --out`` printed three
``ZarrUserWarning: Object at rotorrub.… is not recognized`` lines.
"""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import pytest

from rotorrub.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

STUDY = """
[study]
name = "streams"
{model}
[grid]
speed = [5.5, 6.9]
{mu}
[settings]
periods = 120
keep = 20
samples_per_period = 16
"""

COMMANDS = {
    "run": ["run", "--speed", "6.9", "--e", "0.353", "--mu", "0.1", "--periods", "100", "--keep", "20",
            "--plot", "{tmp}/p.png"],
    "sweep+info+plot": ["sweep", "{tmp}/study.toml", "--out", "{tmp}/s.zarr", "--workers", "1", "--quiet"],
    "basin": ["basin", "--speed", "3.39", "--e", "0.353", "--mu", "0.1", "--x", "phi_x:-2:2:3", "--y", "phi_y:-2:2:3",
              "--periods", "100", "--out", "{tmp}/b.zarr", "--plot", "{tmp}/b.png"],
    "branch": ["branch", "--from", "orbit", "--speed", "8", "--e", "0.353", "--mu", "0.1", "--vary", "speed", "--to",
               "7.5", "--max-points", "10", "--plot", "{tmp}/br.png"],
    "runup": ["runup", "--from", "6", "--to", "6.5", "--rate", "5e-2", "--e", "0.353", "--mu", "0.1",
              "--out", "{tmp}/r.zarr", "--plot", "{tmp}/r.png"],
    "model run": ["run", "--model", "{tmp}/overhung-as-matrices.toml", "--periods", "100", "--keep", "20"],
    "model sweep+info+plot": ["sweep", "{tmp}/mstudy.toml", "--out", "{tmp}/m.zarr", "--workers", "1", "--quiet"],
    "model basin": ["basin", "--model", "{tmp}/overhung-as-matrices.toml", "--speed", "3.39", "--x", "q1:-2:2:3",
                    "--y", "q2:-2:2:3", "--periods", "100"],
    "model branch": ["branch", "--model", "{tmp}/overhung-as-matrices.toml", "--speed", "6.9", "--to", "6.8",
                     "--max-points", "5"],
}


def _main(args) -> int:
    with pytest.raises(SystemExit) as done:
        main(args)
    return done.value.code


@pytest.mark.parametrize("name", list(COMMANDS))
def test_an_ordinary_command_prints_no_library_warning(name, tmp_path, capfd):
    for suffix in ("toml", "npz"):
        shutil.copy(EXAMPLES / f"overhung-as-matrices.{suffix}", tmp_path)
    (tmp_path / "study.toml").write_text(STUDY.format(model="[parameters]\ne = 0.353", mu="mu = [0.0, 0.1]"))
    (tmp_path / "mstudy.toml").write_text(STUDY.format(model='[model]\nfile = "overhung-as-matrices.toml"', mu=""))
    args = [a.format(tmp=tmp_path) for a in COMMANDS[name]]
    with warnings.catch_warnings(record=True) as seen:  # what would reach stderr in this process is recorded
        warnings.simplefilter("always")  # a warning shown once per process elsewhere must show here
        codes = [_main(args)]
        if "sweep" in name:
            store = args[args.index("--out") + 1]
            codes.append(_main(["info", store]))
            codes.append(_main(["plot", store, "--kind", "bifurcation", "--out", str(tmp_path / "bif.png")]))
    out, err = capfd.readouterr()
    assert set(codes) <= {0, 1}, (codes, out[-2000:], err[-2000:])  # 1: e.g. a branch that cannot start here
    from rotorrub.cli._warnings import from_library

    assert [str(w.message) for w in seen if from_library(w.category, w.filename)] == []
    assert err == "", err  # worker processes included


def test_library_warnings_are_recognised_and_rotorrubs_own_are_kept():
    from rotorrub.cli._warnings import from_library

    class ZarrUserWarning(UserWarning):
        pass

    ZarrUserWarning.__module__ = "zarr.errors"
    assert from_library(ZarrUserWarning, "/x/site-packages/zarr/core/group.py")
    assert from_library(UserWarning, "/venv/lib/python3.11/site-packages/distributed/client.py")
    assert not from_library(UserWarning, "/work/src/rotorrub/study/store.py")
    assert not from_library(RuntimeWarning, "/venv/lib/python3.11/site-packages/rotorrub/solver/compat.py")
