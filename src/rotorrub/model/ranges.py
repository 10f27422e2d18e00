"""One syntax for a list of values, with units, for every command (docs/units.md, "Ranges").

::

    "1000:3000:25 rpm"     start:stop:step   1000, 1025, …, 3000 rpm (stop included when it lies on the grid)
    "0:200:#41 um"         start:stop:#count 41 values from 0 to 200 µm, both ends included
    "4,6.9"                a comma list      4 and 6.9 (no unit: model units)
    "1500 rpm"             one value

**Step or count.** The third field is a *step* (in the range's unit), unless it
is written ``#N``: then it is the *count* of values, ends included. With a
unit, a step larger than the span, or an integer step that does not reach the
stop (``"0:200:41 um"`` read as step 41 µm would give 0, 41, …, 164) is refused
as ambiguous: it may be a count written without its ``#``. Without a unit
``A:B:STEP`` keeps the meaning ``campbell --speeds`` always gave it (a step).
One unit, at the end, applies to start, stop and step (or to every item of a
list); a list whose items name different units is refused.

The values are made as written: ``start + i·step`` is the double nearest the
exact decimal value (``"1:8:0.05"`` gives the double written ``1.45``, not
``1.0 + 9·0.05``), by one correctly rounded division of integers
(:func:`range_values`); so a stored coordinate reads as typed. The count is
exact too, and bounded before any value is made.

This module reads the syntax only: the magnitudes and the unit. The conversion
to a model's units is :mod:`rotorrub.model.conversion` (one conversion for every
entry point); the old forms (``campbell --speeds A:B:STEP``, ``basin --x
NAME:A:B:NUM``, study tables ``{start, stop, step|num}``) read through here too.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation

import numpy as np

from .parameters import ParameterError

MAX_VALUES = 10_000_000
_EXACT = 2**53  # integers below this are exact doubles
_NUM = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?"
_UNIT = r"[A-Za-zµμ°%/(][^:,#]*?"
_RANGE = re.compile(rf"^\s*({_NUM})\s*:\s*({_NUM})\s*:\s*(#\s*\d+|{_NUM})\s*({_UNIT})?\s*$")
_ITEM = re.compile(rf"^\s*({_NUM})\s*({_UNIT})?\s*$")
ALLOWED = ("'START:STOP:STEP UNIT' (stop included on the grid), 'START:STOP:#N UNIT' (N values, ends "
           "included), or a comma list 'A,B,... UNIT'; the unit is optional (none: model units), e.g. "
           "'1000:3000:25 rpm', '0:200:#41 um', '4,6.9'")


@dataclass(frozen=True)
class Values:
    """Magnitudes as written and their unit (``None``: none given, model units)."""

    magnitudes: np.ndarray
    unit: str | None
    text: str = ""

    def __len__(self) -> int:
        return int(self.magnitudes.size)

    def quantities(self) -> list:
        """Each value as a quantity string ``"1500.0 rpm"`` (or a float without a unit), for the conversion."""
        if self.unit is None:
            return [float(v) for v in self.magnitudes]
        return [f"{float(v)!r} {self.unit}" for v in self.magnitudes]


# ---------------------------------------------------------------- exact decimal grids


def _scaled(values: list[float]) -> tuple[list[int], int] | None:
    """Integers ``I`` and ``k`` with ``value = I / 10**k`` exactly, from each value's shortest decimal form.

    ``None`` when that needs more than 22 decimals or integers beyond 2**53 (then
    the plain floating-point formula is used).
    """
    try:
        decs = [Decimal(repr(float(v))) for v in values]
        k = max(0, max(-int(d.as_tuple().exponent) for d in decs))
        if k > 22 or any(d.adjusted() + k > 15 for d in decs if d != 0):
            return None
        ints = [int(d.scaleb(k)) for d in decs]
    except (InvalidOperation, OverflowError, ValueError):
        return None
    if any(abs(i) >= _EXACT for i in ints):
        return None
    return ints, k


def range_count(start: float, stop: float, step: float) -> int:
    """How many values ``start + i·step`` lie from start to stop (stop included on the grid), counted exactly."""
    sc = _scaled([start, stop, step])
    if sc is not None:
        (s_, e_, t_), _ = sc
        return max(0, (e_ - s_) // t_ + 1)
    ratio = (stop - start) / step
    return int(math.floor(ratio * (1.0 + 1e-12) + 1e-9)) + 1 if ratio < 2 * MAX_VALUES else 2 * MAX_VALUES


def range_values(start: float, stop: float, *, step: float | None = None, num: int | None = None,
                 key: str = "range", max_values: int = MAX_VALUES) -> np.ndarray:
    """The values of a range by step or by count, as written (module docstring); a ParameterError naming
    ``key.step`` / ``key.num`` / ``key.stop`` on a bad one.

    By count: ``(S·(n−1) + i·(E−S)) / ((n−1)·10**k)``, ends exact. By step: ``(S + i·T) / 10**k``; the step's
    sign must be that of ``stop − start``.
    """
    if (num is None) == (step is None):
        raise ParameterError(key, "a range needs exactly one of num or step; allowed: {start, stop, num} or "
                                  "{start, stop, step}")
    if num is not None:
        if isinstance(num, bool) or not isinstance(num, (int, np.integer)) or not 1 <= num <= max_values:
            raise ParameterError(f"{key}.num", f"got {num!r}; allowed: an integer from 1 to {max_values} "
                                               f"(at most {max_values} points)")
        if num > 1 and start == stop:
            raise ParameterError(f"{key}.stop", f"got {stop!r} = start with num = {num}; allowed: stop != start")
        if num == 1:
            return np.array([float(start)])
        sc = _scaled([start, stop])
        d = int(num) - 1
        if sc is not None:
            (s_, e_), k = sc
            den = d * 10**k
            if den < _EXACT and max(abs(s_ * d), abs(e_ * d)) < _EXACT:
                return (s_ * d + np.arange(num, dtype=np.int64) * (e_ - s_)) / float(den)
        return np.linspace(start, stop, int(num))
    # signs compared, not the product (it underflows to zero for tiny values: 1e-167 · 1e-167)
    if step == 0.0 or (stop != start and (stop > start) != (step > 0.0)):
        raise ParameterError(f"{key}.step", f"got {step!r}; allowed: a non-zero step with the sign of stop - start")
    n = range_count(start, stop, step)
    if n > max_values:
        raise ParameterError(f"{key}.step", f"got {step!r}: {n} values; allowed: at most {max_values} points")
    sc = _scaled([start, stop, step])
    if sc is not None:
        (s_, e_, t_), k = sc
        if abs(s_) + (n - 1) * abs(t_) < _EXACT:
            return (s_ + np.arange(n, dtype=np.int64) * t_) / 10.0**k
    return start + np.arange(n, dtype=np.float64) * step


# ---------------------------------------------------------------- the text syntax


def _finite(text: str, field: str, whole: str) -> float:
    v = float(text)
    if not math.isfinite(v):
        raise ParameterError(field, f"got {whole!r}: {text} is not finite; allowed: {ALLOWED}")
    return v


def _unit(text: str | None) -> str | None:
    return None if text is None or not text.strip() else text.strip()


def parse_values(text, field: str, *, max_values: int = MAX_VALUES) -> Values:
    """``"1000:3000:25 rpm"``, ``"0:200:#41 um"``, ``"4,6.9"`` or ``"1500 rpm"`` → :class:`Values`.

    Reads the syntax only (the unit is kept as text, checked by the conversion). Bad input: a ParameterError
    naming ``field`` and the allowed forms.
    """
    if not isinstance(text, str) or not text.strip():
        raise ParameterError(field, f"got {text!r}; allowed: {ALLOWED}")
    whole = text.strip()
    m = _RANGE.match(whole)
    if m:
        a, b = _finite(m.group(1), field, whole), _finite(m.group(2), field, whole)
        third, unit = m.group(3), _unit(m.group(4))
        try:
            if third.startswith("#"):
                count = int(third[1:].strip())
                values = range_values(a, b, num=count, key=field, max_values=max_values)
            else:
                step = _finite(third, field, whole)
                values = range_values(a, b, step=step, key=field, max_values=max_values)
                integer = re.fullmatch(r"[-+]?\d+", third) is not None
                # with a unit (the new syntax) an integer step that misses the stop may be a count without its
                # '#'; without one, A:B:STEP keeps the meaning campbell --speeds always gave it
                if unit is not None and a != b and (abs(step) > abs(b - a) or (integer and values[-1] != b)):
                    raise ParameterError(field, f"got {whole!r}: ambiguous, the step {third} does not reach "
                                                f"{m.group(2)} on the grid (it could be a count); allowed: "
                                                f"'{m.group(1)}:{m.group(2)}:#{third}{' ' + unit if unit else ''}' "
                                                f"for {third} values, or a step that divides the span")
        except ParameterError as exc:
            if exc.field == field:
                raise
            message = str(exc).split(": ", 1)[-1]
            raise ParameterError(field, f"in {whole!r}, {message}") from None
        if values.size > 1 and not (np.all(np.diff(values) > 0) or np.all(np.diff(values) < 0)):
            raise ParameterError(field, f"got {whole!r}: repeated values (the step is below the resolution of the "
                                        "numbers); allowed: a larger step")
        return Values(values, unit, whole)
    if ":" in whole:
        raise ParameterError(field, f"got {whole!r}; allowed: {ALLOWED}")
    items = whole.split(",")
    if len(items) > max_values:
        raise ParameterError(field, f"got {len(items)} values; allowed: at most {max_values}")
    magnitudes, units = [], []
    for item in items:
        mi = _ITEM.match(item)
        if not mi:
            raise ParameterError(field, f"got {whole!r}: {item.strip()!r} is not a number with an optional unit; "
                                        f"allowed: {ALLOWED}")
        magnitudes.append(_finite(mi.group(1), field, whole))
        units.append(_unit(mi.group(2)))
    named = {u for u in units if u is not None}
    if len(named) > 1:
        raise ParameterError(field, f"got {whole!r}: units {', '.join(sorted(named))}; allowed: one unit for "
                                    "every item (written once at the end, e.g. '1000,1500 rpm')")
    if named and units[-1] is None:
        raise ParameterError(field, f"got {whole!r}; allowed: the unit at the end (it applies to every item)")
    return Values(np.array(magnitudes, dtype=np.float64), named.pop() if named else None, whole)


def parse_table(spec: dict, key: str, *, max_values: int = MAX_VALUES) -> Values:
    """A study file's range table ``{start, stop, step|num}``: numbers (model units) or quantities with one
    unit (``{start = "500 rpm", stop = "2500 rpm", step = "50 rpm"}``) → :class:`Values`."""
    for name in spec:
        if name not in ("start", "stop", "num", "step"):
            raise ParameterError(f"{key}.{name}", "unknown key; allowed: start, stop, num, step")
    for need in ("start", "stop"):
        if need not in spec:
            raise ParameterError(f"{key}.{need}", "required in a range; allowed: {start, stop, num} or "
                                                  "{start, stop, step}")
    if ("num" in spec) == ("step" in spec):
        raise ParameterError(key, "a range needs exactly one of num or step; allowed: {start, stop, num} or "
                                  "{start, stop, step}")
    numbers, units = {}, set()
    for name in ("start", "stop", "step"):
        if name not in spec:
            continue
        value = spec[name]
        if isinstance(value, str):
            mi = _ITEM.match(value)
            if not mi:
                raise ParameterError(f"{key}.{name}", f"got {value!r}; allowed: a number, or a number and a unit "
                                                      "(e.g. '500 rpm')")
            numbers[name] = _finite(mi.group(1), f"{key}.{name}", value)
            units.add(_unit(mi.group(2)))
        elif isinstance(value, bool) or not isinstance(value, (int, float)) \
                or (isinstance(value, int) and abs(value) > 10**300) or not math.isfinite(value):
            raise ParameterError(f"{key}.{name}", f"got {_shown(value)}; allowed: a finite number, or a number "
                                                  "and a unit (e.g. '500 rpm')")
        else:
            numbers[name] = float(value)
            units.add(None)
    if len(units) > 1:
        shown = ", ".join(sorted("no unit" if u is None else u for u in units))
        raise ParameterError(key, f"got {shown}; allowed: one unit for start, stop and step "
                                  "(e.g. all in rpm)")
    values = range_values(numbers["start"], numbers["stop"], step=numbers.get("step"), num=spec.get("num"),
                          key=key, max_values=max_values)
    return Values(values, units.pop(), "")


def table_count(spec) -> int:
    """The number of values a study file's axis will have, without making them (0 when malformed)."""
    if isinstance(spec, list):
        return len(spec)
    try:
        if isinstance(spec, str):
            m = _RANGE.match(spec.strip())
            if not m:
                return len(spec.split(","))
            a, b, third = float(m.group(1)), float(m.group(2)), m.group(3)
            return int(third[1:]) if third.startswith("#") else range_count(a, b, float(third))
        if not isinstance(spec, dict):
            return 0
        if "num" in spec and isinstance(spec["num"], int):
            return int(spec["num"])

        def number(v):
            return float(_ITEM.match(v).group(1)) if isinstance(v, str) else float(v)

        start, stop, step = number(spec["start"]), number(spec["stop"]), number(spec["step"])
        return max(0, min(2 * MAX_VALUES, range_count(start, stop, step)))
    except (KeyError, TypeError, ValueError, ZeroDivisionError, OverflowError, AttributeError):
        return 0



