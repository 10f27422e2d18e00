"""Dry-whip seeds: the backward whirls in rolling contact of any rotor, from its linear part (docs/dry-whip.md).

Black's construction (H. F. Black, J. Mech. Eng. Sci. 10, 1968): condense the
rotor's linear dynamics to the contact and ask for a whirl that rolls on the
stator.

**Condensed receptance.** The linear part of the model at the spin speed Ω is
``y' = A(Ω) y + B F`` (no contact, no forcing; ``A`` is
:meth:`~rotorrub.model.interface.Model.linear_state_matrix`), ``F = (Fx, Fy)``
the contact force on the rotor (and ``−F`` on a stator of its own), and the
contact sees ``d = C y``, the rotor relative to the stator centre
(:func:`contact_ports`). For a force ``Re(F̂ e^{iωt})`` the steady response is
``ŷ = (iωI − A)⁻¹ B F̂`` and ``d̂ = H(ω) F̂`` with the 2 × 2 receptance
``H(ω) = C (iωI − A)⁻¹ B``.

**Circular part.** In the complex plane ``z = dx + i dy`` a circular force
``Fx + iFy = f e^{iωt}`` (ω signed: ω < 0 whirls against the spin) has the
amplitudes ``(F̂x, F̂y) = (f, −i f)``; the response splits into the same sense
and the opposite sense, ``z = h_d f e^{iωt} + h_c f̄ e^{−iωt}`` with

    h_d(ω) = (Hxx + Hyy + i (Hyx − Hxy)) / 2        (direct)
    h_c(ω) = (H̄xx − H̄yy + i (H̄xy + H̄yx)) / 2        (cross: 0 for an isotropic rotor)

(``Re(a e^{iωt}) = (a e^{iωt} + ā e^{−iωt})/2``). ``D_d = 1/h_d`` is the
direct dynamic stiffness at the contact. For the overhung rotor
(docs/model.md §3) ``D_d(ω) = 1 − ω² + Jp Ω ω + 2iζω``.

**Rolling whirl.** ``z = r e^{iωt}`` in full contact (``r > c``), with the
normal force ``N(r) = k (r − c)`` (Hertz: ``k (r − c)^e``) and a tangential
force ``μs N``: ``F = −N (1 + i μs) e^{iωt}`` (docs/ndof.md §1). Rolling, the
slip ``v = R Ω + r ω`` vanishes, so ``ω = −R Ω / r``. ``D_d(ω) r = −N (1 + i μs)``
splits into

    Re D_d(−RΩ/r) r + N(r) = 0          (the families: each root r > c)
    μ_needed = −Im D_d(ω) r / N(r)       (the friction that rolling needs)

``μ_needed > 0``: friction must act against the forward slip of the rotor
surface (the usual dry whip, the whirl lives on friction against damping);
``< 0``: with it (the whirl would grow without friction). Friction can supply
either while the contact rolls, up to ``μ``: the family can roll when
``|μ_needed| ≤ μ``; the regularised law gives it at the slip
``v = v_min·μ_needed/μ`` (ramp; tanh: ``v_min·artanh(μ_needed/μ)``), inside its
band. For the overhung rotor the root is the closed form of
:func:`rotorrub.analysis.campbell.zero_slip_whirl`.

**Seed.** Family ``k``'s state is the response to its circular contact force
at phase 0 (``t = 0``): ``y0 = Re((iωI − A)⁻¹ B (f, −i f))``,
``f = −N (1 + i μ_needed)``: the contact on the circle ``r`` (exactly, for an
isotropic rotor; ``+ h_c f̄`` for an anisotropic one, whose ratio
``|h_c/h_d|`` is reported as ``ellipticity``), the rest of the rotor in the
condensed shape, velocities ``iω`` times the amplitudes. Gravity, the
unbalance response, stator offsets and the other contacts are left out
(limits in docs/dry-whip.md).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..model.parameters import ParameterError

#: the sampling of the penetration r − c when the families are bracketed: log-spaced over this range (clearances)
PENETRATION_RANGE = (1e-7, 1e5)
SAMPLES = 2000


@dataclass(frozen=True)
class ContactPorts:
    """A contact's linear ports at one speed (model units): ``y' = A y + B F``, ``d = C y`` (module docstring).

    ``law``: ``"linear"`` or ``"hertz"`` (``N = k p^exponent``); ``radius`` the
    rotor surface radius of the slip speed ``R Ω``; ``mu``, ``friction``,
    ``v_min`` the friction law; ``name`` the contact's.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    speed: float
    clearance: float
    stiffness: float
    exponent: float
    radius: float
    mu: float
    friction: str
    v_min: float
    name: str
    caveats: tuple[str, ...] = ()

    def normal_force(self, r):
        p = np.maximum(np.asarray(r, dtype=float) - self.clearance, 0.0)
        return self.stiffness * p**self.exponent


