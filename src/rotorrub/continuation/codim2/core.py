"""What the codim-2 continuations share: two parameters, the curve result, the driver (docs/maps.md §1).

A special point of a one-parameter branch (a fold, ``contact``, ``grazing``,
Hopf …) is a solution of a *defining system* ``G(y, λ1; λ2) = 0`` whose
unknowns ``y`` hold the state (and what the kind of point needs: a null
vector, an eigenpair, a period and a tangency time), the first parameter
``λ1`` is an unknown too, and the second parameter ``λ2`` is the one
:func:`rotorrub.continuation.palc.continue_problem` steps. The curve is traced
by the project's pseudo-arclength continuation, so it passes folds of the
curve in ``λ2``; test functions along it locate codim-2 points by bisection on
the arclength (:data:`CODIM2_TYPES`), and a curve that reaches the boundary of
its region (``r = 1`` for an equilibrium of one side) ends there with an
``end_at_boundary`` point.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from ...model.parameters import MODEL_FIELDS, ParameterError, RotorParameters
from ..palc import ContinuationProblem, ContinuationRun, ContinuationSettings, continue_problem
from ..problem import ParameterLens, parameter_bounds, parameter_index

CURVE_KINDS = ("fold", "hopf", "contact", "grazing")
#: the codim-2 points the curves locate (docs/maps.md §3)
CODIM2_TYPES = ("cusp", "bogdanov_takens", "fold_hopf", "hopf_hopf", "boundary_fold", "boundary_hopf",
                "grazing_fold", "grazing_period_doubling", "grazing_neimark_sacker", "end_at_boundary")
LEFT = "the curve left the range of the first parameter,"
#: a region code that no point of a curve has: the curve left its smooth piece
OUTSIDE = -99
CURVE_SETTINGS = ContinuationSettings(ds=0.01, ds_min=1e-8, ds_max=0.2, max_points=400, tol=1e-11, max_iter=12,
                                      easy_iterations=4,
                                      locate_tol=1e-10, max_locate=80)


class PairLens:
    """The packed record of ``params`` with two entries set: ``first = λ1`` (an unknown) and ``second = λ2``."""

    def __init__(self, params: RotorParameters, first: str, second: str, box=None):
        if first == second:
            raise ParameterError("and", f"got {second!r} twice; allowed: a parameter other than {first!r}")
        self.one = ParameterLens(params, first)  # validates params (rotating frame, no contact damping) and the name
        parameter_index(second)
        self.params = params
        self.first, self.second = first, second
        self.i1, self.i2 = parameter_index(first), parameter_index(second)
        self.base = params.pack()
        self.bounds1 = parameter_bounds(first)
        if box is not None:  # a box for the first parameter (a map's axis): the curve stops when it leaves it
            self.bounds1 = (max(self.bounds1[0], float(box[0])), min(self.bounds1[1], float(box[1])))
        self.bounds2 = parameter_bounds(second)

    def record(self, lam1: float, lam2: float) -> np.ndarray:
        p = self.base.copy()
        p[self.i1] = lam1
        p[self.i2] = lam2
        return p

    @property
    def value2(self) -> float:
        return float(self.base[self.i2])


@dataclass(frozen=True)
class CurvePoint:
    """One point of a codim-2 curve: both parameter values, the state, and what the kind carries
    (``detail``: eigenvalues or multipliers, the period, the frequency of a Hopf point)."""

    first: float
    second: float
    state: tuple[float, ...]
    r: float
    stable: bool | None = None
    detail: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Codim2Point:
    """A located codim-2 point on a curve (one of :data:`CODIM2_TYPES`)."""

    type: str
    first: float
    second: float
    state: tuple[float, ...]
    detail: str = ""


@dataclass
class Curve:
    """A continued special point in two parameters (docs/maps.md): its points in curve order, the codim-2 points
    on it, how the run ended (``status`` ``ok`` | ``stopped`` | ``failed`` and ``reason``)."""

    kind: str
    solution: str
    first: str
    second: str
    params: RotorParameters
    points: list[CurvePoint] = field(default_factory=list)
    special: list[Codim2Point] = field(default_factory=list)
    status: str = "ok"
    reason: str = ""

    @property
    def ok(self) -> bool:
        return self.status != "failed"

    def values(self, name: str) -> np.ndarray:
        """The values of parameter ``name`` (``first`` or ``second``) along the curve."""
        attr = "first" if name == self.first else "second" if name == self.second else None
        if attr is None:
            raise ParameterError("name", f"got {name!r}; allowed: {self.first}, {self.second}")
        return np.array([getattr(p, attr) for p in self.points])

    def joined(self, other: "Curve") -> "Curve":
        """This curve reversed, then ``other`` (the two halves from one start, continued in opposite directions)."""
        out = Curve(self.kind, self.solution, self.first, self.second, self.params,
                    list(reversed(self.points)) + other.points[1:], list(reversed(self.special)) + other.special,
                    self.status if self.status != "ok" else other.status,
                    "; ".join(r for r in (self.reason, other.reason) if r))
        return out

    def to_dict(self) -> dict[str, Any]:
        """The curve as JSON (``rotorrub map --json``)."""
        return {
            "kind": self.kind, "solution": self.solution, "first": self.first, "second": self.second,
            "status": self.status, "reason": self.reason,
            "points": [{self.first: p.first, self.second: p.second, "r": p.r, "stable": p.stable} for p in self.points],
            "special": [{"type": s.type, self.first: s.first, self.second: s.second, "detail": s.detail}
                        for s in self.special],
        }

    def to_dataset(self):
        """The curve as an :class:`xarray.Dataset` (points along ``point``, codim-2 points along ``special``)."""
        import xarray as xr

        def meta(name):
            spec = MODEL_FIELDS[name]
            return {"long_name": spec.long_name, "symbol": spec.symbol, "units": spec.units}

        return xr.Dataset(
            {
                self.first: ("point", self.values(self.first), meta(self.first)),
                self.second: ("point", self.values(self.second), meta(self.second)),
                "r": ("point", np.array([p.r for p in self.points]), {"long_name": "radius at the special point"}),
                "special_type": ("special", np.array([s.type for s in self.special], dtype=object)),
                f"special_{self.first}": ("special", np.array([s.first for s in self.special], dtype=float)),
                f"special_{self.second}": ("special", np.array([s.second for s in self.special], dtype=float)),
            },
            attrs={"kind": self.kind, "solution": self.solution, "status": self.status, "reason": self.reason,
                   **{f"param_{k}": v for k, v in self.params.to_dict().items()}},
        )


def fd_jacobian(residual: Callable, y: np.ndarray, lam: float, rel: float = 1e-7) -> tuple[np.ndarray, np.ndarray]:
    """``(∂G/∂y, ∂G/∂λ)`` of an algebraic defining system by central differences (cheap residuals only)."""
    g0 = residual(y, lam)
    jac = np.empty((len(g0), len(y)))
    for k in range(len(y)):
        h = rel * (1.0 + abs(y[k]))
        yp, ym = y.copy(), y.copy()
        yp[k] += h
        ym[k] -= h
        jac[:, k] = (residual(yp, lam) - residual(ym, lam)) / (2.0 * h)
    h = rel * (1.0 + abs(lam))
    dl = (residual(y, lam + h) - residual(y, lam - h)) / (2.0 * h)
    return jac, dl


@dataclass
class DefiningSystem:
    """A codim-2 problem as data: ``residual(y, λ2)``, ``jacobian(y, λ2) -> (G_y, G_λ2)``, where ``λ1 = y[i_first]``,
    ``describe(y, λ2) -> info`` (with ``region``), ``tests(info) -> {type: value}`` for :data:`CODIM2_TYPES`,
    ``confirm(type, info)``, ``point(y, λ2, info) -> CurvePoint``, ``on_accept(y, λ2)`` (moving normalisations)
    and ``region_of(y, λ2)`` (``OUTSIDE`` once the curve leaves its smooth piece; ``None``: no boundary)."""

    residual: Callable
    jacobian: Callable
    i_first: int
    describe: Callable
    tests: Callable
    point: Callable
    confirm: Callable = lambda name, info: True
    on_accept: Callable | None = None
    region_of: Callable | None = None
    switching: Callable | None = None
    details: dict[str, str] = field(default_factory=dict)
    step_tol: float = 1e-9


def trace(system: DefiningSystem, lens: PairLens, y0, direction: int, to: float | None,
          settings: ContinuationSettings, max_points: int) -> ContinuationRun:
    """Trace the curve through the corrected solution ``y0`` at ``λ2 = lens.value2`` with the project's PALC."""
    lo1, hi1 = lens.bounds1

    def describe(y, lam, mode):
        info = system.describe(y, lam)
        info["inside_first"] = lo1 <= y[system.i_first] <= hi1
        info["mode"] = mode
        return info

    def valid(info):
        if info["mode"] == OUTSIDE:
            return False, "the curve left its region"
        if not info["inside_first"]:
            return False, f"{LEFT} {lo1:g}..{hi1:g}"
        return True, ""

    problem = ContinuationProblem(
        residual=lambda y, lam, mode: system.residual(y, lam),
        jacobian=lambda y, lam, mode: system.jacobian(y, lam),
        parameter=lens.second, bounds=lens.bounds2, describe=describe,
        tests=lambda info, tangent: system.tests(info), confirm=system.confirm,
        on_accept=system.on_accept, valid=valid,
        region=None if system.region_of is None else (lambda y, lam: system.region_of(y, lam)),
        switching=None if system.switching is None else (lambda y, lam, mode: system.switching(y, lam)),
        boundary_type=lambda old, new: "end_at_boundary", corrector_step_tol=system.step_tol,
    )
    settings = ContinuationSettings(**{**settings.__dict__, "max_points": max_points})
    y0 = np.asarray(y0, dtype=float)
    mode = 0 if system.region_of is None else system.region_of(y0, lens.value2)
    return continue_problem(problem, y0, lens.value2, direction, settings, mode=mode, stop_at=to)


