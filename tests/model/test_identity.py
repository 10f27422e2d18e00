"""Model identity by content (model/identity.py): a changed byte of a named file, a changed value or table
changes the digest and is named; layout and comments of the TOML do not."""

from __future__ import annotations

import numpy as np

from rotorrub.model.identity import ModelIdentity, identify_file


def _files(tmp_path, damping=0.02):
    np.savez(tmp_path / "r.npz", M=np.eye(2), C=damping * np.eye(2), G=np.zeros((2, 2)), K=np.eye(2))
    (tmp_path / "r.toml").write_text('[model]\nkind = "matrices"\nfile = "r.npz"\n\n[[contact]]\ndofs = [0, 1]\n'
                                     'clearance = "1 m"\nstiffness = "1 N/m"\n')
    return tmp_path / "r.toml"


def test_same_inputs_same_digest_and_round_trip(tmp_path):
    path = _files(tmp_path)
    a, b = identify_file(path, {"speed": "1500 rpm"}), identify_file(path, {"speed": "1500 rpm"})
    assert a == b and len(a.digest) == 64
    assert ModelIdentity.from_attrs(a.to_attrs()) == a
    # comments and layout are not inputs
    path.write_text("# a comment\n" + path.read_text().replace("\n\n", "\n"))
    assert identify_file(path, {"speed": "1500 rpm"}).digest == a.digest


def test_a_changed_file_is_named(tmp_path):
    path = _files(tmp_path)
    before = identify_file(path)
    _files(tmp_path, damping=0.03)  # the same name, another rotor (only its damping differs)
    after = identify_file(path)
    assert after.digest != before.digest
    assert "model.file = r.npz changed" in before.difference(after)


def test_values_and_table_changes_are_named(tmp_path):
    path = _files(tmp_path)
    a = identify_file(path, {"speed": "1500 rpm"})
    b = identify_file(path, {"speed": "1600 rpm"})
    assert "values changed" in a.difference(b)
    path.write_text(path.read_text().replace('"1 N/m"', '"2 N/m"'))
    c = identify_file(path, {"speed": "1500 rpm"})
    assert a.difference(c) == "the model table changed"
    assert a.difference(a) is None
