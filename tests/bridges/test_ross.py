"""The ROSS bridge (optional extra ``rotorrub[ross]``): the reduced model against ROSS's own linear analyses.

Runs where ROSS is installed. On ROSS's ``rotor_example_with_damping()`` (rub
at node 12, the issue's case), the reduced model must reproduce near the
first critical speed:

* ROSS's first Campbell pair: their geometric mean within 0.5 % (it is the
  reduced ωn), each frequency within 2 % (the bearings' anisotropy splits
  ROSS's pair by 2.8 % of ωn at rest; the reduced model is isotropic);
* ROSS's linear unbalance response at the rub node within 15 % from 0.5 to
  1.3 times the first critical (the other modes add static flexibility;
  beyond, the second bearing's anisotropy and the next modes take over).
"""

import math

import numpy as np
import pytest

ross = pytest.importorskip("ross")
pytestmark = pytest.mark.ross

from rotorrub.bridges.ross import friction_around_circle, linear_check, reduce_rotor  # noqa: E402

CASE = dict(n=12, distance=7.95e-5, contact_stiffness=1.1e6, contact_damping=40.0, friction_coeff=0.3,
            node=12, unbalance_magnitude=5e-4, speed=1200 * math.pi / 30)


@pytest.fixture(scope="module")
def rotor():
    return ross.rotor_example_with_damping()


@pytest.fixture(scope="module")
def reduction(rotor):
    return reduce_rotor(rotor, **CASE)


def test_reduced_model_parameters(reduction):
    p = reduction.params
    wn = reduction.natural_frequency
    assert wn == pytest.approx(math.sqrt(reduction.pair[0] * reduction.pair[1]), rel=1e-14)
    assert p.speed == pytest.approx(CASE["speed"] / wn, rel=1e-14)
    assert p.beta == pytest.approx(1.1e6 / reduction.modal_stiffness, rel=1e-14)
    assert p.zeta_s == pytest.approx(40.0 / (2 * reduction.modal_mass * wn), rel=1e-14)
    assert p.R == pytest.approx(0.019 / 2 / 7.95e-5, rel=1e-14)  # shaft radius at node 12 over the clearance
    # the pair's mean modal damping ratio of this example: 0.0057 with ROSS 2.3, 0.0231 with ROSS 3.1 (measured)
    assert 0 < p.Jp < 0.1 and 0 < p.zeta < 0.05 and p.mu == 0.3
    assert any("anisotropy" in s for s in reduction.neglected)


def test_linear_check_against_ross(rotor, reduction):
    speeds = np.array([0.5, 0.8, 1.3]) * reduction.first_critical
    check = linear_check(rotor, reduction, CASE["n"], CASE["node"], CASE["unbalance_magnitude"], speeds)
    ross_pair, reduced_pair = check["ross_pair"], check["reduced_pair"]
    np.testing.assert_allclose(np.sqrt(reduced_pair.prod(axis=1)), np.sqrt(ross_pair.prod(axis=1)), rtol=5e-3)
    np.testing.assert_allclose(reduced_pair, ross_pair, rtol=2e-2)
    np.testing.assert_allclose(check["reduced_amplitude"], check["ross_amplitude"], rtol=0.15)


def test_ross_friction_has_no_mean_tangential_component(rotor):
    """ROSS's friction (component-wise absolute values) averages to zero tangential force around the circle."""
    from ross.faults.rubbing import Rubbing

    rub = Rubbing(rotor, n=12, distance=7.95e-5, contact_stiffness=1.1e6, contact_damping=40, friction_coeff=0.3)
    angles = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    f = friction_around_circle(rub, 1.2 * 7.95e-5, angles, CASE["speed"])
    normal = 1.1e6 * 0.2 * 7.95e-5
    assert f[:, 2].max() == pytest.approx(0.3 * normal, rel=1e-9)  # up to μN with the spin in one quadrant...
    assert abs(f[:, 2].mean()) < 1e-9 * normal  # ...and as much against it in another: no mean drag
    # a Coulomb friction opposing the slip would give −μN at every angle
