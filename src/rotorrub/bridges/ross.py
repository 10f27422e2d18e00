"""From a ROSS rotor to rotorrub's reduced rub model (optional extra ``rotorrub[ross]``; docs/units.md "ROSS").

ROSS (``ross-rotordynamics``) models a rotor by finite elements; rotorrub's
model is one complex degree of freedom ``Z`` with gyroscopic coupling
(docs/model.md §2). :func:`reduce_rotor` keeps the first bending-mode pair of the
ROSS rotor, seen at the rub node, as that degree of freedom
(``q = c Z`` the node's displacement, ``c`` the clearance):

    M q̈ + (C − i G Ω) q̇ + K q = U_m Ω² e^{iΩt} − contact force

* ``ωn = sqrt(ω_1 ω_2)`` of the pair's undamped frequencies at the speed
  (the product of the gyroscopic pair's roots is ``K/M``);
* ``Ĵp = G/M = d(ω_FW − ω_BW)/dΩ``, the Campbell split's slope, from a
  second modal analysis at ``speed_step`` above the speed;
* ``ζ`` the mean damping ratio of the pair;
* ``M = φᴴ M_FE φ / |φ_n|²`` of the pair's lower mode shape ``φ``,
  normalised at the rub node (``|φ_n|² = |φx|² + |φy|²``), ``K = M ωn²``;
* ``β = k_s/K``, ``ζs = c_s/(2 M ωn)``, ``m̂ ê = U |φ_u/φ_n| / (M c)``
  (``m̂`` kept at its default), ``R̂ = (shaft radius at the rub node)/c``,
  ``Ω̂ = Ω/ωn``, ``μ0`` the friction coefficient.

What the reduction neglects is listed in :attr:`RossReduction.neglected`
with the numbers of this rotor: the other modes, the anisotropy of the
bearings (it splits the pair at zero speed; the reduced model is isotropic),
non-proportional damping, the speed dependence of the bearings, and ROSS's
contact damping on the full velocity (rotorrub's is normal, on ``r'``).
:func:`linear_check` compares the reduced model with ROSS's own Campbell
diagram and linear unbalance response near the first critical speed.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.parameters import RotorParameters

DOF_PER_NODE = 6  # ROSS: x, y, z, alpha, beta, theta per node


def _ross():
    from ..model.safe_import import safe_import

    try:
        ross = safe_import("ross")
    except ImportError as exc:  # pragma: no cover - the extra is missing
        raise ImportError("the ROSS bridge needs the optional extra: pip install 'rotorrub[ross]'") from exc
    return ross


@dataclass(frozen=True)
class RossReduction:
    """rotorrub's reduced model of a ROSS rotor at its rub node, with the scales and what it neglects."""

    params: RotorParameters
    natural_frequency: float  # ωn [rad/s]
    modal_mass: float  # M [kg]
    modal_stiffness: float  # K [N/m]
    clearance: float  # c [m]
    gyroscopic_ratio: float  # Ĵp = G/M
    pair: tuple[float, float]  # the pair's undamped frequencies at the speed [rad/s]
    split_at_rest: float  # ω_2 − ω_1 extrapolated to Ω = 0 [rad/s] (anisotropy, not gyroscopics)
    participation: float  # |φ_u/φ_n|: the unbalance node's motion per unit motion of the rub node
    neglected: list[str] = field(default_factory=list)

    def frequencies(self, speed: float) -> tuple[float, float]:
        """``(ω_BW, ω_FW)`` [rad/s] of the reduced model at ``speed`` [rad/s] (docs/model.md §4)."""
        jp = self.gyroscopic_ratio
        root = math.sqrt((jp * speed) ** 2 + 4.0 * self.natural_frequency**2)
        return 0.5 * (root - jp * speed), 0.5 * (root + jp * speed)

    def unbalance_amplitude(self, speed: float, unbalance: float) -> float:
        """Linear synchronous response ``|q|`` [m] at the rub node (docs/model.md §4 in dimensional form)."""
        s = speed / self.natural_frequency
        p = self.params
        z = unbalance * self.participation / (self.modal_mass * self.clearance) * s**2
        return self.clearance * z / abs(1.0 - (1.0 - p.Jp) * s**2 + 2j * p.zeta * s)

    @property
    def first_critical(self) -> float:
        """Synchronous forward critical speed ``ωn/sqrt(1 − Ĵp)`` [rad/s]."""
        return self.natural_frequency / math.sqrt(1.0 - self.gyroscopic_ratio)


