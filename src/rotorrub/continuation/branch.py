"""A continued branch as a result object: its points, its special points, how the run ended.

:class:`Branch` holds the points in branch order (:class:`BranchPoint`: the
parameter value, the rotating-frame state, r_min / r_max, the motion class,
whirl speed, fixed-frame frequencies, stability and exponents) and the special
points (:class:`SpecialPoint`: fold, Hopf, period doubling, Neimark–Sacker,
grazing, contact, friction band). ``to_dict()`` is the JSON of ``rotorrub
branch --json``; ``to_dataset()`` an xarray Dataset (points along ``point``,
special points along ``special``) with units and long names; ``plot()`` draws
it (:func:`rotorrub.plots.branch.plot_branch`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model.parameters import RotorParameters
from ..vocabulary import Motion

KINDS = ("equilibrium", "periodic_orbit")
SPECIAL_TYPES = ("fold", "hopf", "period_doubling", "neimark_sacker", "grazing", "contact", "friction_band")


@dataclass(frozen=True)
class BranchPoint:
    """One solution on a branch (docs/continuation.md §5).

    ``state`` is the rotating-frame state ``(qx, qy, qx', qy')`` (for an orbit:
    its point on the phase condition); ``exponents`` are four numbers, largest
    first: the real parts of the eigenvalues (equilibrium) or the Floquet
    exponents ``ln|ρ|/T`` (orbit, one of them the trivial ≈ 0); ``period`` is the
    rotating-frame period (``None`` for an equilibrium); ``frequencies`` the
    whirl frequencies of the response in the fixed frame (``> 0`` forward),
    strongest first; ``multipliers`` the Floquet multipliers (orbits).
    """

    value: float
    state: tuple[float, float, float, float]
    r_min: float
    r_max: float
    stable: bool
    exponents: tuple[float, float, float, float]
    period: float | None
    motion: Motion
    whirl_speed: float
    frequencies: tuple[float, ...]
    eigenvalues: tuple[complex, ...] = ()
    multipliers: tuple[complex, ...] = ()
    mode: int = 0


@dataclass(frozen=True)
class SpecialPoint:
    """A located event: its ``type`` (one of :data:`SPECIAL_TYPES`), where it is and what it is."""

    type: str
    value: float
    r_max: float
    r_min: float
    state: tuple[float, float, float, float]
    period: float | None = None
    detail: str = ""


@dataclass
class Branch:
    """The result of :func:`rotorrub.continuation.continue_branch`.

    ``status`` is ``"ok"`` (the branch ran to its end value, a bound or
    ``max_points``), ``"stopped"`` (the corrector failed at the smallest step;
    the points so far are valid) or ``"failed"`` (no start point: Newton failed;
    ``points`` is empty); ``reason`` says which.
    """

    parameter: str
    kind: str
    params: RotorParameters
    points: list[BranchPoint] = field(default_factory=list)
    special: list[SpecialPoint] = field(default_factory=list)
    status: str = "ok"
    reason: str = ""
    newton: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status != "failed"

    @property
    def values(self) -> np.ndarray:
        return np.array([p.value for p in self.points])

    @property
    def r_max(self) -> np.ndarray:
        return np.array([p.r_max for p in self.points])

    @property
    def r_min(self) -> np.ndarray:
        return np.array([p.r_min for p in self.points])

    @property
    def stable(self) -> np.ndarray:
        return np.array([p.stable for p in self.points], dtype=bool)

    def special_of(self, kind: str) -> list[SpecialPoint]:
        return [s for s in self.special if s.type == kind]

    def stable_intervals(self) -> list[tuple[float, float]]:
        """The parameter intervals ``(low, high)`` over which consecutive points are stable."""
        out, start = [], None
        for i, p in enumerate(self.points):
            if p.stable and start is None:
                start = i
            if (not p.stable or i == len(self.points) - 1) and start is not None:
                end = i if p.stable else i - 1
                v = [self.points[start].value, self.points[end].value]
                out.append((min(v), max(v)))
                start = None
        return out

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``rotorrub branch --json`` (the shape of issue 10, plus ``status`` and ``reason``)."""
        name = self.parameter
        return {
            "parameter": name,
            "kind": self.kind,
            "status": self.status,
            "reason": self.reason,
            "points": [
                {
                    name: p.value,
                    "r_min": _num(p.r_min),
                    "r_max": _num(p.r_max),
                    "stable": bool(p.stable),
                    "exponents": [_num(v) for v in p.exponents],
                    "period": None if p.period is None else _num(p.period),
                    "motion": p.motion.label,
                }
                for p in self.points
            ],
            "special": [{"type": s.type, name: s.value, "r_max": _num(s.r_max)} for s in self.special],
        }

    def to_dataset(self):
        """The branch as an :class:`xarray.Dataset` (points along ``point``, special points along ``special``)."""
        import xarray as xr

        from ..model.parameters import MODEL_FIELDS

        spec = MODEL_FIELDS[self.parameter]
        n = len(self.points)
        nf = max([len(p.frequencies) for p in self.points] + [1])
        freqs = np.full((n, nf), np.nan)
        for i, p in enumerate(self.points):
            freqs[i, : len(p.frequencies)] = p.frequencies
        period = np.array([np.nan if p.period is None else p.period for p in self.points])
        ds = xr.Dataset(
            {
                self.parameter: ("point", self.values, {"long_name": spec.long_name, "symbol": spec.symbol, "units": spec.units}),
                "r_min": ("point", self.r_min, {"long_name": "smallest radius r over the solution", "units": "1"}),
                "r_max": ("point", self.r_max, {"long_name": "largest radius r over the solution", "units": "1"}),
                "stable": ("point", self.stable, {"long_name": "asymptotically stable"}),
                "exponents": (("point", "exponent"), np.array([p.exponents for p in self.points]).reshape(n, 4),
                              {"long_name": "eigenvalue real parts or Floquet exponents, largest first", "units": "1/tau"}),
                "period": ("point", period, {"long_name": "rotating-frame period (NaN: equilibrium)", "units": "tau"}),
                "motion": ("point", np.array([int(p.motion) for p in self.points], dtype=np.int8),
                           {"long_name": "motion class", "flag_values": list(range(len(Motion))),
                            "flag_meanings": " ".join(Motion.labels())}),
                "whirl_speed": ("point", np.array([p.whirl_speed for p in self.points]),
                                {"long_name": "mean angular speed of the disc centre (fixed frame, > 0 forward)", "units": "1/tau"}),
                "frequencies": (("point", "harmonic"), freqs,
                                {"long_name": "whirl frequencies in the fixed frame, strongest first", "units": "1/tau"}),
                "state": (("point", "component"), np.array([p.state for p in self.points]).reshape(n, 4),
                          {"long_name": "state on the branch: rotating frame (qx, qy, qx', qy') for the rotating-frame "
                                        "kinds, fixed frame (phi_x, phi_y, phi_x', phi_y') at theta = 0 for the "
                                        "stroboscopic map", "units": "1"}),
                "special_type": ("special", np.array([SPECIAL_TYPES.index(s.type) for s in self.special], dtype=np.int8),
                                 {"long_name": "type of the special point", "flag_values": list(range(len(SPECIAL_TYPES))),
                                  "flag_meanings": " ".join(SPECIAL_TYPES)}),
                "special_value": ("special", np.array([s.value for s in self.special], dtype=float),
                                  {"long_name": f"{self.parameter} at the special point"}),
                "special_r_max": ("special", np.array([s.r_max for s in self.special], dtype=float)),
            },
            attrs={
                "kind": self.kind,
                "parameter": self.parameter,
                "status": self.status,
                "reason": self.reason,
                "frame": "fixed (stroboscopic map)" if self.params.g != 0.0 else "rotating",
                **{f"param_{k}": v for k, v in self.params.to_dict().items()},
            },
        )
        return ds

    def continue_from(self, special: SpecialPoint, to: float | None = None, max_points: int = 200) -> "Branch":
        """The branch born at one of this branch's special points (a Hopf point: its periodic orbits)."""
        from .orbits import continue_from_hopf

        return continue_from_hopf(self, special, to=to, max_points=max_points)

    def plot(self, ax=None, y: str = "r_max", label: str | None = None, **kwargs):
        """Draw the branch (stable solid, unstable dashed, special points marked); see :func:`rotorrub.plots.branch.plot_branch`."""
        from ..plots.branch import plot_branch

        return plot_branch(self, ax=ax, y=y, label=label, **kwargs)


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


__all__ = ["Branch", "BranchPoint", "SpecialPoint", "KINDS", "SPECIAL_TYPES"]
