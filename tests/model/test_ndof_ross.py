"""A ROSS rotor file as an N-DOF model (kind "ross"; optional extra ``rotorrub[ross]``, skipped without it).

On ``ross.rotor_example_with_damping()`` saved by ROSS's ``Rotor.save`` and
read back (the issue's case: rub at node 12, unbalance 5e-4 kg m at node 12),
against ROSS's own analyses, independent of rotorrub's code:

* the axial and torsional dofs exactly decoupled from the lateral ones in
  ROSS's own ``M, C, G, K`` (their blocks are 0), and so left out of the
  modal basis: the kept modes are the lowest lateral modes of the full
  problem, none of them the rigid axial or torsional mode;
* the kept modes' damped natural frequencies at 1200 rpm within 0.5 % of
  ROSS's ``run_modal`` (N = 9: the lateral modes of ROSS's pseudo-modal basis
  of 12, whose other three are the rigid axial and torsional modes and the
  first torsional one);
* the linear unbalance response at node 12 within 1 % of ROSS's
  ``run_unbalance_response`` (N = 9), and to 1e-7 with every lateral dof
  kept (the same equations: an exact change of coordinates);
* the matrices summed as ROSS sums them (to rounding), and the model the
  same bits in processes with other hash seeds and BLAS thread counts;
* the contact's dofs, the default radius (the shaft's at the node, as ROSS's
  rubbing takes it) and the refusal of a node out of range.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

ross = pytest.importorskip("ross")
pytestmark = pytest.mark.ross

from rotorrub.bridges.ross import unbalance_speed_keyword  # noqa: E402
from rotorrub.model.ndof import from_table  # noqa: E402
from rotorrub.model.ndof_ross import ASSEMBLY_RTOL, assemble  # noqa: E402
from rotorrub.model.parameters import ParameterError  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
RPM = 1200.0
LATERAL = ("x", "y", "alpha", "beta")  # ROSS's names of the lateral dofs; the others: z (axial), theta (torsion)
SPEED = RPM * math.pi / 30


def _table(modes, rpm=RPM, node=12):
    return {
        "model": {"kind": "ross", "rotor": "rotor.toml", **({"modes": modes} if modes else {}), "speed": f"{rpm} rpm"},
        "contact": [{"node": node, "clearance": "79.5 um", "stiffness": "1.1e6 N/m", "damping": "0 N*s/m", "mu": 0.0}],
        "unbalance": [{"node": 12, "value": "5e-4 kg*m", "phase": "0 deg"}],
    }


@pytest.fixture(scope="module", autouse=True)
def _own_cache(tmp_path_factory):
    """The ROSS tables cached in a folder of this module's (model/ross_cache.py), not the user's."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("ROTORRUB_CACHE_DIR", str(tmp_path_factory.mktemp("ross-cache")))
        yield


@pytest.fixture(scope="module")
def rotor():
    return ross.rotor_example_with_damping()


@pytest.fixture(scope="module")
def folder(rotor, tmp_path_factory):
    path = tmp_path_factory.mktemp("ross")
    rotor.save(path / "rotor.toml")
    return path


@pytest.fixture(scope="module")
def model9(folder):
    return from_table(_table(9), folder)


def _dof_names(rotor):
    names = {}
    for elm in rotor.elements:
        for name, index in elm.dof_global_index.items():
            names[int(index)] = name.rsplit("_", 1)[0]
    return names


def test_axial_and_torsional_dofs_are_decoupled_and_left_out_of_the_basis(model9, rotor):
    names = _dof_names(rotor)
    lateral = [i for i in range(rotor.ndof) if names[i] in LATERAL]
    other = [i for i in range(rotor.ndof) if names[i] not in LATERAL]
    assert len(lateral) == 4 * len(rotor.nodes) and len(other) == 2 * len(rotor.nodes)
    for name, a in {"M": rotor.M(SPEED), "C": rotor.C(SPEED), "G": rotor.G(), "K": rotor.K(SPEED)}.items():
        a = np.asarray(a)
        assert np.abs(a[np.ix_(lateral, lateral)]).max() > 0.0, name
        assert np.all(a[np.ix_(lateral, other)] == 0.0) and np.all(a[np.ix_(other, lateral)] == 0.0), name
    b = model9.basis
    assert b.dropped == tuple(other) and b.n_basis_dofs == len(lateral) and b.n_kept == 9
    assert np.all(b.shapes[other] == 0.0)
    # the kept shapes span the lateral columns of ROSS's own pseudo-modal basis of 12 (every dof; its other
    # three columns, the rigid axial and torsional modes and the first torsional one, move no lateral dof)
    from ross.model_reduction import ModelReduction

    psi = np.asarray(ModelReduction(rotor=rotor, speed=SPEED, method="pseudomodal", num_modes=12).transf_matrix)
    moves = np.sum(psi[lateral] ** 2, axis=0) > 0.5 * np.sum(psi**2, axis=0)
    assert np.count_nonzero(moves) == 9 and not moves[:2].any()
    psi = psi[:, moves]
    M = np.asarray(rotor.M(SPEED))
    phi = b.shapes
    np.testing.assert_allclose(psi @ (psi.T @ M @ phi), phi, atol=1e-8 * np.abs(phi).max())
    assert b.omega[0] / (2 * math.pi) == pytest.approx(28.93, rel=1e-3)
    assert model9.modal_report()["decoupled_dofs"] == len(other)


