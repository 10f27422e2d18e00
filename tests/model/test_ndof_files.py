"""Model files of the N-DOF rotor (model/ndof_files.py): each bad key refused with its dotted name, before any work."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from rotorrub.model.ndof import from_table
from rotorrub.model.parameters import ParameterError

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _good():
    return {
        "model": {"kind": "matrices", "file": "overhung-as-matrices.npz", "speed": "6.9 rad/s"},
        "contact": [{"dofs": [0, 1], "clearance": "1 m", "stiffness": "1.32 N/m", "mu": 0.1, "radius": "1 m",
                     "v_min": "0.01 m/s"}],
        "unbalance": [{"dofs": [0, 1], "value": "0.3277605 kg*m", "phase": "0 deg"}],
    }


def test_good_file_and_units():
    m = from_table(_good(), EXAMPLES)
    assert m.speed == pytest.approx(6.9)
    assert m.contacts[0].name == "dofs [0, 1]"
    t = _good()
    t["contact"][0]["clearance"] = "2 m"
    t["contact"][0]["law"] = "hertz"
    t["contact"][0]["stiffness"] = "3 N/m^1.5"
    t["unbalance"][0]["phase"] = "90 deg"
    m2 = from_table(t, EXAMPLES)
    assert m2.scales.length_m == 2.0
    c = m2.contact_values[0]
    assert c.hertz and c.exponent == 1.5 and c.clearance == 1.0
    assert c.stiffness == pytest.approx(3.0 * 2.0**1.5 / m2.scales.force_N)
    # phase 90°: the unbalance points along y at θ = 0 (M = I, so the modal forcing is the physical one over L)
    me = 0.3277605 / 2.0
    np.testing.assert_allclose(m2.uc, [0.0, me], atol=1e-15)
    np.testing.assert_allclose(m2.us, [-me, 0.0], atol=1e-15)


@pytest.mark.parametrize("path, value, key", [
    (("model", "kind"), "fe", "model.kind"),
    (("model", "modes"), 0, "model.modes"),
    (("model", "modes"), 3, "model.modes"),
    (("model", "file"), "missing.npz", "model.file"),
    (("model", "speed"), "50 Hz", "model.speed"),
    (("model", "colour"), "red", "model.colour"),
    (("contact", 0, "clearance"), "1 kg", "contact[0].clearance"),
    (("contact", 0, "clearance"), "-1 m", "contact[0].clearance"),
    (("contact", 0, "stiffness"), "1 N", "contact[0].stiffness"),
    (("contact", 0, "dofs"), [0, 7], "contact[0].dofs"),
    (("contact", 0, "dofs"), [0], "contact[0].dofs"),
    (("contact", 0, "node"), 3, "contact[0].node"),
    (("contact", 0, "mu"), -0.1, "contact[0].mu"),
    (("contact", 0, "friction"), "coulomb", "contact[0].friction"),
    (("contact", 0, "law"), "cubic", "contact[0].law"),
    (("contact", 0, "exponent"), 1.5, "contact[0].exponent"),
    (("contact", 0, "offset"), ["1 m"], "contact[0].offset"),
    (("contact", 0, "stator_mass"), "1 kg", "contact[0].stator_mass"),
    (("contact", 0, "radius"), "1 s", "contact[0].radius"),
    (("contact", 0, "tilt"), 1, "contact[0].tilt"),
    (("unbalance", 0, "value"), "1 kg", "unbalance[0].value"),
    (("unbalance", 0, "dofs"), [2, 3], "unbalance[0].dofs"),
    (("unbalance", 0, "phase"), "1 m", "unbalance[0].phase"),
])
def test_bad_key_named(path, value, key):
    t = copy.deepcopy(_good())
    target = t
    for k in path[:-1]:
        target = target[k]
    target[path[-1]] = value
    with pytest.raises(ParameterError) as err:
        from_table(t, EXAMPLES)
    assert err.value.field == key, str(err.value)


def test_missing_contact_and_radius():
    t = _good()
    t["contact"] = []
    with pytest.raises(ParameterError, match=r"^contact:"):
        from_table(t, EXAMPLES)
    t = _good()
    del t["contact"][0]["radius"]
    with pytest.raises(ParameterError, match=r"^contact\[0\]\.radius:"):
        from_table(t, EXAMPLES)


def test_npz_without_arrays(tmp_path):
    np.savez(tmp_path / "bad.npz", M=np.eye(2))
    t = _good()
    t["model"]["file"] = "bad.npz"
    with pytest.raises(ParameterError, match=r"^model\.file: .*lacks"):
        from_table(t, tmp_path)


def test_singular_mass_refused(tmp_path):
    np.savez(tmp_path / "s.npz", M=np.diag([1.0, 0.0]), C=np.zeros((2, 2)), G=np.zeros((2, 2)), K=np.eye(2))
    t = _good()
    t["model"]["file"] = "s.npz"
    with pytest.raises(ParameterError, match=r"^model\.M: singular"):
        from_table(t, tmp_path)
