"""The disturbance set of attractor shares and the parameter values they are taken at (docs/shares.md).

A :class:`Disturbance` is a box or a ball in chosen state coordinates, drawn
from with a seeded PCG64 generator (the same draws on every platform and at
every value); :func:`parse_along` reads ``NAME=START:STOP:STEP``. Validated
here, once, with errors naming the option (``disturbance``, ``along``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.parameters import MAX_STATE, MODEL_FIELDS, ParameterError

#: the state coordinates a disturbance set may span (the state (φx, φy, φx', φy') of docs/model.md §2)
COORDINATES = ("phi_x", "phi_y", "dphi_x", "dphi_y")
MAX_DRAWS = 1_000_000
MAX_VALUES = 10_000
DEFAULT_DISTURBANCE = "box:phi_x=-2:2,phi_y=-2:2"


# ---------------------------------------------------------------- the disturbance set


@dataclass(frozen=True)
class Disturbance:
    """A set of initial states: a box ``low ≤ x ≤ high`` or a ball ``|x − centre| ≤ radius`` in ``coords``.

    States off ``coords`` are 0. ``box``: each coordinate uniform on
    ``[low_i, high_i]``; ``ball``: uniform in the ``d``-ball of ``radius`` about
    the origin of the named coordinates (direction ``g/|g|`` with ``g``
    standard normal, radius ``R·u^{1/d}``). Text form (:meth:`parse`):
    ``box:phi_x=-2:2,phi_y=-2:2`` or ``ball:2:phi_x,phi_y``.
    """

    kind: str
    coords: tuple
    low: tuple = ()
    high: tuple = ()
    radius: float = 0.0
    names: tuple = COORDINATES  # the state names (a model's ``state_names``)

    def __post_init__(self):
        if self.kind not in ("box", "ball"):
            raise ParameterError("disturbance", f"got kind {self.kind!r}; allowed: box, ball")
        if not self.coords or len(set(self.coords)) != len(self.coords):
            raise ParameterError("disturbance", f"got coordinates {self.coords!r}; allowed: distinct names of "
                                                f"{', '.join(self.names)}")
        for c in self.coords:
            if c not in self.names:
                raise ParameterError("disturbance", f"got coordinate {c!r}; allowed: {', '.join(self.names)}")
        numbers = (*self.low, *self.high) if self.kind == "box" else (self.radius,)
        for v in numbers:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or abs(v) > MAX_STATE:
                raise ParameterError("disturbance", f"got {v!r}; allowed: finite numbers with |value| <= "
                                                    f"{MAX_STATE:g}")
        if self.kind == "box":
            if len(self.low) != len(self.coords) or len(self.high) != len(self.coords):
                raise ParameterError("disturbance", "a box needs one LOW:HIGH per coordinate")
            for c, lo, hi in zip(self.coords, self.low, self.high):
                if lo > hi:
                    raise ParameterError("disturbance", f"{c}={lo:g}:{hi:g}; allowed: LOW <= HIGH")
        elif self.radius <= 0.0:
            raise ParameterError("disturbance", f"got radius {self.radius!r}; allowed: a finite number > 0")

    @classmethod
    def parse(cls, text: str, names: tuple = COORDINATES) -> "Disturbance":
        """``box:NAME=LOW:HIGH,...`` (``NAME=VALUE`` fixes one) or ``ball:RADIUS:NAME,NAME,...``."""
        names = tuple(names)
        allowed = (f"box:NAME=LOW:HIGH,... or ball:RADIUS:NAME,... with NAME one of {', '.join(names)}, "
                   f"e.g. box:{names[0]}=-2:2,{names[1]}=-2:2 or ball:2:{names[0]},{names[1]}")
        kind, _, rest = str(text).strip().partition(":")
        try:
            if kind == "box":
                coords, low, high = [], [], []
                for item in rest.split(","):
                    name, sep, span = item.partition("=")
                    if not sep:
                        raise ValueError
                    lo, _, hi = span.partition(":")
                    coords.append(name.strip())
                    low.append(float(lo))
                    high.append(float(hi) if hi.strip() else float(lo))
                return cls("box", tuple(coords), tuple(low), tuple(high), names=names)
            if kind == "ball":
                radius, sep, coord_list = rest.partition(":")
                if not sep:
                    raise ValueError
                return cls("ball", tuple(c.strip() for c in coord_list.split(",")), radius=float(radius), names=names)
        except ParameterError:
            raise
        except ValueError:
            raise ParameterError("disturbance", f"got {text!r}; allowed: {allowed}") from None
        raise ParameterError("disturbance", f"got {text!r}; allowed: {allowed}")

    def text(self) -> str:
        """The text form (:meth:`parse` reads it back)."""
        if self.kind == "box":
            return "box:" + ",".join(f"{c}={lo:g}:{hi:g}" for c, lo, hi in zip(self.coords, self.low, self.high))
        return f"ball:{self.radius:g}:" + ",".join(self.coords)

    def draw(self, n: int, seed: int, base=None) -> np.ndarray:
        """``n`` initial states ``(n, len(names))`` from ``numpy.random.default_rng(seed)`` (PCG64: the same bits
        everywhere); the states off ``coords`` are ``base`` (default 0)."""
        rng = np.random.default_rng(seed)
        d = len(self.coords)
        out = np.zeros((n, len(self.names)))
        if base is not None:
            out[:] = np.asarray(base, dtype=float)
        idx = [self.names.index(c) for c in self.coords]
        if self.kind == "box":
            lo, hi = np.array(self.low), np.array(self.high)
            out[:, idx] = lo + (hi - lo) * rng.random((n, d))
        else:
            g = rng.standard_normal((n, d))
            norm = np.linalg.norm(g, axis=1, keepdims=True)
            norm[norm == 0.0] = 1.0
            out[:, idx] = self.radius * (g / norm) * rng.random((n, 1)) ** (1.0 / d)
        return out


def parse_along(text: str, parameters=None) -> tuple[str, np.ndarray]:
    """``NAME=START:STOP:STEP`` (STOP included when it lies on the grid) or ``NAME=V1,V2,...`` → ``(name, values)``.

    ``parameters``: the names allowed (default: the built-in rotor's fields; never ``speed_rate``).
    """
    allowed_names = [f for f in (MODEL_FIELDS if parameters is None else parameters) if f != "speed_rate"]
    names = ", ".join(allowed_names)
    allowed = f"NAME=START:STOP:STEP or NAME=V1,V2,... with NAME one of {names}, e.g. speed=2:8:0.5"
    name, sep, spec = str(text).partition("=")
    name = name.strip()
    if not sep or name not in allowed_names:
        raise ParameterError("along", f"got {text!r}; allowed: {allowed}")
    try:
        if ":" in spec:
            start, stop, step = (float(p) for p in spec.split(":"))
            if not all(math.isfinite(v) for v in (start, stop, step)) or step == 0.0 or (stop - start) * step < 0:
                raise ValueError
            count = int(math.floor((stop - start) / step + 1e-9)) + 1
            if count > MAX_VALUES:
                raise ParameterError("along", f"got {count} values; allowed: at most {MAX_VALUES}")
            values = start + step * np.arange(count)
        else:
            values = np.array([float(p) for p in spec.split(",")])
            if not np.all(np.isfinite(values)) or values.size > MAX_VALUES:
                raise ValueError
    except ValueError:
        raise ParameterError("along", f"got {text!r}; allowed: {allowed} (finite numbers, STEP towards STOP)") from None
    return name, values


__all__ = ["COORDINATES", "DEFAULT_DISTURBANCE", "MAX_DRAWS", "MAX_VALUES", "Disturbance", "parse_along"]