def contact_ports(model, speed: float | None = None, contact: int = 0) -> ContactPorts:
    """The :class:`ContactPorts` of ``model``'s contact ``contact`` at ``speed`` (model units; default the model's).

    Known: the overhung rotor (state ``(φx, φy, φx', φy')``, contact plane
    ``(X, Y) = (φy, −φx)``, docs/model.md §3) and the N-DOF rotor (modal
    coordinates, a stator of its own, docs/ndof.md §1). Another model may
    give ``model.contact_ports(speed, contact)`` returning one.
    """
    from ..model.ndof import NDofRotor
    from ..model.overhung import OverhungRotor

    speed = _speed(model, speed)
    if not isinstance(contact, int) or not 0 <= contact < len(model.contacts):
        raise ParameterError("contact", f"got {contact!r}; allowed: 0 … {len(model.contacts) - 1}")
    if isinstance(model, OverhungRotor):
        return _overhung_ports(model, speed)
    if isinstance(model, NDofRotor):
        return _ndof_ports(model, speed, contact)
    own = getattr(model, "contact_ports", None)
    if callable(own):
        return own(speed, contact)
    raise ParameterError("model", f"a dry-whip seed needs the contact's force input and displacement output; "
                         f"known for the overhung rotor and N-DOF (matrices, ross) models, not {type(model).__name__} "
                         "(allowed: a model with a contact_ports(speed, contact) method)")


def _speed(model, speed) -> float:
    w = model.speed if speed is None else speed
    if isinstance(w, str):
        try:
            w = float(w)
        except ValueError:  # a quantity ("800 rpm"): the model converts it with its scales
            w = model.replace(speed=w).speed
    try:
        w = float(w)
    except (TypeError, ValueError):
        raise ParameterError("speed", f"got {speed!r}; allowed: a finite number > 0 (model units)") from None
    if not (math.isfinite(w) and w > 0.0):
        raise ParameterError("speed", f"got {speed!r}; allowed: a finite number > 0 (model units)")
    return w


def _overhung_ports(model, speed: float) -> ContactPorts:
    p = model.params
    A = model.linear_state_matrix(speed)
    # (X, Y) = (φy, −φx): Fx drives φy'', Fy drives −φx''
    B = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, -1.0], [1.0, 0.0]])
    C = np.array([[0.0, 1.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 0.0]])
    caveats = ("gravity g != 0 is left out of the seed",) if p.g != 0.0 else ()
    return ContactPorts(A, B, C, speed, 1.0, p.beta, 1.0, p.R, p.mu, p.friction, p.v_min, "disc", caveats)


def _ndof_ports(model, speed: float, contact: int) -> ContactPorts:
    m = model.n_modes
    n = model.n_states
    A = model.linear_state_matrix(speed)
    B = np.zeros((n, 2))
    C = np.zeros((2, n))
    px, py = model.shapes[contact]
    B[m:2 * m, 0] = px
    B[m:2 * m, 1] = py
    C[0, :m] = px
    C[1, :m] = py
    at = 2 * m
    for k, c in enumerate(model.contact_values):
        if c.stator is None:
            continue
        if k == contact:  # d = rotor − stator; the stator feels −F
            C[0, at] -= 1.0
            C[1, at + 1] -= 1.0
            B[at + 2, 0] = -1.0 / c.stator[0]
            B[at + 3, 1] = -1.0 / c.stator[0]
        at += 4
    c = model.contact_values[contact]
    caveats = []
    if any(c.offset):
        caveats.append("the stator offset is left out of the seed (the whirl is centred on the stator centre)")
    if np.any(model.grav != 0.0):
        caveats.append("gravity is left out of the seed")
    if len(model.contact_values) > 1:
        caveats.append("the other contacts are taken out of contact (linear)")
    return ContactPorts(A, B, C, speed, c.clearance, c.stiffness, c.exponent, c.radius, c.mu, c.friction, c.v_min,
                        model.contacts[contact].name, tuple(caveats))


