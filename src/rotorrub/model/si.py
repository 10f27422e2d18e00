"""SI numbers beside the nondimensional ones of a branch, a basin map and a ramp (docs/units.md).

With a machine (``--machine FILE.toml``) every command's JSON carries an ``"si"``
object: speeds in rpm and Hz, radii as displacements of the shaft at the stator
in µm (``r̂ c``), frequencies in Hz. These are the conversions of
:func:`rotorrub.model.machine.scales`; the nondimensional values stay where they were.
"""

from __future__ import annotations

import math
from typing import Any

from .machine import DimensionalRotor, scales
from .parameters import ParameterError


def rpm(rotor: DimensionalRotor, speed: float | None) -> float | None:
    """``Ω̂`` in rpm (``Ω = Ω̂ ωn``)."""
    return None if speed is None else speed * rotor.natural_frequency * 60.0 / (2.0 * math.pi)


def hz(rotor: DimensionalRotor, frequency: float | None) -> float | None:
    """A nondimensional angular frequency in Hz."""
    return None if frequency is None else frequency * rotor.natural_frequency / (2.0 * math.pi)


def um(rotor: DimensionalRotor, r: float | None) -> float | None:
    """A radius in clearances as the shaft's displacement at the stator, µm."""
    return None if r is None else r * scales(rotor)["stator_displacement_m"] * 1e6


def rate_ratio(rotor: DimensionalRotor, value, field: str = "rate") -> float:
    """``dΩ̂/dτ = (dΩ/dt) / ωn²`` of an angular acceleration quantity (``"50 rpm/s"``, ``"5 rad/s^2"``)."""
    from .units import quantity, registry

    q = quantity(str(value), field)
    target = registry().Unit("rad/s**2")
    if q.dimensionality != (registry().Unit("1/s**2")).dimensionality and q.dimensionality != target.dimensionality:
        raise ParameterError(field, f"got {value!r}; allowed: a spin acceleration with units, e.g. '50 rpm/s'")
    return float(q.to(target).magnitude) / rotor.natural_frequency**2


def branch_si(report: dict[str, Any], rotor: DimensionalRotor) -> dict[str, Any]:
    """The ``"si"`` object of ``branch --json``: points, special points and intervals in rpm / µm (speed branches)."""
    name = report["parameter"]
    conv = (lambda v: rpm(rotor, v)) if name == "speed" else (lambda v: v)
    key = "speed_rpm" if name == "speed" else name
    return {
        "natural_frequency_hz": hz(rotor, 1.0),
        "clearance_um": um(rotor, 1.0),
        "points": [{key: conv(p[name]), "r_min_um": um(rotor, p["r_min"]), "r_max_um": um(rotor, p["r_max"])}
                   for p in report["points"]],
        "special": [{"type": s["type"], key: conv(s[name]), "r_max_um": um(rotor, s["r_max"])}
                    for s in report["special"]],
        "stable_intervals": [{**iv, "from": conv(iv["from"]), "to": conv(iv["to"]), "unit": "rpm" if name == "speed" else "1"}
                             for iv in report["stable_intervals"]],
    }


def basin_si(report: dict[str, Any], rotor: DimensionalRotor, speed: float) -> dict[str, Any]:
    """The ``"si"`` object of ``basin --json``: the speed in rpm and each attractor's radii in µm."""
    return {
        "speed_rpm": rpm(rotor, speed),
        "natural_frequency_hz": hz(rotor, 1.0),
        "clearance_um": um(rotor, 1.0),
        "attractors": [{"label": a["label"], "r_min_um": um(rotor, a["r_min"]), "r_max_um": um(rotor, a["r_max"])}
                       for a in report["attractors"]],
    }


def ramp_si(report: dict[str, Any], rotor: DimensionalRotor) -> dict[str, Any]:
    """The ``"si"`` object of ``runup --json``: speeds in rpm, radii in µm, per revolution."""
    return {
        "natural_frequency_hz": hz(rotor, 1.0),
        "clearance_um": um(rotor, 1.0),
        "speed_rpm": [rpm(rotor, v) for v in report["speed"]],
        "r_max_um": [um(rotor, v) for v in report["r_max"]],
    }


__all__ = ["basin_si", "branch_si", "hz", "ramp_si", "rate_ratio", "rpm", "um"]