_LEGACY_AXIS = re.compile(rf"^\s*([^:=\s]+)\s*:\s*({_NUM})\s*:\s*({_NUM})\s*:\s*(\d+)\s*$")


def parse_axis(text, names, option: str) -> tuple[str, Values]:
    """A basin axis: ``"NAME=RANGE"`` (``RANGE`` in the syntax above, e.g. ``"q1=0:200:#41 um"``), or the old
    ``"NAME:START:STOP:NUM"`` (``NUM`` a count, no unit) → ``(name, values)``.

    ``NAME:START:STOP:N UNIT`` (the old form with a unit) is refused as ambiguous (a count or a step?), naming
    both readings.
    """
    allowed = (f"NAME=START:STOP:STEP [UNIT], NAME=START:STOP:#N [UNIT] or NAME:START:STOP:NUM (NUM values), "
               f"NAME one of {', '.join(names)}")
    text = str(text).strip()
    legacy = _LEGACY_AXIS.match(text)
    if legacy:
        name = legacy.group(1)
        if name not in names:
            raise ParameterError(option, f"got state {name!r}; allowed: {', '.join(names)}")
        a, b, n = float(legacy.group(2)), float(legacy.group(3)), int(legacy.group(4))
        if not (math.isfinite(a) and math.isfinite(b)) or not 1 <= n <= MAX_VALUES:
            raise ParameterError(option, f"got {text!r}; allowed: {allowed} (finite, NUM >= 1)")
        return name, Values(np.linspace(a, b, n), None, text)
    if "=" not in text:
        head, _, rest = text.partition(":")
        if head.strip() in names and _RANGE.match(rest):
            a, b, third = rest.strip().split(":", 2)
            raise ParameterError(option, f"got {text!r}: ambiguous, the old form NAME:START:STOP:NUM takes a count "
                                         f"and no unit; allowed: '{head.strip()}={a}:{b}:#{third.strip()}' (a count) "
                                         f"or '{head.strip()}={a}:{b}:STEP UNIT' (a step)")
        raise ParameterError(option, f"got {text!r}; allowed: {allowed}")
    name, _, rest = (t.strip() for t in text.partition("="))
    if name not in names:
        raise ParameterError(option, f"got state {name!r}; allowed: {', '.join(names)}")
    return name, parse_values(rest, option)

def _shown(value) -> str:
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**15:
        return f"a {len(str(abs(value)))}-digit integer"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


__all__ = ["ALLOWED", "MAX_VALUES", "Values", "parse_axis", "parse_table", "parse_values", "range_count",
           "range_values", "table_count"]