# ---------------------------------------------------------------- the condensed receptance


def state_response(ports: ContactPorts, omega: float) -> np.ndarray:
    """``(iωI − A)⁻¹ B`` (n × 2): the complex state amplitudes per unit force amplitude ``F̂x``, ``F̂y``."""
    n = ports.A.shape[0]
    return np.linalg.solve(1j * float(omega) * np.eye(n) - ports.A, ports.B.astype(complex))


def receptance(ports: ContactPorts, omega: float) -> np.ndarray:
    """``H(ω) = C (iωI − A)⁻¹ B`` (2 × 2 complex): contact displacement amplitudes per force amplitude."""
    return ports.C @ state_response(ports, omega)


def circular_parts(H: np.ndarray) -> tuple[complex, complex]:
    """``(h_d, h_c)`` of a 2 × 2 receptance (module docstring): ``z = h_d f e^{iωt} + h_c f̄ e^{−iωt}``."""
    hxx, hxy, hyx, hyy = H[0, 0], H[0, 1], H[1, 0], H[1, 1]
    hd = 0.5 * (hxx + hyy + 1j * (hyx - hxy))
    hc = 0.5 * (np.conj(hxx) - np.conj(hyy) + 1j * (np.conj(hxy) + np.conj(hyx)))
    return complex(hd), complex(hc)


def direct_stiffness(ports: ContactPorts, omega: float) -> complex:
    """``D_d(ω) = 1/h_d(ω)``, the direct dynamic stiffness at the contact (module docstring)."""
    return 1.0 / circular_parts(receptance(ports, omega))[0]


# ---------------------------------------------------------------- the families


@dataclass(frozen=True)
class Family:
    """One backward whirl in rolling contact (model units; module docstring).

    ``number`` counts the families by whirl frequency (1: the slowest);
    ``frequency`` is the signed whirl speed ω (< 0: backward), ``radius`` r,
    ``penetration`` r − c, ``normal_force`` N, ``mu_needed`` the friction
    rolling needs (signed: > 0 against the forward slip), ``mu`` the model's,
    ``rolls`` whether ``|mu_needed| ≤ mu``, ``slip`` the slip the regularised
    law needs for it (``None`` when it cannot), ``ellipticity`` ``|h_c/h_d|``
    (0: a circular orbit), ``contact_start`` the contact's distance from the
    stator centre in the seed.
    """

    number: int
    frequency: float
    radius: float
    penetration: float
    normal_force: float
    tangential_force: float
    mu_needed: float
    mu: float
    rolls: bool
    slip: float | None
    ellipticity: float
    contact_start: float
    residual: float

    def to_dict(self) -> dict:
        return asdict(self)


def whirl_residual(ports: ContactPorts, r: float) -> float:
    """``Re D_d(−RΩ/r) r + N(r)`` (module docstring): zero on a family."""
    w = -ports.radius * ports.speed / r
    return float(direct_stiffness(ports, w).real * r + ports.normal_force(r))


def _slip_for(ports: ContactPorts, mu_needed: float) -> float | None:
    if ports.mu <= 0.0 or abs(mu_needed) > ports.mu:
        return None
    q = mu_needed / ports.mu
    if ports.friction == "tanh":
        return ports.v_min * math.atanh(q) if abs(q) < 1.0 else None
    return ports.v_min * q


def families(model, speed: float | None = None, contact: int = 0, ports: ContactPorts | None = None) -> list[Family]:
    """The backward whirls in rolling contact at ``speed`` (module docstring), slowest whirl first.

    The roots ``r > c`` of :func:`whirl_residual` are bracketed on a
    log-spaced grid of the penetration (:data:`PENETRATION_RANGE` clearances,
    :data:`SAMPLES` points) and refined by Brent's method; a sign change
    across a pole of ``Re D_d`` (a zero of ``h_d``) is not a root and is
    dropped. Needs ``R > 0`` (a contact radius) and a contact stiffness.
    """
    from scipy.optimize import brentq

    ports = contact_ports(model, speed, contact) if ports is None else ports
    if not ports.radius > 0.0:
        raise ParameterError("radius", f"got {ports.radius!r} at {ports.name}; allowed: a contact radius > 0 "
                             "(rolling sets the whirl speed to −RΩ/r)")
    c = ports.clearance
    pen = c * np.geomspace(*PENETRATION_RANGE, SAMPLES)
    g = np.array([whirl_residual(ports, c + p) for p in pen])
    roots = []
    for i in np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0]:
        lo, hi = c + pen[i], c + pen[i + 1]
        r = brentq(lambda rr: whirl_residual(ports, rr), lo, hi, xtol=1e-15 * c, rtol=1e-15, maxiter=200)
        res = whirl_residual(ports, r)
        scale = ports.normal_force(r) + abs(direct_stiffness(ports, -ports.radius * ports.speed / r)) * r
        if abs(res) <= 1e-6 * scale:  # a root, not a pole of Re D_d
            roots.append((r, res))
    out = []
    for r, res in sorted(roots, key=lambda item: -item[0]):  # slowest whirl (largest r) first
        out.append(_family(ports, len(out) + 1, r, res))
    return out


