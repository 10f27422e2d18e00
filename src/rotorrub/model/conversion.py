"""One conversion of values with units to a model's units, for every entry point (docs/units.md, "Models").

A model integrates in its own units: ``scales.length_m`` metres, ``scales.time_s``
seconds and ``scales.force_N`` newtons per unit (docs/ndof.md §1). Every
command that takes a value of a model — ``--speed``, ``--value NAME=VALUE``,
``branch --to``, ``campbell --speeds``, a study file's ``[parameters]`` and
``[grid]``, a run-up's rate (``"100 rpm/s"``), a basin's axes — converts it
here, and here only:

* a parameter (:func:`to_model`) by the model's own :meth:`~Model.replace`,
  which holds the factors (``Ω_model = Ω[rad/s]·T``, ``Ω̇_model = Ω̇[rad/s²]·T²``,
  lengths ``/L``, stiffnesses ``·L/F`` …), so ``"1500 rpm"`` gives to the
  last bit the number ``1500·2π/60·T`` typed in model units;
* a state coordinate (:func:`state_to_model`, basin axes): a length ``/L``
  for a displacement (a modal coordinate ``q_i`` is in the model's length
  unit: the mode shape times ``q_i L`` is the displacement, docs/ndof.md §1),
  a speed ``·T/L`` for a rate (names ending in ``'``).

A plain number is already in model units. A value with a unit on a model with
no SI scales is refused, naming the field.
"""

from __future__ import annotations

import math

import numpy as np

from .parameters import ParameterError
from .ranges import Values, parse_values


def _plain_number(value) -> bool:
    if isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool):
        return True
    if isinstance(value, str):
        try:
            float(value)
        except ValueError:
            return False
        return True
    return False


def _renamed(exc: ParameterError, field: str) -> ParameterError:
    message = str(exc)
    head = f"{exc.field}: "
    if message.startswith(head):
        message = message[len(head):]
    return ParameterError(field, message)


def to_model(model, name: str, value, field: str | None = None) -> float:
    """The value of parameter ``name`` of ``model`` in model units: a number (model units, as it is) or a
    quantity string (``"1500 rpm"``, ``"100 rpm/s"``, ``"50 um"``) converted by ``model.replace``.

    A ParameterError names ``field`` (default ``name``).
    """
    field = field or name
    if not _plain_number(value) and getattr(model, "scales", None) is None:
        raise ParameterError(field, f"got {value!r}: model {model.name!r} has no SI scales, so values are in its "
                                    "own units; allowed: a number")
    try:
        changed = model.replace(**{name: value})
    except ParameterError as exc:
        raise _renamed(exc, field) from None
    return float(changed.parameters()[name])


def speed_to_model(model, value, field: str = "speed") -> float:
    """:func:`to_model` of the spin speed (``"1500 rpm"`` → ``1500·2π/60·T``)."""
    return to_model(model, "speed", value, field)


def rate_to_model(model, value, field: str = "speed_rate") -> float:
    """:func:`to_model` of the spin acceleration of a run-up (``"100 rpm/s"`` → ``100·2π/60·T²``)."""
    return to_model(model, "speed_rate", value, field)


def values_to_model(model, name: str, values: Values | str, field: str | None = None) -> np.ndarray:
    """Every value of a range or list (:mod:`rotorrub.model.ranges`) of parameter ``name`` in model units."""
    field = field or name
    if isinstance(values, str):
        values = parse_values(values, field)
    return np.array([to_model(model, name, q, field) for q in values.quantities()], dtype=np.float64)


