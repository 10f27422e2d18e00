"""With gravity there is no rotating frame: period-N points of the stroboscopic map, against the linear closed form."""

import numpy as np
import pytest
from scipy.linalg import expm

from rotorrub.continuation import continue_branch
from rotorrub.model.parameters import ParameterError, RotorParameters
from rotorrub.vocabulary import Motion


def test_gravity_branch_is_the_synchronous_circle_shifted_by_the_static_sag():
    """No contact: Z = Z_sync e^{iΩτ} − i m g, so r_max = |Z_sync| + m g, r_min = ||Z_sync| − m g|;
    the multipliers are exp(λ T) of the free linear system's eigenvalues."""
    params = RotorParameters(speed=0.3, e=0.05, mu=0.1, g=0.2)
    b = continue_branch(params, vary="speed", to=0.9, max_points=100)
    assert b.status == "ok" and b.points[-1].value == pytest.approx(0.9, abs=1e-12)
    assert b.kind == "periodic_orbit" and b.newton["N"] == 1 and not b.special
    sag = params.m * params.g
    for p in b.points:
        s = p.value
        z = params.m * params.e * s**2 / abs(1 - (1 - params.Jp) * s**2 + 2j * params.zeta * s)
        assert p.r_max == pytest.approx(z + sag, abs=1e-6) and p.r_min == pytest.approx(abs(z - sag), abs=1e-6)
        assert p.motion is Motion.NO_CONTACT and p.stable
        jp, zt = params.Jp * s, params.zeta
        a = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [-1, 0, -2 * zt, -jp], [0, -1, jp, -2 * zt]], dtype=float)
        rho = np.linalg.eigvals(expm(a * 2 * np.pi / s))
        np.testing.assert_allclose(sorted(np.abs(p.multipliers)), sorted(np.abs(rho)), rtol=1e-7)
        assert p.period == pytest.approx(2 * np.pi / s)


def test_a_speed_ramp_has_no_steady_state():
    with pytest.raises(ParameterError, match="^speed_rate: "):
        continue_branch(RotorParameters(speed=1.0, speed_rate=0.01, g=0.1), to=2.0)
