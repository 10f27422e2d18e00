"""A real machine in, real units out (docs/units.md).

A ``[machine]`` table (in a study file, or a file of its own for
``--machine FILE.toml``) gives the quantities of
:class:`~rotorrub.model.dimensional.DimensionalRotor` as strings with units::

    [machine]
    m = "25 kg"                # disc mass
    Jt = "0.15 kg*m^2"         # transverse inertia of the disc
    Jp = "0.3 kg*m^2"          # polar inertia of the disc
    a = "0.3 m"                # overhang of the disc from the pivot bearing
    b = "0.4 m"                # distance of the stator from the pivot
    c = "0.2 mm"               # radial clearance at the stator
    e = "30 um"                # mass eccentricity
    k_phi = "2.6e5 N*m/rad"    # angular stiffness of the pivot
    k_s = "2.5e6 N/m"          # stator contact stiffness
    D = "20 N*m*s/rad"         # angular damping
    contact_radius = "19 mm"   # optional: rotor radius at the stator (slip speed)
    c_s = "40 N*s/m"           # optional: linear contact damping
    speed = "3000 rpm"         # optional: else given per run / swept

:func:`parse_machine` converts each value once, with pint, checking its
dimension (a ParameterError names the field and the expected dimension), into
a float :class:`DimensionalRotor`; :func:`machine_parameters` then gives the
nondimensional :class:`~rotorrub.model.parameters.RotorParameters` by
:func:`~rotorrub.model.dimensional.to_nondimensional`. The friction coefficient
and law, the regularisation and the speed ramp stay nondimensional options.
:func:`physical_summary` turns a run's nondimensional report into SI numbers
for display (speed in rpm and Hz, displacement at the stator in µm,
frequencies in Hz, contact force in N).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .dimensional import DimensionalRotor, to_nondimensional
from .parameters import MAX_SPEED, MODEL_FIELDS, ParameterError, RotorParameters, check_speed
from .units import (
    ACCELERATION,
    ANGULAR_DAMPING,
    ANGULAR_STIFFNESS,
    DAMPING,
    HC_DAMPING,
    INERTIA,
    LENGTH,
    MASS,
    SPEED,
    STIFFNESS,
    to_si,
    to_unit,
)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

#: the keys of a ``[machine]`` table and the dimension each expects
MACHINE_FIELDS = {
    "m": MASS,
    "Jt": INERTIA,
    "Jp": INERTIA,
    "a": LENGTH,
    "b": LENGTH,
    "c": LENGTH,
    "e": LENGTH,
    "k_phi": ANGULAR_STIFFNESS,
    "k_s": STIFFNESS,
    "D": ANGULAR_DAMPING,
    "g": ACCELERATION,
    "contact_radius": LENGTH,
    "c_s": DAMPING,
    "c_hc": HC_DAMPING,
    "speed": SPEED,
}
#: the largest ê = e/c* (the model's bound on e)
MAX_ECCENTRICITY = MODEL_FIELDS["e"].high
REQUIRED = ("m", "Jt", "Jp", "a", "b", "c", "e", "k_phi", "k_s", "D")

#: the nondimensional parameters every machine fixes; ``g``, ``R``, ``zeta_s``,
#: ``zeta_hc`` and ``speed`` too when it gives ``g``, ``contact_radius``, ``c_s``,
#: ``c_hc``, ``speed`` (see :func:`fixed_by`)
FIXED_BY_MACHINE = ("m", "Jp", "beta", "e", "zeta")


def fixed_by(rotor: DimensionalRotor) -> set[str]:
    """The nondimensional parameters ``rotor`` fixes (the others stay free: options, or a grid)."""
    fixed = set(FIXED_BY_MACHINE)
    optional = {"g": rotor.g != 0.0, "R": rotor.contact_radius is not None, "zeta_s": rotor.c_s != 0.0,
                "zeta_hc": rotor.c_hc != 0.0, "speed": rotor.speed is not None}
    return fixed | {k for k, given in optional.items() if given}


def parse_machine(table: Any, prefix: str = "machine") -> DimensionalRotor:
    """The float :class:`DimensionalRotor` of a ``[machine]`` table of quantity strings."""
    if not isinstance(table, dict):
        raise ParameterError(prefix, f"got {table!r}; allowed: a table of quantities")
    for key in table:
        if key not in MACHINE_FIELDS:
            raise ParameterError(f"{prefix}.{key}", f"unknown key; allowed: {', '.join(MACHINE_FIELDS)}")
    for key in REQUIRED:
        if key not in table:
            raise ParameterError(f"{prefix}.{key}", f"required; expected {MACHINE_FIELDS[key].allowed()}")
    values = {key: to_si(value, f"{prefix}.{key}", MACHINE_FIELDS[key]) for key, value in table.items()}
    try:
        rotor = DimensionalRotor(**values)
    except ParameterError as exc:
        raise ParameterError(f"{prefix}.{exc.field}", str(exc).split(": ", 1)[1]) from None
    e_hat = rotor.e / rotor.contact_displacement  # ê = e/c*: bounded as the model's e (and a run's |x0|)
    if e_hat > MAX_ECCENTRICITY:
        raise ParameterError(f"{prefix}.e", f"got {table['e']!r}: e/c* = {e_hat:.3g} with c* = c a/b = "
                                            f"{rotor.contact_displacement:.3g} m; allowed: e <= {MAX_ECCENTRICITY:g} c*")
    return rotor


def load_machine(path: str | Path) -> DimensionalRotor:
    """Read the ``[machine]`` table of a TOML file (a machine file or a study file)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ParameterError("machine", f"cannot read {str(path)!r}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("machine", f"{str(path)!r} is not valid TOML: {exc}") from None
    if "machine" not in data:
        raise ParameterError("machine", f"{str(path)!r} has no [machine] table; allowed keys: {', '.join(MACHINE_FIELDS)}")
    return parse_machine(data["machine"])


def speed_ratio(rotor: DimensionalRotor, value, field: str = "speed") -> float:
    """``Ω̂ = Ω/ωn`` of a speed quantity (``"3000 rpm"``, ``"690 rad/s"``); above ``MAX_SPEED`` ωn refused in rpm."""
    ratio = to_si(value, field, SPEED) / rotor.natural_frequency
    if ratio > MAX_SPEED:
        check_speed(ratio, field, value, 1.0 / rotor.natural_frequency)
    return ratio


def machine_parameters(rotor: DimensionalRotor, speed=None, **model_options) -> RotorParameters:
    """The nondimensional parameters of ``rotor`` at ``speed`` (a quantity; default: the machine's).

    ``model_options`` are the nondimensional options the machine does not fix
    (``mu``, ``friction``, ``v_min``, ``speed_rate``, ``R`` without a contact
    radius); giving one the machine fixes is refused, naming it.
    """
    fixed = fixed_by(rotor)
    for key in model_options:
        if key in fixed or key == "speed":
            raise ParameterError(
                key, "fixed by the machine; allowed: give its dimensional quantity in the [machine] table"
                + (" (or the speed with units)" if key == "speed" else "")
            )
    if speed is not None:
        ratio = speed_ratio(rotor, speed)
        if not ratio > 0.0:  # echo what was typed, not the ratio it converts to
            raise ParameterError("speed", f"got {speed!r}; allowed: {SPEED.allowed()}, > 0")
        model_options["speed"] = ratio
    return to_nondimensional(rotor, **model_options)


def scales(rotor: DimensionalRotor) -> dict[str, float]:
    """The SI values of the nondimensional units: time, displacement at the stator and at the disc, force."""
    return {
        "natural_frequency_rad_s": rotor.natural_frequency,  # τ = ωn t; Ω = Ω̂ ωn
        "stator_displacement_m": rotor.c,  # r̂ = 1 ↔ the shaft moves by c at the stator
        "disc_displacement_m": rotor.contact_displacement,  # r̂ = 1 ↔ the disc centre moves by c*
        "force_N": rotor.c * rotor.k_phi / rotor.b**2,  # F = N̂ c kφ/b² at the stator
    }


def physical_summary(report: dict, rotor: DimensionalRotor) -> dict[str, Any]:
    """SI numbers of a :func:`rotorrub.analysis.point.run_operating_point` report, for display.

    Speed in rpm and Hz; radii as displacements of the shaft at the stator
    (``r̂ c``) in µm; spectral peaks in Hz (signed: + forward, − backward whirl);
    the largest elastic contact force ``ks c (r̂_max − 1)`` in N (the damping
    share is not in the report's extrema).
    """
    s = scales(rotor)
    wn = s["natural_frequency_rad_s"]
    speed = report["params"]["speed"] * wn
    out: dict[str, Any] = {
        "speed_rpm": to_unit(speed, "rad/s", "rpm"),
        "speed_hz": speed / (2.0 * math.pi),
        "natural_frequency_hz": wn / (2.0 * math.pi),
        "clearance_um": to_unit(rotor.c, "m", "um"),
    }
    for key in ("r_min", "r_max"):
        v = report.get(key)
        out[f"{key}_um"] = None if v is None else to_unit(v * s["stator_displacement_m"], "m", "um")
    r_max = report.get("r_max")
    if r_max is not None:
        out["elastic_contact_force_max_N"] = rotor.k_s * rotor.c * max(r_max - 1.0, 0.0)
    out["peaks_hz"] = [pk["frequency"] * wn / (2.0 * math.pi) for pk in report.get("peaks") or []]
    return out


def apply_machine_table(data: dict) -> dict:
    """A study's parsed TOML with its ``[machine]`` table turned into nondimensional ``[parameters]``.

    The hook :func:`rotorrub.study.spec.parse_study` calls first: the machine's
    nondimensional parameters join ``[parameters]`` (a key there that the
    machine fixes is refused, naming it), and a ``speed`` given with units in
    ``[parameters]`` or ``[grid]`` (a list of quantities, or a range whose
    ``start``/``stop``/``step`` are quantities) becomes ``Ω̂ = Ω/ωn``. A speed
    given as plain numbers stays nondimensional. Returns a new dict; ``data`` is
    not modified.
    """
    if "machine" not in data:
        return data
    rotor = parse_machine(data["machine"])
    out = {k: v for k, v in data.items() if k != "machine"}
    parameters = dict(out.get("parameters", {})) if isinstance(out.get("parameters", {}), dict) else out["parameters"]
    grid = dict(out.get("grid", {})) if isinstance(out.get("grid", {}), dict) else out["grid"]
    if not isinstance(parameters, dict) or not isinstance(grid, dict):
        return out  # parse_study reports the malformed table
    fixed = fixed_by(rotor)
    for section, table in (("parameters", parameters), ("grid", grid)):
        for key in table:
            if key in fixed:
                raise ParameterError(f"{section}.{key}", "fixed by the [machine] table; allowed: change it there, in units")
    if isinstance(parameters.get("speed"), str):
        parameters["speed"] = speed_ratio(rotor, parameters["speed"], "parameters.speed")
    axis = grid.get("speed")
    if isinstance(axis, list):
        grid["speed"] = [speed_ratio(rotor, v, "grid.speed") if isinstance(v, str) else v for v in axis]
    elif isinstance(axis, dict):
        grid["speed"] = {
            k: speed_ratio(rotor, v, f"grid.speed.{k}") if isinstance(v, str) and k in ("start", "stop", "step") else v
            for k, v in axis.items()
        }
    elif isinstance(axis, str):  # the one range syntax ("2000:15000:250 rpm", rotorrub.model.ranges): each value
        from .ranges import parse_values

        values = parse_values(axis, "grid.speed")
        if values.unit is not None:
            grid["speed"] = [speed_ratio(rotor, q, "grid.speed") for q in values.quantities()]
    params = to_nondimensional(rotor, speed=1.0)  # the machine's share; the speed is the study's
    for key in sorted(fixed - {"speed"}):
        parameters[key] = getattr(params, key)
    if rotor.speed is not None:
        parameters["speed"] = rotor.speed / rotor.natural_frequency
    out["parameters"] = parameters
    if grid:
        out["grid"] = grid
    return out


def study_machine(ds) -> DimensionalRotor:
    """The machine of a stored study (its ``[machine]`` table, from the study text in the attributes)."""
    text = ds.attrs.get("study_toml", "") or ""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        data = {}
    if "machine" not in data:
        raise ParameterError("units", "si needs a study with a [machine] table (this store's study has none); allowed: nd")
    return parse_machine(data["machine"])


def store_coordinates(study) -> dict:
    """Physical coordinates for the store of a study with a ``[machine]`` table (none without one).

    ``speed_rpm`` and ``speed_hz`` along a swept ``speed`` (with ``units``
    attributes), and the SI scales of the nondimensional units as attributes of
    a scalar ``scales`` coordinate: what turns any stored value into SI.
    """
    import xarray as xr

    try:
        data = tomllib.loads(study.text or "")
    except tomllib.TOMLDecodeError:
        return {}
    if "machine" not in data:
        return {}
    rotor = parse_machine(data["machine"])
    wn = rotor.natural_frequency
    coords = {"scales": xr.Variable((), 0, {"long_name": "SI scales of the nondimensional units (docs/units.md)",
                                            **scales(rotor)})}
    for axis in study.grid:
        if axis.name == "speed":
            omega = np.asarray(axis.values, dtype=np.float64) * wn
            coords["speed_rpm"] = xr.Variable(("speed",), omega * (60.0 / (2.0 * math.pi)),
                                              {"long_name": "spin speed", "units": "rpm"})
            coords["speed_hz"] = xr.Variable(("speed",), omega / (2.0 * math.pi),
                                             {"long_name": "spin speed (revolutions per second)", "units": "Hz"})
    return coords


def physical_dataset(ds):
    """A copy of a stored study's Dataset in SI display units, for figures (docs/units.md).

    The ``speed`` coordinate in rpm; the Poincaré points, ``r_max`` and
    ``r_min`` as displacements of the shaft at the stator in µm (rates in
    µm/s); frequencies (``frequency``, ``peak_frequency``, ``whirl_speed``) in
    Hz. ``attrs["clearance"]`` is the clearance in the radius unit (the line
    the bifurcation plot draws). The stored data are not changed.
    """
    rotor = study_machine(ds)
    sc = scales(rotor)
    wn = sc["natural_frequency_rad_s"]
    um = to_unit(sc["stator_displacement_m"], "m", "um")
    hz = wn / (2.0 * math.pi)
    out = ds.copy()
    if "speed" in out.coords:
        out = out.assign_coords(speed=out["speed"] * (wn * 60.0 / (2.0 * math.pi)))
        out["speed"].attrs.update({"long_name": "spin speed", "symbol": "Ω", "units": "rpm"})
    if "poincare" in out:
        rate = (out["state"] == "dphi_x") | (out["state"] == "dphi_y")
        out["poincare"] = out["poincare"] * um * (1.0 + (wn - 1.0) * rate)
        out["poincare"].attrs.update({"long_name": "Poincaré points: shaft displacement at the stator (rates per s)",
                                      "units": "µm"})
    for name in ("r_max", "r_min"):
        if name in out:
            out[name] = out[name] * um
            out[name].attrs.update({"units": "µm"})
    for name in ("frequency", "peak_frequency", "whirl_speed"):
        if name in out.variables:
            attrs = dict(out[name].attrs, units="Hz")
            if name in out.coords:
                out = out.assign_coords({name: out[name] * hz})
            else:
                out[name] = out[name] * hz
            out[name].attrs.update(attrs)
    out.attrs["clearance"] = um
    out.attrs["units_system"] = "si"
    return out


__all__ = [
    "apply_machine_table",
    "store_coordinates",
    "study_machine",
    "physical_dataset",
    "FIXED_BY_MACHINE",
    "MACHINE_FIELDS",
    "load_machine",
    "machine_parameters",
    "parse_machine",
    "physical_summary",
    "scales",
    "speed_ratio",
]