def _family(ports: ContactPorts, number: int, r: float, res: float) -> Family:
    w = -ports.radius * ports.speed / r
    H = receptance(ports, w)
    hd, hc = circular_parts(H)
    D = 1.0 / hd
    N = float(ports.normal_force(r))
    mu_needed = float(-D.imag * r / N)
    f = -N * (1.0 + 1j * mu_needed)
    z0 = hd * f + hc * np.conj(f)
    return Family(number=number, frequency=float(w), radius=float(r), penetration=float(r - ports.clearance),
                  normal_force=N, tangential_force=abs(mu_needed) * N, mu_needed=mu_needed, mu=float(ports.mu),
                  rolls=bool(abs(mu_needed) <= ports.mu), slip=_slip_for(ports, mu_needed),
                  ellipticity=float(abs(hc) / abs(hd)), contact_start=float(abs(z0)), residual=float(res))


def contact_isotropy(ports: ContactPorts, omegas=None) -> float:
    """The largest ``|h_c/h_d|`` over whirl speeds ``omegas`` (default: 200 from −4Ω to 4Ω and the rolling range).

    0 (to rounding) for a rotor axisymmetric as seen from the contact: its
    whirls are circles, and a frame rotating with the spin makes them periodic
    orbits. Larger values: an anisotropic rotor whose backward whirl is an
    ellipse (and a torus), for the existence scan rather than continuation.
    """
    if omegas is None:
        top = max(4.0 * ports.speed, ports.radius * ports.speed / ports.clearance)
        omegas = np.concatenate([-np.geomspace(1e-3 * top, top, 100), np.geomspace(1e-3 * top, top, 100)])
    worst = 0.0
    for w in np.asarray(omegas, dtype=float):
        hd, hc = circular_parts(receptance(ports, w))
        worst = max(worst, abs(hc) / max(abs(hd), 1e-300))
    return float(worst)


def seed_state(ports: ContactPorts, family: Family) -> np.ndarray:
    """The state of ``family`` at phase 0 (module docstring): ``Re((iωI − A)⁻¹ B (f, −if))``."""
    f = -family.normal_force * (1.0 + 1j * family.mu_needed)
    amp = state_response(ports, family.frequency) @ np.array([f, -1j * f])
    return np.ascontiguousarray(amp.real)


def select(found: list[Family], family: int | None, where: str = "family") -> Family:
    """Family number ``family`` of ``found`` (default: the first that rolls, else family 1)."""
    if not found:
        raise ParameterError(where, "no backward whirl in rolling contact at this speed (no root r > clearance of "
                             "Re D_d(−RΩ/r) r + N(r)); allowed: another speed or contact")
    if family is None:
        return next((f for f in found if f.rolls), found[0])
    if isinstance(family, bool) or not isinstance(family, (int, np.integer)) or not 1 <= family <= len(found):
        raise ParameterError(where, f"got {family!r}; allowed: 1 … {len(found)} (the families at this speed)")
    return found[int(family) - 1]


def dry_whip_state(model, speed: float | None = None, family: int | None = None, contact: int = 0) -> np.ndarray:
    """The seed state (``model.n_states``) of a backward whirl family at ``speed`` (model units; default the model's).

    The entry point for ``run --x0 dry-whip[:FAMILY]``, ``branch --from dry-whip``
    and basin starts: ``family`` numbers the families by whirl frequency
    (:func:`families`; default the first that can roll with the model's μ, else 1).
    The state is for ``model.replace(speed=speed)`` at ``t = 0``.
    """
    ports = contact_ports(model, speed, contact)
    return seed_state(ports, select(families(model, speed, contact, ports), family))


