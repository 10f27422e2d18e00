"""A continued branch as a result object: its points, its special points, how the run ended.

:class:`Branch` holds the points in branch order (:class:`BranchPoint`: the
parameter value, the rotating-frame state, r_min / r_max, the motion class,
whirl speed, fixed-frame frequencies, stability and exponents) and the special
points (:class:`SpecialPoint`: fold, Hopf, period doubling, Neimark–Sacker,
grazing, contact, friction band). ``to_dict()`` is the JSON of ``rotorrub
branch --json``; ``to_dataset()`` an xarray Dataset (points along ``point``,
special points along ``special``) with units and long names. It is data: the
plot layer draws it (:func:`rotorrub.plots.branch.plot`), the orbit branch born
at one of its Hopf points is :func:`rotorrub.continuation.orbits.continue_from_hopf`
(docs/architecture.md: a result does not import what computes or draws it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from ..model.parameters import RotorParameters
from ..vocabulary import Motion

KINDS = ("equilibrium", "periodic_orbit")
#: most points of a branch by default: the backward whirl of docs/continuation.md from Ω = 8 reaches Ω = 1 in about 400
DEFAULT_MAX_POINTS = 500
#: (appended, never reordered: stores keep the index) ``nonsmooth``: a stability change where the orbit meets the stator
SPECIAL_TYPES = ("fold", "hopf", "period_doubling", "neimark_sacker", "grazing", "contact", "friction_band", "nonsmooth")
#: smooth bifurcations of the multipliers; at a contact or grazing point their test functions jump instead
MULTIPLIER_EVENTS = ("hopf", "period_doubling", "neimark_sacker")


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


class Interval(NamedTuple):
    """A parameter interval ``low..high`` over which one solution keeps its motion class and its stability.

    Its ends are the located special points where the class or the stability
    changes (grazing, contact, fold, …), or the branch's first / last point.
    ``name`` says which solution it is ("full-annular backward whirl"), as the
    CLI summary and ``rotorrub info`` print it.
    """

    low: float
    high: float
    motion: Motion
    stable: bool
    name: str

    def to_dict(self) -> dict[str, Any]:
        """``{"from", "to", "motion", "stable", "solution"}``: the JSON of ``branch --json``."""
        return {"from": _num(self.low), "to": _num(self.high), "motion": self.motion.label, "stable": bool(self.stable),
                "solution": self.name}

    def text(self, digits: int = 5) -> str:
        """``"full-annular backward whirl 1.4453..8"``."""
        return f"{self.name} {self.low:.{digits}g}..{self.high:.{digits}g}"


def solution_name(motion: Motion, kind: str, backward: bool) -> str:
    """What a reader calls a solution of the motion class ``motion`` on a branch of ``kind``."""
    whirl = "synchronous whirl" if kind == "equilibrium" else ("backward whirl" if backward else "forward whirl")
    if motion is Motion.FULL_RUB_BACKWARD or motion is Motion.FULL_RUB_FORWARD:
        return f"full-annular {whirl}"
    if motion is Motion.BOUNCING:
        return f"bouncing {whirl}"
    if motion is Motion.NO_CONTACT:
        return f"{whirl} without contact"
    return whirl


@dataclass
class Branch:
    """The result of :func:`rotorrub.continuation.continue_branch`.

    ``status`` is ``"ok"`` (the branch ran to its end value or a bound),
    ``"stopped"`` (it reached ``max_points`` before its end value, or the
    corrector failed at the smallest step; the points so far are valid) or ``"failed"`` (no start point: Newton failed;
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

    def intervals(self) -> list[Interval]:
        """The branch cut where its motion class or its stability changes (:class:`Interval`, in branch order).

        A change between two consecutive points ends the interval at the special
        point located between them (grazing or contact for a change of class;
        nonsmooth, fold, Hopf, period doubling or Neimark–Sacker for one of
        stability); without one, at the middle of the two points (the change
        lies within that step). The intervals leave no gaps.
        """
        out: list[Interval] = []
        pts = self.points
        if not pts:
            return out
        start_i, start_v = 0, pts[0].value
        for i in range(1, len(pts) + 1):
            if i < len(pts) and (pts[i].motion, pts[i].stable) == (pts[i - 1].motion, pts[i - 1].stable):
                continue
            end_v, next_v = pts[i - 1].value, None
            if i < len(pts):
                edge = self._special_between(pts[i - 1], pts[i])
                # no located point: the change lies within one step; cut at its middle so that no gap is left
                end_v = next_v = edge if edge is not None else 0.5 * (pts[i - 1].value + pts[i].value)
            seg = pts[start_i:i]
            backward = float(np.median([p.whirl_speed for p in seg])) < 0.0
            values = [start_v, end_v, *(p.value for p in seg)]
            out.append(Interval(min(values), max(values), seg[0].motion, bool(seg[0].stable),
                                solution_name(seg[0].motion, self.kind, backward)))
            start_i, start_v = i, next_v
        return out

    def _special_between(self, a: BranchPoint, b: BranchPoint) -> float | None:
        """The value of the special point that separates points ``a`` and ``b`` (of the kind their change calls for)."""
        kinds = (("grazing", "contact") if a.motion is not b.motion else ()) + (
            ("nonsmooth", "fold", "hopf", "period_doubling", "neimark_sacker") if a.stable != b.stable else ())
        low, high = sorted((a.value, b.value))
        span = max(high - low, 1e-12)
        hits = [sp.value for sp in self.special if sp.type in kinds and low - 1e-9 * span <= sp.value <= high + 1e-9 * span]
        return hits[0] if hits else None

    def stable_intervals(self) -> list[Interval]:
        """The stable :meth:`intervals`: ``[Interval(low, high, motion, True, name), …]``, one per solution."""
        return [iv for iv in self.intervals() if iv.stable]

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
            "stable_intervals": [iv.to_dict() for iv in self.stable_intervals()],
            "intervals": [iv.to_dict() for iv in self.intervals()],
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
            coords={"point": ("point", np.arange(n, dtype=np.int64),
                              {"long_name": "index of the point along the branch, in continuation order"})},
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



def _pair_of(points, value: float, test):
    """The consecutive points ``(a, b)`` bracketing ``value`` for which ``test(a, b)`` holds, or ``None``."""
    for a, b in zip(points, points[1:]):
        low, high = sorted((a.value, b.value))
        tol = 1e-9 * max(high - low, 1e-12)
        if low - tol <= value <= high + tol and test(a, b):
            return a, b
    return None


def _largest_multiplier(p: BranchPoint) -> float:
    return float(max(abs(m) for m in p.multipliers)) if p.multipliers else math.nan


def name_special_points(branch: Branch, clearance: float) -> list[SpecialPoint]:
    """The special points of an orbit branch named in the code's terms (docs/continuation.md §4.4).

    ``contact`` (r_max reaches the clearance) says whether it is the contact
    onset or the lift-off, ``grazing`` (r_min reaches it) whether bouncing
    becomes full annular rub or the reverse, both in the branch's direction.
    A stability change between two points that bracket a contact or grazing
    point is the multipliers' jump there (the flow's monodromy matrix is only
    piecewise smooth where the orbit meets the stator): a ``nonsmooth`` point
    at that place, and a Hopf, period-doubling or Neimark–Sacker event located
    between the same two points is that jump and is dropped.
    """
    pts = branch.points
    out: list[SpecialPoint] = []
    dropped: set[int] = set()
    added: dict[int, SpecialPoint] = {}
    used: set[tuple[float, float]] = set()
    for k, sp in enumerate(branch.special):
        if sp.type == "contact":
            ab = _pair_of(pts, sp.value, lambda a, b: (a.r_max > clearance) != (b.r_max > clearance))
            if ab is not None:
                what = ("contact onset: r_max reaches the clearance, the orbit starts to touch the stator"
                        if ab[1].r_max > clearance else "lift-off: r_max falls to the clearance, the orbit leaves the stator")
                branch.special[k] = sp = SpecialPoint(sp.type, sp.value, sp.r_max, sp.r_min, sp.state, sp.period, what)
        elif sp.type == "grazing":
            ab = _pair_of(pts, sp.value, lambda a, b: (a.r_min > clearance) != (b.r_min > clearance))
            if ab is not None:
                what = ("grazing: r_min reaches the clearance, bouncing becomes full annular rub" if ab[1].r_min > clearance
                        else "grazing: r_min falls to the clearance, full annular rub becomes bouncing")
                if (ab[0].r_max > clearance) != (ab[1].r_max > clearance):  # a circle: r_min and r_max together
                    what = "grazing at the contact of a circular orbit: no contact and full annular rub meet"
                branch.special[k] = sp = SpecialPoint(sp.type, sp.value, sp.r_max, sp.r_min, sp.state, sp.period, what)
        else:
            continue
        ab = _pair_of(pts, sp.value, lambda a, b: a.stable != b.stable)
        if ab is None or (ab[0].value, ab[1].value) in used:  # one nonsmooth point per change (contact = grazing on a circle)
            continue
        a, b = ab
        used.add((a.value, b.value))
        low, high = sorted((a.value, b.value))
        for j, other in enumerate(branch.special):
            if other.type in MULTIPLIER_EVENTS and low <= other.value <= high:
                dropped.add(j)
        ma, mb = _largest_multiplier(a), _largest_multiplier(b)
        added[k] = SpecialPoint(
            "nonsmooth", sp.value, sp.r_max, sp.r_min, sp.state, sp.period,
            f"grazing-type {'loss' if a.stable else 'gain'} of stability at the {sp.type} point: the largest Floquet "
            f"multiplier jumps from |rho| = {ma:.4g} at {a.value:.6g} to {mb:.4g} at {b.value:.6g} across the unit "
            "circle where the orbit meets the stator (a non-smooth point, not Neimark-Sacker)")
    for k, sp in enumerate(branch.special):
        if k not in dropped:
            out.append(sp)
        if k in added:
            out.append(added[k])
    return out


def branch_from_dataset(ds) -> Branch:
    """The :class:`Branch` of :meth:`Branch.to_dataset` (eigenvalues and multipliers are not stored)."""
    n_point = int(ds.attrs.get("n_point", ds.sizes.get("point", 0)))
    n_special = int(ds.attrs.get("n_special", ds.sizes.get("special", 0)))
    name = ds.attrs["parameter"]
    params = RotorParameters(**{k[len("param_"):]: _attr(v) for k, v in ds.attrs.items() if k.startswith("param_")})
    motions = list(Motion)
    points = []
    for i in range(n_point):
        period = float(ds["period"].values[i])
        freqs = np.asarray(ds["frequencies"].values[i], dtype=float)
        points.append(BranchPoint(
            value=float(ds[name].values[i]), state=tuple(float(v) for v in ds["state"].values[i]),
            r_min=float(ds["r_min"].values[i]), r_max=float(ds["r_max"].values[i]), stable=bool(ds["stable"].values[i]),
            exponents=tuple(float(v) for v in ds["exponents"].values[i]),
            period=None if math.isnan(period) else period, motion=motions[int(ds["motion"].values[i])],
            whirl_speed=float(ds["whirl_speed"].values[i]), frequencies=tuple(float(v) for v in freqs[np.isfinite(freqs)]),
        ))
    special = []
    for i in range(n_special):
        special.append(SpecialPoint(type=SPECIAL_TYPES[int(ds["special_type"].values[i])],
                                    value=float(ds["special_value"].values[i]), r_max=float(ds["special_r_max"].values[i]),
                                    r_min=float(ds["special_r_min"].values[i]) if "special_r_min" in ds else math.nan,
                                    state=(math.nan,) * 4))
    return Branch(parameter=name, kind=ds.attrs["kind"], params=params, points=points, special=special,
                  status=ds.attrs["status"], reason=ds.attrs["reason"])


def _attr(v):
    if isinstance(v, (np.generic,)):
        return v.item()
    return v


def _attr(v):
    if isinstance(v, (np.generic,)):
        return v.item()
    return v


def _num(v):
    v = float(v)
    return v if math.isfinite(v) else None


__all__ = ["DEFAULT_MAX_POINTS", "Branch", "BranchPoint", "Interval", "SpecialPoint", "branch_from_dataset", "KINDS", "MULTIPLIER_EVENTS", "SPECIAL_TYPES",
           "name_special_points", "solution_name"]
