"""A study's grid: each swept axis's values, made once from the study file (docs/study-format.md, docs/units.md).

An axis is a list (``[1.0, 2.0]``, ``["1000 rpm", "1500 rpm"]``), a range table
``{start, stop, step|num}`` (numbers, or quantities with one unit: ``{start =
"500 rpm", stop = "2500 rpm", step = "50 rpm"}``) or a string in the one range
syntax of every command (``"500:2500:50 rpm"``, ``"0:200:#41 um"``,
:mod:`rotorrub.model.ranges`). Values with a unit are converted to the model's
units by the one conversion (:mod:`rotorrub.model.conversion`): a ``[model]``
study's model has SI scales; the built-in rotor's takes its quantities through a
``[machine]`` table (converted before, :func:`rotorrub.model.machine.apply_machine_table`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..model.parameters import FRICTION_LAWS, MODEL_FIELDS, ParameterError
from ..model.ranges import Values, parse_table, parse_values, table_count
from .checks import LIMITS, _error, _float, _reraise, _shown

GRID_PARAMETERS = tuple(MODEL_FIELDS) + ("friction",)

@dataclass(frozen=True)
class GridAxis:
    """One swept parameter: its name and values, in the order they are stored.

    ``spec`` is the form the study file gave (a list or a range table).
    """

    name: str
    values: tuple
    spec: Any

    @property
    def size(self) -> int:
        return len(self.values)

    @property
    def monotonic(self) -> int:
        """``+1`` increasing, ``−1`` decreasing, ``0`` neither or non-numeric (one value: ``+1``)."""
        if self.name == "friction":
            return 0
        d = np.diff(np.asarray(self.values, dtype=float))
        if np.all(d > 0):
            return 1
        if np.all(d < 0):
            return -1
        return 0

    def to_dict(self) -> Any:
        return self.spec


def _range_values(spec: dict, key: str) -> np.ndarray:
    """The values of a range table of numbers, as written (:func:`rotorrub.model.ranges.range_values`: each
    value the double nearest its exact decimal value, the count exact and bounded by ``LIMITS['grid.points']``)."""
    return _values(spec, key).magnitudes


def _values(spec: Any, key: str) -> Values:
    """An axis's magnitudes and unit, as written (a list, a range table or a range string)."""
    high = LIMITS["grid.points"][1]
    if isinstance(spec, dict):
        num = spec.get("num")
        if num is not None and not (isinstance(num, int) and not isinstance(num, bool) and 1 <= num <= high):
            raise _error(f"{key}.num", f"got {_shown(num)}; allowed: an integer from 1 to {high} "
                                       f"(at most {high} points)")
        return parse_table(spec, key, max_values=high)
    if isinstance(spec, str):
        return parse_values(spec, key, max_values=high)
    if not spec:
        raise _error(key, "got an empty list; allowed: a non-empty list of numbers or a range table")
    magnitudes, units = [], set()
    for v in spec:
        if isinstance(v, str):
            one = parse_values(v, key, max_values=1)
            magnitudes.append(float(one.magnitudes[0]))
            units.add(one.unit)
        else:
            magnitudes.append(_float(v, key))
            units.add(None)
    if len(units) > 1:
        raise _error(key, "values with different units; allowed: one unit for every value of an axis")
    return Values(np.array(magnitudes, dtype=np.float64), units.pop(), "")


def _axis_size(spec: Any) -> int:
    """The number of values an axis will have, without making them (0 when the spec is malformed)."""
    return table_count(spec)


def _converted(name: str, values: Values, key: str, model) -> np.ndarray:
    """An axis's values in the units the model computes in (the one conversion, rotorrub.model.conversion)."""
    if values.unit is None:
        return values.magnitudes
    if model is None:
        raise _error(key, f"got values in {values.unit!r}: the built-in rotor's values are nondimensional; allowed: "
                          "numbers, or quantities with a [machine] table (docs/units.md)")
    from ..model.conversion import to_model

    return np.array([to_model(model, name, q, key) for q in values.quantities()], dtype=np.float64)


def _parse_axis(name: str, spec: Any, model=None) -> GridAxis:
    key = f"grid.{name}"
    if model is not None and name not in model.parameters():
        raise _error(key, f"unknown value of model {model.name!r}; allowed: {', '.join(model.parameters())}")
    if model is None and name not in GRID_PARAMETERS:
        raise _error(key, f"unknown parameter; allowed: {', '.join(GRID_PARAMETERS)}")
    if name == "friction":
        if not isinstance(spec, list) or not spec:
            raise _error(key, f"got {spec!r}; allowed: a list of friction laws ({', '.join(FRICTION_LAWS)})")
        for v in spec:
            if v not in FRICTION_LAWS:
                raise _error(key, f"got {v!r}; allowed: {', '.join(FRICTION_LAWS)}")
        values = [str(v) for v in spec]
        if len(set(values)) != len(values):
            raise _error(key, "repeated values; allowed: distinct values")
        return GridAxis(name=name, values=tuple(values), spec=spec)
    if not isinstance(spec, (dict, list, str)):
        raise _error(key, f"got {spec!r}; allowed: a list of values, a range {{start, stop, num|step}} or a range "
                          "string 'START:STOP:STEP UNIT'")
    ranged = not isinstance(spec, list)
    arr = _converted(name, _values(spec, key), key, model)
    if ranged:
        if arr.size > 1 and not (np.all(np.diff(arr) > 0) or np.all(np.diff(arr) < 0)):
            raise _error(f"{key}.step", "repeated values (the step is below the resolution of the numbers); "
                         "allowed: a larger step")
        # a range is monotonic: its ends bound every value, so they alone are checked
        checked = [float(arr.min()), float(arr.max())]
    else:
        checked = arr.tolist()
        if len(set(checked)) != len(checked):
            raise _error(key, "repeated values; allowed: distinct values")
    for v in checked:
        try:
            if model is not None:
                model.replace(**{name: v})
            else:
                MODEL_FIELDS[name].check(v)
        except ParameterError as exc:
            raise _reraise("grid", exc) from None
    return GridAxis(name=name, values=tuple(arr.tolist()), spec=spec)


__all__ = ["GRID_PARAMETERS", "GridAxis"]