def state_to_model(model, state: str, values: Values | str, field: str) -> np.ndarray:
    """Values of the state coordinate ``state`` in model units: a length ``/L``, or for a rate (a name ending
    in ``'``) a speed ``·T/L``; numbers are model units already."""
    from . import units as _units
    from .ndof_units import VELOCITY

    if isinstance(values, str):
        values = parse_values(values, field)
    if values.unit is None:
        return np.asarray(values.magnitudes, dtype=np.float64).copy()
    sc = getattr(model, "scales", None)
    if sc is None:
        raise ParameterError(field, f"got {values.text or values.unit!r}: model {model.name!r} has no SI scales, so "
                                    "its states are in its own units; allowed: numbers")
    rate = state.endswith("'")
    dimension, per_si = (VELOCITY, sc.time_s / sc.length_m) if rate else (_units.LENGTH, 1.0 / sc.length_m)
    return np.array([_units.to_si(q, field, dimension) * per_si for q in values.quantities()], dtype=np.float64)


# ---------------------------------------------------------------- back out: model units → SI for display


def speed_si(model, speed: float | None = None) -> dict:
    """``{"speed_rpm", "speed_hz"}`` of a model speed (default the model's): ``Ω·60/(2π T)`` rpm,
    ``Ω/(2π T)`` Hz."""
    T = model.scales.time_s
    s = model.speed if speed is None else float(speed)
    return {"speed_rpm": s * 60.0 / (2.0 * math.pi * T), "speed_hz": s / (2.0 * math.pi * T)}


def contacts_in_model_units(contacts: list[dict], scales) -> list[dict]:
    """A run report's ``contacts`` (SI where the model has scales: m, Hz, N) back in model units
    (``r/L``, ``2π T f``, ``F/F₀``), for ``--units nd``."""
    L, T, F = scales.length_m, scales.time_s, scales.force_N
    out = []
    for c in contacts:
        c = dict(c)
        for key in ("r_min", "r_max"):
            if c.get(key) is not None:
                c[key] = c[key] / L
        if c.get("force_max") is not None:
            c["force_max"] = c["force_max"] / F
        c["peaks"] = [{"frequency": pk["frequency"] * 2.0 * math.pi * T, "amplitude": pk["amplitude"] / L}
                      for pk in c.get("peaks") or []]
        out.append(c)
    return out



def _rpm(model) -> float:
    return 60.0 / (2.0 * math.pi * model.scales.time_s)


def model_branch_si(report: dict, model) -> dict:
    """The ``"si"`` object of ``branch --model --json``: the continued value in rpm (a speed branch; other
    values stay in model units), ``r_min``/``r_max`` (model lengths at the first contact) in µm."""
    name = report["parameter"]
    um = model.scales.length_m * 1e6
    factor, key, unit = (_rpm(model), "speed_rpm", "rpm") if name == "speed" else (1.0, name, "model units")

    def num(v):
        return None if v is None else v * factor

    def length(v):
        return None if v is None else v * um

    return {
        "unit": unit,
        "clearance_um": [c.clearance * um for c in model.contacts],
        "points": [{key: num(p[name]), "r_min_um": length(p["r_min"]), "r_max_um": length(p["r_max"])}
                   for p in report["points"]],
        "special": [{"type": sp["type"], key: num(sp[name]), "r_max_um": length(sp["r_max"])}
                    for sp in report["special"]],
        "stable_intervals": [{**iv, "from": num(iv["from"]), "to": num(iv["to"]), "unit": unit}
                             for iv in report["stable_intervals"]],
    }


def model_basin_si(report: dict, model) -> dict:
    """The ``"si"`` object of ``basin --model --json``: the speed in rpm, the clearances and each attractor's
    radii at the first contact in µm."""
    um = model.scales.length_m * 1e6
    return {
        **speed_si(model),
        "clearance_um": [c.clearance * um for c in model.contacts],
        "attractors": [{"label": a["label"], "r_min_um": a["r_min"] * um, "r_max_um": a["r_max"] * um}
                       for a in report["attractors"]],
    }

__all__ = ["contacts_in_model_units", "model_basin_si", "model_branch_si", "rate_to_model", "speed_si",
           "speed_to_model", "state_to_model", "to_model", "values_to_model"]
