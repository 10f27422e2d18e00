"""What the N-DOF rotor is built from (docs/ndof.md §1): contacts and unbalances in SI, contacts in model units.

:class:`ContactSpec` and :class:`UnbalanceSpec` are what a user gives (SI);
:class:`ContactValues` what the kernels read (model units, :mod:`rotorrub.model.ndof_build`).
"""

from __future__ import annotations

from dataclasses import dataclass

FRICTION_LAWS = ("ramp", "tanh")
CONTACT_LAWS = ("linear", "hertz")

# ---------------------------------------------------------------- what the user gives (SI)


@dataclass(frozen=True)
class ContactSpec:
    """One rub location in SI (docs/ndof.md §1).

    ``dofs``: the indices of its x and y translation (spin positive from x to
    y); ``clearance`` [m]; ``stiffness`` [N/m, or N/m^e for ``law="hertz"``
    with ``exponent`` e ≥ 1]; ``damping`` [N s/m] (linear, on the radial
    speed), ``hunt_crossley`` α [s/m] (``N = N_e(1 + α ṙ) + c ṙ``); ``mu``,
    ``friction`` (ramp/tanh) and ``v_min`` [m/s] (``None``: 0.01 clearance·ω1,
    the overhung rotor's default); ``radius`` [m] of the rotor surface;
    ``offset`` [m] of the stator centre; a stator of its own when
    ``stator_mass`` [kg] and ``stator_stiffness`` [N/m] are given
    (``stator_damping`` [N s/m]); ``max_penetration`` [m] the largest
    penetration the contact law vouches for (``None``: one clearance;
    docs/models.md, "Validity").
    """

    dofs: tuple[int, int]
    clearance: float
    stiffness: float
    name: str = ""
    law: str = "linear"
    exponent: float = 1.0
    damping: float = 0.0
    hunt_crossley: float = 0.0
    mu: float = 0.0
    friction: str = "ramp"
    v_min: float | None = None
    radius: float = 0.0
    offset: tuple[float, float] = (0.0, 0.0)
    stator_mass: float | None = None
    stator_stiffness: float | None = None
    stator_damping: float = 0.0
    max_penetration: float | None = None


@dataclass(frozen=True)
class ProbeSpec:
    """A probe: the x, y translation dofs ``dofs`` whose displacement every summary reports, and its ``name``."""

    dofs: tuple[int, int]
    name: str = ""


@dataclass(frozen=True)
class UnbalanceSpec:
    """An unbalance ``value`` [kg m] at translation dofs ``dofs`` (x, y), at ``phase`` [rad] from x at θ = 0."""

    dofs: tuple[int, int]
    value: float
    phase: float = 0.0


# ---------------------------------------------------------------- what the kernels read (model units)


@dataclass(frozen=True)
class ContactValues:
    """A contact in model units (length ``L``, time ``T``, force ``m_ref L/T²``)."""

    name: str
    clearance: float
    stiffness: float
    hertz: bool
    exponent: float
    damping: float
    alpha: float
    mu: float
    friction: str
    v_min: float
    radius: float
    offset: tuple[float, float]
    stator: tuple[float, float, float] | None  # (mass, stiffness, damping)
    max_penetration: float | None = None  # model length; None: one clearance (docs/models.md, "Validity")


__all__ = ["CONTACT_LAWS", "FRICTION_LAWS", "ContactSpec", "ContactValues", "ProbeSpec", "UnbalanceSpec"]
