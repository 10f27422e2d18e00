"""The study file's checks of single values: each a one-line :class:`~rotorrub.model.parameters.ParameterError`
naming the dotted key (``grid.speed.num``) and what is allowed (docs/study-format.md).

Validation only; the grid's values are made in :mod:`rotorrub.study.grid`, the option tables read in
:mod:`rotorrub.study.options`, the study assembled in :mod:`rotorrub.study.spec`.
"""

from __future__ import annotations

import math
from typing import Any

from ..model.parameters import ParameterError

MAX_POINTS = 10_000_000

#: allowed ranges (inclusive) of the study's counts, checked before anything is made from them: each keeps
#: one run, one point or the whole grid within what a machine can hold (the store and memory estimate of
#: :mod:`rotorrub.study.resources` then checks the combination against this machine)
LIMITS: dict[str, tuple[int, int]] = {
    "grid.points": (1, MAX_POINTS),
    "settings.periods": (1, 10**8),
    "settings.keep": (1, 10**7),
    "settings.samples_per_period": (1, 10**6),
    "settings.max_steps": (1, 10**12),
    "initial.starts": (1, 10_000),
    "analysis.peaks": (0, 1000),
    "analysis.bins": (1, 200_001),
    "execution.batch": (1, 100_000),
    "study.seed": (0, 2**63 - 1),
}
#: largest magnitude of an initial state component or a multi-start radius (scaled by the clearance, docs/model.md §2)
MAX_STATE = 1e6


def _error(key: str, message: str) -> ParameterError:
    return ParameterError(key, message)


def _reraise(prefix: str, exc: ParameterError) -> ParameterError:
    """A ParameterError of a nested field, renamed to its dotted study key."""
    message = str(exc)
    head = f"{exc.field}: "
    if message.startswith(head):
        message = message[len(head):]
    return ParameterError(f"{prefix}.{exc.field}", message)


def _check_keys(table: dict, allowed: tuple[str, ...], prefix: str) -> None:
    for key in table:
        if key not in allowed:
            where = f"{prefix}.{key}" if prefix else key
            raise _error(where, f"unknown key; allowed: {', '.join(allowed)}")


def _bool(value: Any, key: str) -> bool:
    if not isinstance(value, bool):
        raise _error(key, f"got {value!r}; allowed: true or false")
    return value


def _shown(value: Any) -> str:
    """``repr`` of a value, shortened (a 400-digit integer is not echoed in full)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**15:
        return f"a {len(str(abs(value)))}-digit integer"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _bounded(value: Any, key: str) -> Any:
    """Refuse a number outside ``LIMITS[key]`` before any conversion (no overflow, no allocation)."""
    low, high = LIMITS[key]
    number = isinstance(value, int) or (isinstance(value, float) and math.isfinite(value))
    if number and not isinstance(value, bool) and not low <= value <= high:
        raise _error(key, f"got {_shown(value)}; allowed: an integer from {low} to {high}")
    return value


def _no_huge_integers(table: dict, prefix: str) -> None:
    """An integer beyond any float (``10**400``) is refused here, before a conversion could overflow."""
    for key, value in table.items():
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 10**300:
            raise _error(f"{prefix}.{key}", f"got {_shown(value)}; allowed: a finite number within the field's range")


def _int(value: Any, key: str, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise _error(key, f"got {_shown(value)}; allowed: an integer >= {low}"
                     + (f" and <= {LIMITS[key][1]}" if key in LIMITS else ""))
    if key in LIMITS:
        _bounded(value, key)
    return int(value)


def _float(value: Any, key: str, low: float | None = None, low_open: bool = False, high: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or (isinstance(value, int) and abs(value) > 10**300) or not math.isfinite(value):
        raise _error(key, f"got {_shown(value)}; allowed: a finite number")
    v = float(value)
    if high is not None and v > high:
        raise _error(key, f"got {_shown(value)}; allowed: a number <= {high:g}")
    if low is not None and (v <= low if low_open else v < low):
        raise _error(key, f"got {value!r}; allowed: a number {'>' if low_open else '>='} {low:g}")
    return v


def _str(value: Any, key: str) -> str:
    if not isinstance(value, str):
        raise _error(key, f"got {value!r}; allowed: a string")
    return value
