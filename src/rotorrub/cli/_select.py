"""``rotorrub plot`` options checked against the store, before drawing.

``--select NAME=VALUE`` fixes a swept parameter (not the x-axis) to one of its
*stored* values — an exact match, to a relative tolerance of 1e-9, never the
nearest value — or picks a multi-start index ``start=K`` (an integer in range).
A selection that leaves no successful run is refused before drawing (exit 1),
never an empty figure.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.parameters import ParameterError
from ..vocabulary import PointStatus

DPI_RANGE = (10, 2000)
REL_TOL = 1e-9
_SHOWN = 12  # stored values listed in a message


def check_dpi(dpi) -> int:
    """The ``--dpi`` value as an int in :data:`DPI_RANGE`, or a ParameterError."""
    lo, hi = DPI_RANGE
    try:
        value = int(str(dpi).strip())
    except ValueError:
        value = None
    if value is None or not lo <= value <= hi:
        raise ParameterError("dpi", f"got {dpi!r}; allowed: an integer from {lo} to {hi}")
    return value


def default_x(swept: list[str], x: str | None) -> str | None:
    """The x-axis the figure will use: ``x``, else ``speed`` when swept, else the first swept parameter."""
    if x is not None or not swept:
        return x
    return "speed" if "speed" in swept else swept[0]


def _listing(values) -> str:
    shown = [f"{v:g}" if isinstance(v, (float, np.floating)) else str(v) for v in values[:_SHOWN]]
    more = f", … ({len(values)} values)" if len(values) > _SHOWN else ""
    return ", ".join(shown) + more


def _match(name: str, text: str, stored: np.ndarray):
    """The stored coordinate value that ``text`` names exactly (relative tolerance 1e-9)."""
    if stored.dtype.kind not in "fi":
        values = [str(v) for v in stored.tolist()]
        if text not in values:
            raise ParameterError("select", f"{name}={text!r} is not a stored value; allowed: {_listing(values)}")
        return text
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise ParameterError("select", f"{name}={text!r} is not a finite number; allowed: {_listing(stored.tolist())}")
    scale = np.maximum(np.abs(stored), abs(value))
    hit = np.flatnonzero(np.abs(stored - value) <= REL_TOL * np.where(scale > 0, scale, 1.0))
    if hit.size == 0:
        raise ParameterError("select", f"{name}={text} is not a stored value (no nearest value is substituted); "
                                       f"allowed: {_listing(stored.tolist())}")
    return stored[hit[0]].item()


def _start(text: str, count: int) -> int:
    try:
        k = int(text.strip())
    except ValueError:
        k = -1
    if not 0 <= k < count:
        raise ParameterError("select", f"start={text!r}; allowed: an integer from 0 to {count - 1} "
                                       f"(the store has {count} starts per point)")
    return k


def resolve_select(ds, items: tuple[str, ...], swept: list[str], x: str | None) -> dict:
    """``--select`` items → ``{name: stored value}`` for :func:`rotorrub.plots.study.save_study_figure`."""
    out: dict = {}
    x_axis = default_x(swept, x)
    starts = int(ds.sizes["start"]) if "start" in ds.dims else 0
    names = swept + (["start"] if starts else [])
    for item in items:
        if "=" not in item:
            raise ParameterError("select", f"got {item!r}; allowed: NAME=VALUE with NAME one of {', '.join(names)}")
        name, text = (s.strip() for s in item.split("=", 1))
        if name not in names:
            raise ParameterError("select", f"got {name!r}; allowed: {', '.join(names) or 'none (nothing is swept)'}")
        if name == x_axis:
            raise ParameterError("select", f"{name!r} is the x-axis; allowed: one of the other swept parameters "
                                           f"({', '.join(n for n in names if n != x_axis) or 'none'})")
        if name in out:
            raise ParameterError("select", f"{name!r} given twice; allowed: each name once")
        out[name] = _start(text, starts) if name == "start" else _match(name, text, np.asarray(ds[name].values))
    return out


def successful_runs(ds, select: dict) -> int:
    """How many stored, successful runs the selection leaves (the figure draws only those)."""
    sub = ds
    for name, value in select.items():
        sub = sub.isel(start=value) if name == "start" else sub.sel({name: value})
    ok = (sub["status"] == int(PointStatus.OK)) & sub["done"]
    return int(ok.sum())


__all__ = ["DPI_RANGE", "check_dpi", "default_x", "resolve_select", "successful_runs"]