def fill(curve: Curve, run: ContinuationRun, system: DefiningSystem, lens: PairLens) -> Curve:
    """Turn a PALC run into the curve's points and codim-2 points (a region boundary ends the curve)."""
    for raw in run.points:
        if raw.mode == OUTSIDE:
            continue
        curve.points.append(system.point(raw.x, raw.lam, raw.info))
    for ev in run.events:
        y = ev.point.x
        curve.special.append(Codim2Point(ev.type, float(y[system.i_first]), float(ev.point.lam),
                                         tuple(float(v) for v in y[:4]), system.details.get(ev.type, "")))
    curve.status, curve.reason = run.status, run.reason
    if run.status == "stopped" and run.events and run.events[-1].type == "end_at_boundary":
        edge = run.events[-1].point
        curve.points.append(system.point(edge.x, edge.lam, edge.info))
        curve.status = "ok"
        curve.reason = f"ended at the region boundary ({system.details.get('end_at_boundary', 'r = 1')})"
    if run.status == "stopped" and run.reason.startswith(LEFT):
        curve.status = "ok"
    return curve


def hopf_products(eig) -> float:
    """``∏_{i<j} (λ_i + λ_j)`` (real): zero where a pair is ``±iω`` or a neutral saddle ``±a``."""
    prod = 1.0 + 0.0j
    for i in range(len(eig)):
        for j in range(i + 1, len(eig)):
            prod *= eig[i] + eig[j]
    return float(prod.real)


__all__ = ["CURVE_KINDS", "CODIM2_TYPES", "CURVE_SETTINGS", "OUTSIDE", "PairLens", "Curve", "CurvePoint",
           "Codim2Point", "DefiningSystem", "fd_jacobian", "trace", "fill", "hopf_products"]
