"""Physical quantities at the front door (docs/units.md), with pint.

A value given as a string with units (``"25 kg"``, ``"2.5e6 N/m"``, ``"0.2 mm"``,
``"3000 rpm"``) is parsed once, checked against the dimension its field
expects, and turned into a plain float in SI units (kg, m, s, rad). Nothing
downstream sees pint: the kernels get the nondimensional record of
:mod:`rotorrub.model.parameters`, the outputs convert back with
:func:`to_unit` for display.

Angles are dimensionless in pint (rad = 1), so ``"2e4 N*m"`` and
``"2e4 N*m/rad"`` are the same angular stiffness, and ``"100 N*m/deg"``
converts by 180/π. A spin speed must name its angle (``rpm``, ``rad/s``,
``rev/s``, ``deg/s``): ``"50 Hz"`` or ``"50 1/s"`` is refused, because
pint reads Hz as 1/s (= 1 rad/s), not as one revolution a second.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from .parameters import ParameterError, _shown


@lru_cache(maxsize=1)
def registry():
    """The one pint :class:`~pint.UnitRegistry` of rotorrub (``rev`` = one revolution)."""
    import pint

    ureg = pint.UnitRegistry()
    ureg.define("rev = revolution")
    return ureg


@dataclass(frozen=True)
class Dimension:
    """What a field measures: its SI unit (the float it is converted to) and an example."""

    name: str  # in words: "a length"
    si: str  # the SI unit the value is converted to, as pint spells it
    example: str

    def allowed(self) -> str:
        return f"{self.name} [{self.si}], e.g. {self.example!r}"


LENGTH = Dimension("a length", "m", "0.2 mm")
MASS = Dimension("a mass", "kg", "25 kg")
INERTIA = Dimension("a moment of inertia", "kg*m**2", "0.1 kg*m^2")
ANGULAR_STIFFNESS = Dimension("an angular stiffness", "N*m/rad", "2e4 N*m/rad")
STIFFNESS = Dimension("a stiffness", "N/m", "2.5e6 N/m")
ANGULAR_DAMPING = Dimension("an angular damping", "N*m*s/rad", "5 N*m*s/rad")
DAMPING = Dimension("a damping coefficient", "N*s/m", "40 N*s/m")
HC_DAMPING = Dimension("a Hunt-Crossley damping (per unit penetration)", "N*s/m**2", "2e5 N*s/m^2")
ACCELERATION = Dimension("an acceleration", "m/s**2", "9.81 m/s^2")
SPEED = Dimension("a spin speed", "rad/s", "3000 rpm")


def quantity(text: str, field: str):
    """``text`` as a pint Quantity; a ParameterError naming ``field`` if pint cannot read it."""
    import pint

    try:
        q = registry().Quantity(text)
    except Exception as exc:  # noqa: BLE001 - pint's parser fails in many ways (AssertionError on some garbage)
        why = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        raise ParameterError(field, f"got {_shown(text)}, not a quantity pint can read ({why[:120]}); "
                                    "allowed: a number and a unit, e.g. '25 kg'") from None
    if not isinstance(q, (registry().Quantity, int, float)):
        raise ParameterError(field, f"got {_shown(text)}, not a quantity; allowed: a number and a unit, e.g. '25 kg'")
    if not isinstance(q, registry().Quantity):  # a bare number parses to a plain float/int
        q = registry().Quantity(q)
    return q


def to_si(value, field: str, dimension: Dimension) -> float:
    """The float of ``value`` in ``dimension.si``; a ParameterError naming the field and the dimension.

    ``value`` is a string with units. A bare number is accepted only if it is 0
    (unambiguous in any unit); anything else needs its unit.
    """
    if isinstance(value, bool):
        raise ParameterError(field, f"got {value!r}; allowed: {dimension.allowed()}")
    if isinstance(value, (int, float)):
        if value == 0:
            return 0.0
        raise ParameterError(field, f"got {value!r} without a unit; allowed: {dimension.allowed()}")
    if not isinstance(value, str):
        raise ParameterError(field, f"got {value!r}; allowed: {dimension.allowed()}")
    q = quantity(value, field)
    target = registry().Unit(dimension.si)
    if q.dimensionality != target.dimensionality:
        got = "no unit" if q.dimensionless else f"dimension {q.dimensionality}"
        raise ParameterError(
            field, f"got {value!r} ({got}); expected dimension {target.dimensionality}: "
            f"allowed: {dimension.allowed()}",
        )
    if dimension is SPEED and "radian" not in dict(q.to_base_units().unit_items()):
        raise ParameterError(
            field, f"got {value!r}: a frequency without an angle is ambiguous for a spin speed "
            f"(pint reads Hz as rad/s); allowed: {dimension.allowed()}, or 'rev/s'",
        )
    v = float(q.to(target).magnitude)
    if not math.isfinite(v):
        raise ParameterError(field, f"got {value!r}, not finite; allowed: {dimension.allowed()}")
    return v


def to_unit(value_si: float, si: str, unit: str) -> float:
    """Convert an SI float (in unit ``si``) to ``unit`` for display (``"rpm"``, ``"um"``, ``"Hz"``...)."""
    return float(registry().Quantity(value_si, si).to(unit).magnitude)
