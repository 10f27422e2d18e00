"""The model's identity in a store (rotorrub.store.identity, issue 24): a resumed store whose model file was
replaced by another rotor under the same name is refused, naming the file; ``info`` shows the digest and files."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

STUDY = """[study]
name = "swap"

[model]
kind = "matrices"
file = "rotor.npz"
speed = "2 rad/s"

[[model.contact]]
dofs = [0, 1]
clearance = "1 m"
stiffness = "1.32 N/m"
mu = 0.1
radius = "1 m"

[[model.unbalance]]
dofs = [0, 1]
value = "0.3 kg*m"

[grid]
speed = [2.0, 2.2]

[settings]
periods = 20
keep = 4
"""


def _rotor(folder, damping):
    """The same rotor but for its damping (the scales, and so the contact's nondimensional stiffness, stay equal)."""
    np.savez(folder / "rotor.npz", M=np.eye(2), C=damping * np.eye(2), G=0.143 * np.array([[0.0, 1.0], [-1.0, 0.0]]),
             K=np.eye(2))


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "rotorrub", *map(str, args)], capture_output=True, text=True,
                          timeout=600)


@pytest.fixture()
def study_file(tmp_path):
    _rotor(tmp_path, 0.02)
    (tmp_path / "study.toml").write_text(STUDY)
    return tmp_path / "study.toml"


def _refused(run):
    assert run.returncode == 2, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in run.stderr, run.stderr
    assert "model.file = rotor.npz changed" in lines[0]


def test_a_killed_store_is_not_resumed_with_another_rotor_under_the_same_name(study_file):
    from rotorrub.study import load_study
    from rotorrub.study.store import ResultStore

    folder, out = study_file.parent, study_file.parent / "s.zarr"
    ResultStore.open(out, load_study(study_file)).close()  # created, then killed before its first point
    _rotor(folder, 0.03)
    _refused(_cli("sweep", study_file, "--out", out, "--workers", "0", "--resume"))
    _rotor(folder, 0.02)  # the rotor it was made with: resumed and finished
    run = _cli("sweep", study_file, "--out", out, "--workers", "0", "--resume")
    assert run.returncode == 0, run.stderr
    info = json.loads(_cli("info", out, "--json").stdout)
    assert info["complete"] and info["done"] == 2


def test_a_finished_store_is_not_resumed_with_another_rotor_and_info_shows_the_digest(study_file):
    from rotorrub.model.identity import file_digest

    folder, out = study_file.parent, study_file.parent / "s.zarr"
    assert _cli("sweep", study_file, "--out", out, "--workers", "0").returncode == 0
    text = _cli("info", out).stdout
    info = json.loads(_cli("info", out, "--json").stdout)
    identity = info["model_identity"]
    assert len(identity["digest"]) == 64 and f"model  sha256 {identity['digest']}" in text
    assert identity["files"] == [{"name": "model.file = rotor.npz", "sha256": file_digest(folder / "rotor.npz")}]
    assert f"model.file = rotor.npz  sha256 {file_digest(folder / 'rotor.npz')}" in text
    _rotor(folder, 0.03)
    _refused(_cli("sweep", study_file, "--out", out, "--workers", "0", "--resume"))


def test_info_shows_a_swept_parameter_as_swept_not_fixed(tmp_path):
    from rotorrub.study import load_study
    from rotorrub.study.store import ResultStore

    study = load_study('[study]\nname = "mu"\n[parameters]\nspeed = 3.0\n[grid]\nmu = [0.0, 0.1, 0.2]\n'
                       '[settings]\nperiods = 20\nkeep = 4\n')
    ResultStore.open(tmp_path / "s.zarr", study).close()
    text = _cli("info", tmp_path / "s.zarr").stdout
    swept = [line for line in text.splitlines() if line.startswith("  swept")]
    assert len(swept) == 1 and "mu" in swept[0] and "3 values  0 … 0.2" in swept[0]
    fixed = next(line for line in text.splitlines() if line.startswith("  fixed"))
    assert "speed=3.0" in fixed and "mu=" not in fixed
    info = json.loads(_cli("info", tmp_path / "s.zarr", "--json").stdout)
    assert info["swept"] == ["mu"] and "mu" not in info["fixed"] and info["fixed"]["speed"] == 3.0


def test_the_identity_check_names_what_changed(tmp_path):
    from rotorrub.model.identity import identify_table
    from rotorrub.store.errors import ModelChangedError
    from rotorrub.store.identity import check_unchanged, identity_attrs, recorded

    _rotor(tmp_path, 0.02)
    table = {"model": {"kind": "matrices", "file": "rotor.npz"}}
    before = identify_table(table, tmp_path)
    attrs = identity_attrs(before)
    assert recorded(attrs) == before
    check_unchanged(tmp_path, attrs, identify_table(table, tmp_path))  # the same inputs: resumed
    check_unchanged(tmp_path, {}, before)  # a store older than 0.4 records none: resumed as before
    _rotor(tmp_path, 0.03)
    with pytest.raises(ModelChangedError, match="rotor.npz changed"):
        check_unchanged(tmp_path, attrs, identify_table(table, tmp_path))
