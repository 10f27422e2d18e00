"""Synchronous whirl branches against closed forms (MODEL.md §4, docs/continuation.md §2)."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from rotorrub.continuation import continue_branch
from rotorrub.model.parameters import ParameterError, RotorParameters
from rotorrub.vocabulary import Motion


def free_amplitude(params, speed):
    """MODEL.md §4: |Z| = m e Ω² / |1 − (1 − Jp)Ω² + 2iζΩ|."""
    return params.m * params.e * speed**2 / abs(1 - (1 - params.Jp) * speed**2 + 2j * params.zeta * speed)


def linear_eigenvalues(params, speed):
    """Eigenvalues of the fixed-frame free linear system (4×4 state matrix of MODEL.md §2 without contact)."""
    jp, z = params.Jp * speed, params.zeta
    a = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-1, 0, -2 * z, -jp], [0, -1, jp, -2 * z]], dtype=float)
    return np.linalg.eigvals(a)


def test_no_contact_branch_is_the_synchronous_formula_with_the_linear_eigenvalues():
    params = RotorParameters(speed=0.3, e=0.01, mu=0.1)  # peak r ≈ 0.5 at the resonance
    b = continue_branch(params, vary="speed", to=3.0, max_points=300)
    assert b.status == "ok" and b.points[-1].value == 3.0
    assert not b.special  # r stays below 1: no contact, no fold, no Hopf
    for p in b.points:
        speed = p.value
        assert abs(p.r_max - free_amplitude(params, speed)) < 1e-12
        assert p.motion is Motion.NO_CONTACT and p.period is None and p.stable
        # the rotating frame shifts the whirl frequencies by Ω and keeps the real parts
        fixed = linear_eigenvalues(params, speed)
        np.testing.assert_allclose(sorted(p.exponents), sorted(fixed.real), atol=1e-12)
        rotating = np.array(p.eigenvalues)
        shifted = np.concatenate([fixed - 1j * speed, fixed + 1j * speed])
        for lam in rotating:
            assert np.min(np.abs(shifted - lam)) < 1e-10
    # MODEL.md §4's number: Ω = 3.0, ê = 0.494 gives 0.6149
    b3 = continue_branch(RotorParameters(speed=3.0, e=0.494), vary="speed", to=3.1, max_points=5)
    assert round(b3.points[0].r_max, 4) == 0.6149


def full_rub_residual(r, params, speed, mu):
    """The scalar equation of synchronous full annular rub (docs/continuation.md §2.2), written here again."""
    g = 1 - 1 / r
    k0 = 1 - (1 - params.Jp) * speed**2
    d = complex(k0 + params.beta * g, 2 * params.zeta * speed + params.beta * mu * g)
    return r * abs(d) - params.m * params.e * speed**2


@pytest.mark.parametrize("mu", [0.0, 0.1])
def test_synchronous_full_rub_branch_solves_the_scalar_equation(mu):
    params = RotorParameters(speed=0.5, e=0.494, mu=mu)
    b = continue_branch(params, vary="speed", to=8.0, max_points=1500)
    contact = [p for p in b.points if p.r_max > 1.0 + 1e-9]
    assert len(contact) > 50
    for p in contact:
        scale = params.m * params.e * p.value**2
        assert abs(full_rub_residual(p.r_max, params, p.value, mu)) < 1e-9 * scale
        assert p.motion is Motion.FULL_RUB_FORWARD and p.whirl_speed == p.value
    # where the free branch reaches r = 1: m e Ω² = |1 − (1 − Jp)Ω² + 2iζΩ|, solved independently
    omega_c = brentq(lambda s: free_amplitude(params, s) - 1.0, 0.5, 1.0, xtol=1e-14)
    first = b.special_of("contact")[0]
    assert abs(first.value - omega_c) < 1e-8


def test_fold_of_the_contact_branch_in_e_matches_its_closed_form():
    """At fixed Ω, e(r) = r|D(r)|/(mΩ²) is explicit; its minimum r* = β(a + bμ)/(a² + b²) is the fold in e."""
    speed, mu = 1.4, 0.1
    params = RotorParameters(speed=speed, e=0.05, mu=mu)
    b = continue_branch(params, vary="e", to=0.6, max_points=400)
    a = 1 - (1 - params.Jp) * speed**2 + params.beta
    bb = 2 * params.zeta * speed + params.beta * mu
    r_star = params.beta * (a + bb * mu) / (a * a + bb * bb)
    e_fold = math.hypot(a * r_star - params.beta, bb * r_star - params.beta * mu) / (params.m * speed**2)
    e_contact = abs(1 - (1 - params.Jp) * speed**2 + 2j * params.zeta * speed) / (params.m * speed**2)
    folds = b.special_of("fold")
    assert len(folds) == 1
    assert abs(folds[0].value - e_fold) < 1e-6
    assert abs(folds[0].r_max - r_star) < 1e-4
    assert abs(b.special_of("contact")[0].value - e_contact) < 1e-8
    # the branch turned back: e went up to the contact, down to the fold, and up to the end
    values = b.values
    assert values.max() == pytest.approx(0.6) and values[values > 0].min() <= e_fold + 1e-6
    assert b.points[-1].value == pytest.approx(0.6, abs=1e-12)


def test_hopf_point_of_the_contact_branch_in_mu():
    """Friction destabilises synchronous full rub: a complex pair crosses the imaginary axis (a backward-whirl mode)."""
    b = continue_branch(RotorParameters(speed=1.2, e=0.494, mu=0.0), vary="mu", to=0.2, max_points=300)
    hopf = b.special_of("hopf")
    assert len(hopf) == 1
    h = hopf[0]
    assert 0.0 < h.value < 0.2 and h.r_max > 1.0
    again = continue_branch(RotorParameters(speed=1.2, e=0.494, mu=h.value), vary="mu", to=0.2, max_points=3)
    eig = np.array(again.points[0].eigenvalues)
    k = np.argmin(np.abs(eig.real))
    assert abs(eig[k].real) < 1e-7 and abs(eig[k].imag) > 0.1
    assert b.points[0].stable and not b.points[-1].stable
    assert "-" in h.detail  # a backward whirl in the fixed frame


def test_bad_inputs_name_the_field():
    params = RotorParameters(speed=1.0)
    with pytest.raises(ParameterError, match="^vary: "):
        continue_branch(params, vary="friction")
    with pytest.raises(ParameterError, match="^to: "):
        continue_branch(params, vary="speed", to=-1.0)
    with pytest.raises(ParameterError, match="^from: "):
        continue_branch(params, start="chaos")
    with pytest.raises(ParameterError, match="^max_points: "):
        continue_branch(params, max_points=1)
    with pytest.raises(ParameterError, match="^speed_rate: "):
        continue_branch(RotorParameters(speed=1.0, speed_rate=0.1))


def test_a_start_where_newton_fails_is_a_failed_branch_with_the_reason():
    # a start far outside the clearance (x0 entries are bounded at 1e6 in magnitude): Newton leaves its region
    b = continue_branch(RotorParameters(speed=1.0), x0=(1e6, -1e6, 1e6, 1e6), to=2.0)
    assert b.status == "failed" and "Newton" in b.reason and not b.points
    assert b.to_dict()["status"] == "failed"


def test_friction_band_edge_is_where_the_slip_speed_equals_v_min():
    """On synchronous full rub v_rel = (R + r)Ω; growing v_min past it moves the branch into the band."""
    b = continue_branch(RotorParameters(speed=1.2, e=0.494, mu=0.1), vary="v_min", to=10.0, max_points=400)
    band = b.special_of("friction_band")
    assert len(band) == 1
    assert abs(band[0].value - (1.0 + band[0].r_max) * 1.2) < 1e-8
    # the radius does not change at the edge (the field is continuous), the branch's region does
    assert b.points[0].mode == 3 and b.points[-1].mode == 2
