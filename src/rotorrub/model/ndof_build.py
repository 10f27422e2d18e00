"""Building an N-DOF rotor from SI matrices (docs/ndof.md §1–2): the modal basis, the scales, the projections.

:func:`build` checks the matrices, contacts and unbalances, reduces them to
the kept modes (:mod:`rotorrub.model.modal`) and returns an
:class:`~rotorrub.model.ndof_rotor.NDofRotor` in model units.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import replace as _dc_replace

import numpy as np

from .interface import Scales
from .modal import coupling, full_eigenvalues, modal_basis, modes_needed, one_blas_thread
from .ndof_rotor import BAND_FACTOR, BAND_TOL, NDofRotor
from .ndof_speed import MODES, project
from .ndof_specs import CONTACT_LAWS, FRICTION_LAWS, ContactSpec, ContactValues, ProbeSpec, UnbalanceSpec
from .parameters import ParameterError, check_speed

STIFF_RATIO = 200.0  # ω_max/ω1 above which integrating every dof is called stiff


def build(M, C, G, K, contacts: list[ContactSpec], unbalances: list[UnbalanceSpec] = (), modes: int | None = None,
          speed: float | None = None, speed_rate: float = 0.0, gravity_force=None, K_basis=None,
          name: str = "ndof", warn_stiff: bool = True, drop_dofs=(), speed_tables=None, bearings: str = "follow",
          rotor_source: tuple[str, str] = ("", ""), probes: list[ProbeSpec] = ()) -> NDofRotor:
    """An :class:`NDofRotor` from SI matrices (``n × n``; ``G`` multiplied by the speed in rad/s).

    ``speed`` [rad/s] and ``speed_rate`` [rad/s²] are optional; ``gravity_force``
    [N] an ``n`` vector; ``K_basis`` the stiffness whose modes make the basis
    (default ``K``; ROSS's reduction drops the bearings' cross-coupling).
    ``drop_dofs``: dofs left out of the modal basis (docs/ndof.md §2), which
    must be exactly decoupled from the others in ``M, C, G, K`` and
    ``K_basis`` and carry no contact, unbalance or gravity; ``modes`` then
    counts the modes of the remaining dofs. ``modes = "auto"``: the fewest
    modes that put every mode in the band of interest (up to
    ``BAND_FACTOR`` × ``speed``) within ``BAND_TOL`` of the full model at
    ``speed`` (:func:`auto_modes`). ``speed_tables``: the bearings' and seals'
    ``K(Ω), C(Ω)`` of a ROSS rotor (:class:`~rotorrub.model.ross_cache.RossTables`;
    ``M, C, K`` are theirs at ``speed``), followed along the speed unless
    ``bearings = "frozen"`` (:mod:`rotorrub.model.ndof_speed`); ``rotor_source``
    the rotor file's path and name, to read it again above the table.
    ``probes``: dofs whose displacement every summary reports (``[[probe]]``).
    Refused (``ParameterError``): matrices of the wrong shape or not finite,
    a singular ``M``, ``modes`` outside ``1 … n``, a contact or unbalance dof
    out of range or dropped, no contact, dropped dofs that are coupled.
    """
    M, C, G, K = (_matrix(a, f"model.{k}") for a, k in zip((M, C, G, K), "MCGK"))
    n = M.shape[0]
    for a, k in zip((C, G, K), "CGK"):
        if a.shape != (n, n):
            raise ParameterError(f"model.{k}", f"shape {a.shape}; allowed: ({n}, {n}) like M")
    if not contacts:
        raise ParameterError("contact", "none given; allowed: one or more [[contact]] tables")
    for i, c in enumerate(contacts):
        _check_dofs(c.dofs, n, f"contact[{i}].dofs")
    for i, u in enumerate(unbalances):
        _check_dofs(u.dofs, n, f"unbalance[{i}].dofs")
    for i, pr in enumerate(probes):
        _check_dofs(pr.dofs, n, f"probe[{i}].dofs")
    K_basis = K if K_basis is None else _matrix(K_basis, "model.K")
    drop = _check_drop(drop_dofs, n, {"M": M, "C": C, "G": G, "K": K, "K_basis": K_basis}, contacts, unbalances,
                       gravity_force)
    if modes == "auto":
        modes = auto_modes(M, C, G, K, K_basis, drop, speed, contacts[0].dofs)
    basis = modal_basis(M, K_basis, modes, drop=drop)
    if modes is None and warn_stiff and basis.omega_all[-1] > STIFF_RATIO * max(basis.omega_all[0], 1e-300):
        warnings.warn(f"model.modes: not given, so all {n} dofs are integrated; the highest mode is "
                      f"{basis.omega_all[-1] / max(basis.omega_all[0], 1e-300):.3g} times the lowest, which makes "
                      "the explicit integrator take tiny steps (stiff); give modes = N to keep the lowest N",
                      RuntimeWarning, stacklevel=2)
    L = float(contacts[0].clearance)
    ix, iy = contacts[0].dofs
    at_contact = np.max(np.abs(basis.shapes[[ix, iy]]), axis=0)
    peak = float(at_contact.max())
    # the time unit: the lowest kept mode that moves the first contact, by at least 1e-6 of its
    # largest entry (rigid axial or torsional modes of a finite-element rotor neither move it nor
    # set a time scale)
    moving = (at_contact > 1e-6 * np.max(np.abs(basis.shapes), axis=0)) & (basis.omega > 1e-9 * basis.omega_all[-1])
    if peak == 0.0 or not moving.any():
        raise ParameterError("contact[0].dofs", "no kept mode (with a frequency > 0) moves this contact; allowed: "
                             "dofs the kept modes reach (keep more modes)")
    T = 1.0 / float(basis.omega[moving][0])
    m_ref = 1.0 / peak**2
    F = m_ref * L / T**2
    scales = Scales(length_m=L, time_s=T, force_N=F)
    phi = basis.shapes
    phat = phi * math.sqrt(m_ref)
    with one_blas_thread():  # the same bits on any BLAS thread count (modal.one_blas_thread)
        Kr = T**2 * (phi.T @ K @ phi)
        Cr = T * (phi.T @ C @ phi)
        Gr = phi.T @ G @ phi
    shapes = np.array([[phat[c.dofs[0]], phat[c.dofs[1]]] for c in contacts])
    uc = np.zeros(n)
    us = np.zeros(n)
    for u in unbalances:
        ux, uy = u.dofs
        me = u.value / (m_ref * L)
        uc[ux] += me * math.cos(u.phase)
        uc[uy] += me * math.sin(u.phase)
        us[ux] -= me * math.sin(u.phase)
        us[uy] += me * math.cos(u.phase)
    grav = np.zeros(n) if gravity_force is None else np.asarray(gravity_force, dtype=float) / F
    if grav.shape != (n,) or not np.all(np.isfinite(grav)):
        raise ParameterError("model.gravity", f"shape {grav.shape}; allowed: a finite vector of {n} forces")
    values = tuple(_contact_values(c, i, scales, m_ref) for i, c in enumerate(contacts))
    model = NDofRotor(K=Kr, C=Cr, G=Gr, shapes=shapes, uc=phat.T @ uc, us=phat.T @ us, grav=phat.T @ grav,
                      contact_values=values, scales=scales, basis=basis, name=name, full=(M, C, G, K),
                      mass_ref=m_ref, contact_dofs=tuple(tuple(int(d) for d in c.dofs) for c in contacts),
                      basis_stiffness=K_basis,
                      probe_shapes=np.array([[phat[p.dofs[0]], phat[p.dofs[1]]] for p in probes]).reshape(
                          len(probes), 2, phat.shape[1]),
                      probe_names=tuple(p.name or f"dofs {list(p.dofs)}" for p in probes))
    if speed_tables is not None:
        model = _dc_replace(model, bearing_elements=tuple(speed_tables.elements),
                            bearing_speeds=np.asarray(speed_tables.speeds, dtype=np.float64))
        if bearings not in MODES:
            raise ParameterError("model.bearings", f"got {bearings!r}; allowed: {', '.join(MODES)}")
        table = project(speed_tables, phi, T, speed, *rotor_source, mode=bearings)
        if table is not None:
            model = _dc_replace(model, speed_table=table)
    if speed is not None:
        model = _dc_replace(model, speed_value=check_speed(float(speed) * T, "model.speed", f"{speed:g} rad/s", T))
    if speed_rate:
        model = _dc_replace(model, speed_rate_value=float(speed_rate) * T * T)
    return model


def auto_modes(M, C, G, K, K_basis, drop, speed, contact_dofs) -> int:
    """``modes = "auto"``: the fewest lowest modes with every mode in the band (up to ``BAND_FACTOR`` × ``speed``)
    within ``BAND_TOL`` of the full model at ``speed`` [rad/s] (:func:`rotorrub.model.modal.modes_needed`), and
    at least up to the first mode that moves the first contact."""
    if speed is None or not speed > 0:
        raise ParameterError("model.modes", "'auto' needs model.speed (the band of interest is up to "
                             f"{BAND_FACTOR:g} × the speed); allowed: an integer >= 1, or give speed")
    shapes = modal_basis(M, K_basis, None, drop=drop).shapes
    at = np.max(np.abs(shapes[list(contact_dofs)]), axis=0)
    moving = np.nonzero(at > 1e-6 * np.max(np.abs(shapes), axis=0))[0]
    first = int(moving[0]) + 1 if moving.size else 1
    full = full_eigenvalues(M, C, K, G, float(speed), drop)
    needed = modes_needed(shapes, first, [(C, K, G, float(speed))], [full], BAND_FACTOR * speed, BAND_TOL)
    return shapes.shape[1] if needed is None else max(first, needed)


def _check_drop(drop_dofs, n, matrices, contacts, unbalances, gravity_force) -> tuple[int, ...]:
    """``drop_dofs`` as sorted indices, refused where a dof is out of range, coupled, or carries a contact or force."""
    drop = tuple(sorted({int(d) for d in drop_dofs}))
    if not drop:
        return drop
    if not all(0 <= d < n for d in drop) or len(drop) >= n:
        raise ParameterError("drop_dofs", f"got {list(drop)!r}; allowed: fewer than {n} dof indices in 0 … {n - 1}")
    coupled = {k: v for k, v in coupling(matrices, drop).items() if v != 0.0}
    if coupled:
        raise ParameterError("drop_dofs", "coupled to the other dofs (largest entry " + ", ".join(
            f"{k} {v:.3g}" for k, v in coupled.items()) + "); allowed: dofs exactly decoupled in M, C, G, K")
    where = set(drop)
    for key, items in (("contact", contacts), ("unbalance", unbalances)):
        for i, c in enumerate(items):
            if where.intersection(c.dofs):
                raise ParameterError(f"{key}[{i}].dofs", f"got {list(c.dofs)!r}: a dof left out of the basis "
                                     f"(decoupled: {list(drop)!r}); allowed: a lateral dof")
    if gravity_force is not None and np.any(np.asarray(gravity_force, dtype=float)[list(drop)] != 0.0):
        raise ParameterError("model.gravity", "acts on a dof left out of the basis; allowed: forces on the "
                             "basis's dofs")
    return drop


def _matrix(a, key) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
        raise ParameterError(key, f"shape {a.shape}; allowed: a square n × n matrix")
    if not np.all(np.isfinite(a)):
        raise ParameterError(key, "has entries that are not finite")
    return a


def _check_dofs(dofs, n, key) -> None:
    ok = isinstance(dofs, (tuple, list)) and len(dofs) == 2 and all(
        isinstance(d, (int, np.integer)) and not isinstance(d, bool) for d in dofs)
    if not ok:
        raise ParameterError(key, f"got {dofs!r}; allowed: two dof indices [ix, iy]")
    if not all(0 <= d < n for d in dofs) or dofs[0] == dofs[1]:
        raise ParameterError(key, f"got {list(dofs)!r}; allowed: two different indices in 0 … {n - 1} "
                             f"(the model has {n} dofs)")


def _contact_values(c: ContactSpec, i: int, s: Scales, m_ref: float) -> ContactValues:
    key = f"contact[{i}]"
    if c.law not in CONTACT_LAWS:
        raise ParameterError(f"{key}.law", f"got {c.law!r}; allowed: {', '.join(CONTACT_LAWS)}")
    if c.friction not in FRICTION_LAWS:
        raise ParameterError(f"{key}.friction", f"got {c.friction!r}; allowed: {', '.join(FRICTION_LAWS)}")
    hertz = c.law == "hertz"
    if hertz and not (math.isfinite(c.exponent) and c.exponent >= 1.0):
        raise ParameterError(f"{key}.exponent", f"got {c.exponent!r}; allowed: a number >= 1 (1.5: Hertz)")
    checks = {"clearance": (c.clearance, True), "stiffness": (c.stiffness, True), "damping": (c.damping, False),
              "hunt_crossley": (c.hunt_crossley, False), "mu": (c.mu, False), "radius": (c.radius, False)}
    for name, (v, strict) in checks.items():
        if not (math.isfinite(v) and (v > 0 if strict else v >= 0)):
            raise ParameterError(f"{key}.{name}", f"got {v!r}; allowed: a finite value {'>' if strict else '>='} 0")
    if c.v_min is not None and not (math.isfinite(c.v_min) and c.v_min > 0):
        raise ParameterError(f"{key}.v_min", f"got {c.v_min!r}; allowed: a speed > 0")
    if c.max_penetration is not None and not (math.isfinite(c.max_penetration) and c.max_penetration > 0):
        raise ParameterError(f"{key}.max_penetration", f"got {c.max_penetration!r}; allowed: a length > 0")
    stator = None
    if (c.stator_mass is None) != (c.stator_stiffness is None):
        raise ParameterError(f"{key}.stator_mass", "stator_mass and stator_stiffness come together (a stator of its "
                             "own); give both or neither")
    if c.stator_mass is not None:
        if not (c.stator_mass > 0 and c.stator_stiffness >= 0 and c.stator_damping >= 0):
            raise ParameterError(f"{key}.stator_mass", "allowed: stator_mass > 0, stator_stiffness >= 0, "
                                 "stator_damping >= 0")
        stator = (c.stator_mass / m_ref, c.stator_stiffness * s.time_s**2 / m_ref, c.stator_damping * s.time_s / m_ref)
    L, T, F = s.length_m, s.time_s, s.force_N
    return ContactValues(
        name=c.name or f"dofs {list(c.dofs)}",
        clearance=c.clearance / L,
        stiffness=c.stiffness * (L**c.exponent if hertz else L) / F,
        hertz=hertz,
        exponent=c.exponent if hertz else 1.0,
        damping=c.damping * L / T / F,
        alpha=c.hunt_crossley * L / T,
        mu=c.mu,
        friction=c.friction,
        v_min=0.01 if c.v_min is None else c.v_min * T / L,
        radius=c.radius / L,
        offset=(c.offset[0] / L, c.offset[1] / L),
        stator=stator,
        max_penetration=None if c.max_penetration is None else c.max_penetration / L,
    )


__all__ = ["STIFF_RATIO", "auto_modes", "build"]