def _pair(modal, n_modes: int = 2):
    order = np.argsort(modal.wn)[:n_modes]
    return order


def _node_shape(modal, k: int, ndof: int) -> np.ndarray:
    """The displacement part of mode ``k``'s eigenvector (``ndof`` entries)."""
    vec = np.asarray(modal.evectors)[:, k]
    return vec[:ndof] if vec.shape[0] >= ndof else vec


def reduce_rotor(
    rotor,
    n: int,
    distance: float,
    contact_stiffness: float,
    contact_damping: float,
    friction_coeff: float,
    node: int,
    unbalance_magnitude: float,
    speed: float,
    *,
    speed_step: float | None = None,
    **model_options: Any,
) -> RossReduction:
    """rotorrub's reduced model of ``rotor`` rubbing at node ``n`` (SI floats, as ROSS's ``run_rubbing`` takes them).

    ``distance`` the radial clearance [m], ``contact_stiffness`` [N/m],
    ``contact_damping`` [N s/m] (taken as rotorrub's normal linear damping),
    ``friction_coeff`` μ0, ``node`` / ``unbalance_magnitude`` [kg m] the
    unbalance, ``speed`` [rad/s]. ``speed_step`` (default 0.5·speed, at least
    50 rad/s) is the second speed of the Campbell slope. ``model_options``
    are passed to :class:`RotorParameters` (``friction``, ``v_min``).
    """
    modal = rotor.run_modal(speed=speed, num_modes=8)
    step = max(50.0, 0.5 * speed) if speed_step is None else speed_step
    modal2 = rotor.run_modal(speed=speed + step, num_modes=8)
    i1, i2 = _pair(modal)
    w1, w2 = float(modal.wn[i1]), float(modal.wn[i2])
    j1, j2 = _pair(modal2)
    v1, v2 = float(modal2.wn[j1]), float(modal2.wn[j2])
    slope = ((v2 - v1) - (w2 - w1)) / step
    wn = math.sqrt(w1 * w2)
    zeta = 0.5 * float(modal.damping_ratio[i1] + modal.damping_ratio[i2])
    ndof = rotor.ndof
    phi = _node_shape(modal, i1, ndof)
    at = DOF_PER_NODE * n
    at_u = DOF_PER_NODE * node
    norm_n = abs(phi[at]) ** 2 + abs(phi[at + 1]) ** 2
    mass = float(np.real(np.conj(phi) @ (rotor.M() @ phi))) / norm_n
    stiffness = mass * wn**2
    participation = math.sqrt((abs(phi[at_u]) ** 2 + abs(phi[at_u + 1]) ** 2) / norm_n)
    elem = [e for e in rotor.shaft_elements if e.n == n][0]
    radius = float(elem.odl) / 2.0
    m_hat = RotorParameters(speed=1.0).m
    params = RotorParameters(
        speed=speed / wn,
        m=m_hat,
        Jp=slope,
        beta=contact_stiffness / stiffness,
        e=unbalance_magnitude * participation / (mass * distance * m_hat),
        mu=friction_coeff,
        zeta=zeta,
        R=radius / distance,
        zeta_s=contact_damping / (2.0 * mass * wn),
        **model_options,
    )
    split0 = (w2 - w1) - slope * speed
    third = float(np.sort(modal.wn)[2])
    bearings = [b for b in rotor.bearing_elements]
    aniso = [
        f"bearing at node {b.n}: kxx {float(np.ravel(b.kxx)[0]):.4g} vs kyy {float(np.ravel(b.kyy)[0]):.4g} N/m"
        for b in bearings if float(np.ravel(b.kxx)[0]) != float(np.ravel(b.kyy)[0])
    ]
    neglected = [
        f"every mode but the first pair (next at {third:.1f} rad/s = {third / wn:.2f} ωn)",
        f"bearing anisotropy: the pair is split by {split0:.2f} rad/s at zero speed ({100 * split0 / wn:.1f} % of ωn); "
        "the reduced model is isotropic (one ωn = sqrt(ω1 ω2))" + (f"; {'; '.join(aniso)}" if aniso else ""),
        f"non-proportional damping: the pair's damping ratios {float(modal.damping_ratio[i1]):.4f} and "
        f"{float(modal.damping_ratio[i2]):.4f} become one ζ = {zeta:.4f}",
        "the speed dependence of bearing coefficients and modes away from this speed (ωn at this speed only)",
        "ROSS's contact damping acts on the full node velocity; rotorrub's acts on the radial velocity only",
        "the rub torque on the spin (ROSS's torque=True) and the shaft's axial and torsional motion",
    ]
    return RossReduction(
        params=params, natural_frequency=wn, modal_mass=mass, modal_stiffness=stiffness, clearance=distance,
        gyroscopic_ratio=slope, pair=(w1, w2), split_at_rest=split0, participation=participation,
        neglected=neglected,
    )