def test_matrices_summed_as_ross_sums_them(rotor):
    ours = assemble(rotor, SPEED)
    theirs = (rotor.M(SPEED), rotor.C(SPEED), rotor.G(), rotor.K(SPEED))
    for a, b in zip(ours, theirs):
        b = np.asarray(b)
        assert np.abs(a - b).max() <= ASSEMBLY_RTOL * np.abs(b).max()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning: rotorrub's sums are used
        assemble(rotor, SPEED)


class _OtherAssembly:
    """``rotor`` with a mass matrix that its elements do not sum to (a ROSS that assembles otherwise)."""

    def __init__(self, rotor):
        self._rotor = rotor

    def __getattr__(self, name):
        return getattr(self._rotor, name)

    def M(self, frequency=None):
        M = np.array(self._rotor.M(frequency))
        M[0, 0] *= 1.0 + 1e-9
        return M


def test_a_ross_that_sums_otherwise_is_used_as_it_is_with_a_warning(rotor):
    other = _OtherAssembly(rotor)
    with pytest.warns(RuntimeWarning, match=r"does not reproduce this ROSS's .* M, so ROSS's own matrices are used"):
        M, C, G, K = assemble(other, SPEED)
    np.testing.assert_array_equal(M, other.M(SPEED))
    np.testing.assert_array_equal(K, rotor.K(SPEED))


BUILD = """
import hashlib, sys, tomllib, warnings
from pathlib import Path
import numpy as np
warnings.simplefilter("ignore")
from rotorrub.model.ndof import from_table
path = Path(sys.argv[1])
model = from_table(tomllib.loads(path.read_text()), path.parent)
h = hashlib.sha256()
for a in (*model.full, model.basis.shapes, model.basis.omega_all, model.pack()):
    h.update(np.ascontiguousarray(a).tobytes())
print("BITS", h.hexdigest())
"""


def test_the_model_is_the_same_bits_in_every_process(tmp_path):
    """Built in fresh processes with other string hash seeds and BLAS thread counts: the same bits.

    ROSS sums its mass and gyroscopic matrices over a set of elements, in an
    order that follows PYTHONHASHSEED (seeds 0 and 1 differ on this rotor),
    and OpenBLAS's eigh follows its thread count. Each process with a cache
    folder of its own, so that each reads the rotor with ROSS.
    """
    example = ROOT / "examples" / "ross-rub-node12-mu03.toml"
    bits = []
    for i, env in enumerate(({"PYTHONHASHSEED": "0"},
                             {"PYTHONHASHSEED": "1", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"},
                             {"PYTHONHASHSEED": "2", "OPENBLAS_NUM_THREADS": "2"})):
        env = {**env, "ROTORRUB_CACHE_DIR": str(tmp_path / f"cache{i}")}
        out = subprocess.run([sys.executable, "-c", BUILD, str(example)], capture_output=True, text=True, timeout=900,
                             env={**os.environ, **env})  # a slow import of ROSS on a loaded machine: a long timeout
        assert out.returncode == 0, (env, out.stderr[-2000:])
        bits.append([line for line in out.stdout.splitlines() if line.startswith("BITS ")])  # ROSS prints too
    assert len(bits[0]) == 1 and bits[0] == bits[1] == bits[2], bits


def test_contact_dofs_radius_and_scales(model9, rotor):
    assert model9.contact_dofs == ((rotor.number_dof * 12, rotor.number_dof * 12 + 1),)
    elem = [e for e in rotor.shaft_elements if e.n == 12][0]
    assert model9.contact_values[0].radius * model9.scales.length_m == pytest.approx(elem.odl / 2, rel=1e-14)
    assert model9.scales.length_m == pytest.approx(79.5e-6)
    # the time unit: the first bending mode, ≈ 29 Hz
    assert 1.0 / (2 * math.pi * model9.scales.time_s) == pytest.approx(28.93, rel=1e-3)
    assert model9.speed * (1.0 / model9.scales.time_s) == pytest.approx(SPEED, rel=1e-14)


def test_kept_frequencies_against_run_modal(model9, rotor):
    with contextlib.redirect_stdout(io.StringIO()):
        modal = rotor.run_modal(SPEED, num_modes=40)
    wd = np.sort(np.asarray(modal.wd)) / (2 * math.pi)
    rows = model9.modal_report()["eigenvalues"]
    assert len(rows) == 9  # 9 bending modes, each an underdamped pair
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
    m9 = from_table(_table(9, rpm), folder)
    x9 = m9.unbalance_response(m9.contact_dofs[0])
    np.testing.assert_allclose(np.abs(x9), np.abs(ref), rtol=1e-2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        full = from_table(_table(None, rpm), folder)
    assert full.n_modes == 4 * len(rotor.nodes)  # every lateral dof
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