def parse_seed(text: str) -> int | None:
    """``"dry-whip"`` → ``None`` (the default family), ``"dry-whip:2"`` → 2; ``ParameterError`` (field ``x0``) else."""
    head, sep, tail = str(text).strip().partition(":")
    if head != "dry-whip":
        raise ParameterError("x0", f"got {text!r}; allowed: dry-whip or dry-whip:FAMILY")
    if not sep:
        return None
    if not tail.strip().isdigit() or int(tail) < 1:
        raise ParameterError("x0", f"got {text!r}; allowed: dry-whip:FAMILY with FAMILY an integer >= 1")
    return int(tail)


# ---------------------------------------------------------------- the report


def _si(scales):
    if scales is None:
        return None
    return {"length_m": scales.length_m, "time_s": scales.time_s, "force_N": scales.force_N}


#: a family whirling faster than this share of the highest kept mode is flagged (modal truncation)
BAND_SHARE = 0.8


def truncation_caveats(model, found: list[Family]) -> list[str]:
    """A note for the families of a truncated N-DOF model that whirl near or above its highest kept mode."""
    basis = getattr(model, "basis", None)
    if basis is None or basis.n_kept >= basis.n_basis_dofs or not found:
        return []
    top = float(basis.omega.max()) * model.scales.time_s  # model units
    near = [f.number for f in found if abs(f.frequency) > BAND_SHARE * top]
    if not near:
        return []
    return [f"famil{'ies' if len(near) > 1 else 'y'} {', '.join(map(str, near))} whirl above {BAND_SHARE:g} x the "
            f"highest kept mode ({top / (2 * math.pi * model.scales.time_s):.4g} Hz): sensitive to the modal "
            "truncation; keep more modes to trust them"]


def dry_whip_report(model, speed: float | None = None, contact: int = 0, scales=None) -> dict:
    """The families at ``speed`` with their seeds' numbers, JSON-ready (model units, and SI where there are scales).

    ``scales`` (a :class:`~rotorrub.model.interface.Scales`) overrides the
    model's (the overhung rotor with a machine). Per family: ``frequency``,
    ``radius``, ``penetration``, ``normal_force``, ``mu_needed`` beside ``mu``,
    ``rolls``, ``slip``, ``ellipticity``; ``isotropy`` the contact's
    :func:`contact_isotropy` (0: axisymmetric); with scales also ``frequency_hz``,
    ``frequency_rpm``, ``radius_um``, ``penetration_um``, ``normal_force_N``, ``slip_m_s``.
    """
    ports = contact_ports(model, speed, contact)
    found = families(model, speed, contact, ports)
    sc = scales if scales is not None else getattr(model, "scales", None)
    rows = []
    for f in found:
        row = f.to_dict()
        row["whirl_over_spin"] = f.frequency / ports.speed
        if sc is not None:
            row["frequency_hz"] = f.frequency / (2.0 * math.pi * sc.time_s)
            row["frequency_rpm"] = row["frequency_hz"] * 60.0
            row["radius_um"] = f.radius * sc.length_m * 1e6
            row["penetration_um"] = f.penetration * sc.length_m * 1e6
            row["normal_force_N"] = f.normal_force * sc.force_N
            row["tangential_force_N"] = f.tangential_force * sc.force_N
            row["slip_m_s"] = None if f.slip is None else f.slip * sc.length_m / sc.time_s
        rows.append(row)
    out = {"model": model.name, "contact": ports.name, "speed": ports.speed, "clearance": ports.clearance,
           "radius": ports.radius, "mu": ports.mu, "isotropy": contact_isotropy(ports), "families": rows,
           "caveats": list(ports.caveats) + truncation_caveats(model, found), "scales": _si(sc)}
    if sc is not None:
        out["speed_rpm"] = ports.speed / sc.time_s * 60.0 / (2.0 * math.pi)
        out["clearance_um"] = ports.clearance * sc.length_m * 1e6
    return out


__all__ = ["BAND_SHARE", "ContactPorts", "Family", "circular_parts", "contact_isotropy", "contact_ports", "direct_stiffness", "dry_whip_report",
           "dry_whip_state", "families", "parse_seed", "receptance", "seed_state", "select", "state_response",
           "truncation_caveats", "whirl_residual"]