def linear_check(rotor, reduction: RossReduction, n: int, node: int, unbalance: float,
                 speeds: np.ndarray) -> dict[str, np.ndarray]:
    """ROSS's Campbell pair and linear unbalance response at the rub node against the reduced model's.

    Returns arrays over ``speeds`` [rad/s]: ``ross_pair`` (lower, upper undamped
    frequency), ``reduced_pair`` (ω_BW, ω_FW), ``ross_amplitude`` (the largest
    of ``|x|``, ``|y|`` at node ``n``: the orbit's major semi-axis up to the
    phase) and ``reduced_amplitude`` [m].
    """
    speeds = np.asarray(speeds, dtype=float)
    ross_pair, reduced_pair = [], []
    for s in speeds:
        modal = rotor.run_modal(speed=float(s), num_modes=8)
        i1, i2 = _pair(modal)
        ross_pair.append((float(modal.wn[i1]), float(modal.wn[i2])))
        reduced_pair.append(reduction.frequencies(float(s)))
    resp = rotor.run_unbalance_response(node=node, unbalance_magnitude=unbalance, unbalance_phase=0.0,
                                        **{unbalance_speed_keyword(rotor.run_unbalance_response): speeds})
    fr = np.asarray(resp.forced_resp)
    at = DOF_PER_NODE * n
    ross_amp = np.maximum(np.abs(fr[at]), np.abs(fr[at + 1]))
    return {
        "speeds": speeds,
        "ross_pair": np.array(ross_pair),
        "reduced_pair": np.array(reduced_pair),
        "ross_amplitude": ross_amp,
        "reduced_amplitude": np.array([reduction.unbalance_amplitude(float(s), unbalance) for s in speeds]),
    }


def unbalance_speed_keyword(method) -> str:
    """The name ROSS gives the speed grid of ``run_unbalance_response``: ``frequency`` (2.x) or ``speed_range`` (3.x)."""
    return "speed_range" if "speed_range" in inspect.signature(method).parameters else "frequency"


def friction_around_circle(rubbing, radius: float, angles: np.ndarray, speed: float,
                           radial_velocity: float = 0.0) -> np.ndarray:
    """ROSS's rub force at points of a circle of ``radius`` > clearance, the node at rest or moving radially.

    Evaluates ``ross.faults.Rubbing.compute_rubbing_force`` (its own code) at
    ``y = radius (cos a, sin a)`` and returns ``(angle, normal, tangential)``
    rows: the components of the force along ``−e_r`` and along the spin
    direction ``e_θ``. A friction that opposes the surface's slip has a
    tangential component of one sign (against the spin, for a forward-spinning
    shaft) all around the circle.
    """
    out = []
    for a in np.asarray(angles, dtype=float):
        er = np.array([math.cos(a), math.sin(a)])
        et = np.array([-math.sin(a), math.cos(a)])
        y = np.zeros(12)
        ydot = np.zeros(12)
        y[0:2] = radius * er
        ydot[0:2] = radial_velocity * er if radial_velocity else 1e-12 * et  # ROSS divides by |ẏ|
        force = np.asarray(rubbing.compute_rubbing_force(y, ydot, speed))[0:2]
        out.append((a, float(-force @ er), float(force @ et)))
    return np.array(out)
