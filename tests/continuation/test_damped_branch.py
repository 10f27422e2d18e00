"""Model branches with linear contact damping: the monodromy by central differences of the map (docs/continuation.md §4.7)."""

import numpy as np

from rotorrub.continuation.stroboscopic import ModelLens, ModelStroboscopicMap, model_branch
from rotorrub.model.ndof import ContactSpec, UnbalanceSpec, build
from rotorrub.vocabulary import Motion


def _rotor(damping):
    """An anisotropic 2-dof rotor (K = diag(1, 1.6)) whose synchronous orbit is an ellipse: it bounces below Ω ≈ 1.245."""
    M = np.eye(2)
    G = 0.1 * np.array([[0.0, 1.0], [-1.0, 0.0]])
    return build(M, 0.02 * M, G, np.diag([1.0, 1.6]),
                 [ContactSpec(dofs=(0, 1), clearance=1.0, stiffness=3.0, mu=0.1, radius=1.0, v_min=0.01,
                              damping=damping)], [UnbalanceSpec(dofs=(0, 1), value=0.4)], speed=1.3)


def test_damped_bouncing_orbit_multipliers_are_the_maps_own():
    """On a bouncing orbit the field jumps at every contact onset (linear damping 0.5).

    The branch's largest |ρ| (central differences of P) is the decay rate of a perturbation iterated by the
    nonlinear map itself (independent of any linearisation), to 1 %; the tangent system without a
    saltation matrix gives a clearly different, wrong value (0.68 for 0.86).
    """
    model = _rotor(0.5)
    b = model_branch(model, to=1.1, max_points=15)
    assert b.status == "ok" and "central differences" in b.reason
    assert [s.type for s in b.special] == ["grazing"]
    p = b.points[-1]
    assert p.motion is Motion.BOUNCING and p.stable
    rho = max(abs(m) for m in p.multipliers)
    smap = ModelStroboscopicMap(ModelLens(model, "speed"), 1)
    y = np.array(p.state)
    e, errors = y + 1e-6 * np.array([1.0, -0.7, 0.3, 0.5]), []
    for _ in range(60):
        e, _ = smap.flow(e, p.value, tangent=False)
        errors.append(np.linalg.norm(e - y))
    k = np.arange(60)
    decay = float(np.exp(np.polyfit(k[10:], np.log(errors[10:]), 1)[0]))
    assert abs(decay - rho) < 0.01 * rho, (decay, rho)
    smap.finite_difference = False  # the tangent system as it is: no saltation at contact onset
    smap._cache.clear()
    _, tangent = smap.flow(y, p.value)
    assert abs(max(abs(np.linalg.eigvals(tangent))) - rho) > 0.1


def test_without_contact_the_difference_monodromy_is_the_tangent_one():
    """Out of contact the damping never acts: the central differences agree with the tangent system to 1e-6."""
    model = _rotor(0.5).replace(speed=0.5)
    smap = ModelStroboscopicMap(ModelLens(model, "speed"), 1)
    y = np.array([0.01, 0.02, 0.0, 0.0])
    _, fd = smap.flow(y, 0.5)
    smap.finite_difference = False
    smap._cache.clear()
    _, tangent = smap.flow(y, 0.5)
    assert np.max(np.abs(fd - tangent)) < 1e-6
