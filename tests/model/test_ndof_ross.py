"""A ROSS rotor file as an N-DOF model (kind "ross"; optional extra ``rotorrub[ross]``, skipped without it).

On ``ross.rotor_example_with_damping()`` saved by ROSS's ``Rotor.save`` and
read back (the issue's case: rub at node 12, unbalance 5e-4 kg m at node 12),
against ROSS's own analyses, independent of rotorrub's code:

* the kept modes' damped natural frequencies at 1200 rpm within 0.5 % of
  ROSS's ``run_modal`` (N = 12, ROSS's pseudo-modal basis);
* the linear unbalance response at node 12 within 1 % of ROSS's
  ``run_unbalance_response`` (N = 12), and to 1e-7 with every dof kept (the
  same equations: an exact change of coordinates);
* the contact's dofs, the default radius (the shaft's at the node, as ROSS's
  rubbing takes it) and the refusal of a node out of range.
"""

from __future__ import annotations

import contextlib
import io
import math
import warnings

import numpy as np
import pytest

ross = pytest.importorskip("ross")
pytestmark = pytest.mark.ross

from rotorrub.bridges.ross import unbalance_speed_keyword  # noqa: E402
from rotorrub.model.ndof import from_table  # noqa: E402
from rotorrub.model.parameters import ParameterError  # noqa: E402

RPM = 1200.0
SPEED = RPM * math.pi / 30


def _table(modes, rpm=RPM, node=12):
    return {
        "model": {"kind": "ross", "rotor": "rotor.toml", **({"modes": modes} if modes else {}), "speed": f"{rpm} rpm"},
        "contact": [{"node": node, "clearance": "79.5 um", "stiffness": "1.1e6 N/m", "damping": "0 N*s/m", "mu": 0.0}],
        "unbalance": [{"node": 12, "value": "5e-4 kg*m", "phase": "0 deg"}],
    }


@pytest.fixture(scope="module")
def rotor():
    return ross.rotor_example_with_damping()


@pytest.fixture(scope="module")
def folder(rotor, tmp_path_factory):
    path = tmp_path_factory.mktemp("ross")
    rotor.save(path / "rotor.toml")
    return path


@pytest.fixture(scope="module")
def model12(folder):
    return from_table(_table(12), folder)


def test_contact_dofs_radius_and_scales(model12, rotor):
    assert model12.contact_dofs == ((rotor.number_dof * 12, rotor.number_dof * 12 + 1),)
    elem = [e for e in rotor.shaft_elements if e.n == 12][0]
    assert model12.contact_values[0].radius * model12.scales.length_m == pytest.approx(elem.odl / 2, rel=1e-14)
    assert model12.scales.length_m == pytest.approx(79.5e-6)
    # the time unit: the first bending mode, ≈ 29 Hz (not the rigid axial/torsional modes kept with it)
    assert 1.0 / (2 * math.pi * model12.scales.time_s) == pytest.approx(28.93, rel=1e-3)
    assert model12.speed * (1.0 / model12.scales.time_s) == pytest.approx(SPEED, rel=1e-14)


def test_kept_frequencies_against_run_modal(model12, rotor):
    with contextlib.redirect_stdout(io.StringIO()):
        modal = rotor.run_modal(SPEED, num_modes=40)
    wd = np.sort(np.asarray(modal.wd)) / (2 * math.pi)
    rows = model12.modal_report()["eigenvalues"]
    assert len(rows) == 10  # 12 modes: 10 bending modes and the rigid axial and torsional ones
    for row in rows:
        ref = wd[np.argmin(np.abs(wd - row["frequency_hz"]))]
        assert row["frequency_hz"] == pytest.approx(ref, rel=5e-3)
    # the lowest ones much closer: the truncation acts on the top of the kept band
    assert rows[0]["frequency_hz"] == pytest.approx(wd[np.argmin(np.abs(wd - rows[0]["frequency_hz"]))], rel=1e-4)


@pytest.mark.parametrize("rpm", [1200.0, 2000.0])
def test_linear_unbalance_response_against_ross(folder, rotor, rpm):
    w = rpm * math.pi / 30
    with contextlib.redirect_stdout(io.StringIO()):
        res = rotor.run_unbalance_response(node=[12], unbalance_magnitude=[5e-4], unbalance_phase=[0.0],
                                           **{unbalance_speed_keyword(rotor.run_unbalance_response): [w]})
    at = rotor.number_dof * 12
    ref = np.asarray(res.forced_resp)[at:at + 2, 0]
    m12 = from_table(_table(12, rpm), folder)
    x12 = m12.unbalance_response(m12.contact_dofs[0])
    np.testing.assert_allclose(np.abs(x12), np.abs(ref), rtol=1e-2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = from_table(_table(None, rpm), folder)
    xf = full.unbalance_response(full.contact_dofs[0])
    np.testing.assert_allclose(xf, ref, rtol=1e-7)


def test_node_out_of_range(folder, rotor):
    with pytest.raises(ParameterError) as err:
        from_table(_table(12, node=len(rotor.nodes)), folder)
    assert err.value.field == "contact[0].node"


def test_unreadable_rotor_file(tmp_path):
    (tmp_path / "rotor.toml").write_text("not a rotor = 1\n")
    with pytest.raises(ParameterError) as err:
        from_table(_table(12), tmp_path)
    assert err.value.field == "model.rotor"
