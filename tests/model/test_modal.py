"""The modal basis (rotorrub.model.modal; docs/ndof.md §2): decoupled dofs left out of it.

A three-dof system whose middle dof is a free rigid body decoupled from the
two others (a ROSS rotor's axial or torsional dof in small): ``M = I``,
``K`` = [[2, 0, −1], [0, 0, 0], [−1, 0, 2]], so the two coupled dofs have
``ω² = 1`` (in phase) and ``ω² = 3`` (out of phase) and the middle one
``ω = 0``. Left out, it leaves exactly those two modes, 0 on its row.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorrub.model.modal import coupling, modal_basis
from rotorrub.model.ndof import ContactSpec, build
from rotorrub.model.parameters import ParameterError

M = np.eye(3)
K = np.array([[2.0, 0.0, -1.0], [0.0, 0.0, 0.0], [-1.0, 0.0, 2.0]])


def test_coupling_is_the_largest_entry_of_the_off_diagonal_blocks():
    assert coupling({"M": M, "K": K}, [1]) == {"M": 0.0, "K": 0.0}
    assert coupling({"K": K}, [0]) == {"K": 1.0}
    Kc = K.copy()
    Kc[1, 2] = Kc[2, 1] = -1e-300  # the least coupling counts
    assert coupling({"K": Kc}, [1]) == {"K": 1e-300}


def test_without_a_drop_the_rigid_mode_is_the_lowest():
    basis = modal_basis(M, K, None)
    np.testing.assert_allclose(basis.omega, [0.0, 1.0, math.sqrt(3.0)], atol=1e-12)
    assert basis.dropped == () and basis.n_basis_dofs == 3


def test_a_decoupled_dof_dropped_leaves_the_modes_of_the_others():
    basis = modal_basis(M, K, None, drop=[1])
    np.testing.assert_allclose(basis.omega, [1.0, math.sqrt(3.0)], rtol=1e-14)
    assert basis.dropped == (1,) and basis.n_dofs == 3 and basis.n_basis_dofs == 2 and not basis.truncated
    phi = basis.shapes
    assert np.all(phi[1] == 0.0)
    s = 1.0 / math.sqrt(2.0)  # in phase, then out of phase; the largest entry positive
    np.testing.assert_allclose(phi[[0, 2]], [[s, s], [s, -s]], atol=1e-14)
    np.testing.assert_allclose(phi.T @ M @ phi, np.eye(2), atol=1e-14)
    one = modal_basis(M, K, 1, drop=[1])
    assert one.truncated and one.n_kept == 1 and one.omega_all.size == 2


def test_a_coupled_dof_is_not_dropped_and_modes_count_the_basis_dofs():
    Kc = K.copy()
    Kc[0, 1] = Kc[1, 0] = -0.5
    with pytest.raises(ValueError, match="coupled"):
        modal_basis(M, Kc + np.diag([0.0, 1.0, 0.0]), None, drop=[1])
    with pytest.raises(ParameterError, match=r"1 to the number of dofs in the basis \(2: 3 less 1") as err:
        modal_basis(M, K, 3, drop=[1])
    assert err.value.field == "model.modes"


def test_build_drops_only_exactly_decoupled_dofs_without_contact_or_force():
    C, G = 0.02 * M, np.zeros((3, 3))
    contact = [ContactSpec(dofs=(0, 2), clearance=1.0, stiffness=1.0)]
    model = build(M, C, G, K, contact, drop_dofs=[1])
    assert model.n_modes == 2 and model.scales.time_s == pytest.approx(1.0, rel=1e-14)  # ω1 = 1
    assert model.modal_report()["decoupled_dofs"] == 1 and model.modal_report()["truncated"]["count"] == 0
    assert model.describe()["reduction"]["decoupled_dofs"] == 1
    Cc = C.copy()
    Cc[1, 2] = 1e-9
    with pytest.raises(ParameterError, match="C 1e-09") as err:
        build(M, Cc, G, K, contact, drop_dofs=[1])
    assert err.value.field == "drop_dofs"
    with pytest.raises(ParameterError) as err:
        build(M, C, G, K, [ContactSpec(dofs=(0, 1), clearance=1.0, stiffness=1.0)], drop_dofs=[1])
    assert err.value.field == "contact[0].dofs"
    with pytest.raises(ParameterError) as err:
        build(M, C, G, K, contact, gravity_force=np.array([0.0, -9.81, 0.0]), drop_dofs=[1])
    assert err.value.field == "model.gravity"
