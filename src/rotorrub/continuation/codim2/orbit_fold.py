"""Folds of periodic orbits (the backward whirl's existence boundary) in two parameters, by repeated
one-parameter location (docs/maps.md §2.5).

Not a defining system: near the backward whirl's existence boundary its orbits
cross the friction band within each period, the monodromy is only piecewise
smooth in the unknowns, and a minimally augmented shooting system (whose test
function needs its derivatives) was too rough for Newton. Instead, at each
value ``λ2_k`` of a grid of the second parameter, the fold of the orbit branch
in ``λ1`` is located as :mod:`..orbits` locates it (the λ1 component of the
tangent changes sign, bisection on the arclength, first derivatives only):

1. Newton on the shooting equations at ``(λ1_{k−1} + side·δ, λ2_k)`` from the
   previous fold's orbit (``side`` the side of the fold the orbits are on;
   ``δ`` doubled up to four times when no orbit is found);
2. PALC in λ1 towards the fold until the fold event is located.

So every curve point is a located fold (to the branch's ``locate_tol``), but
the points are ``step`` apart in ``λ2`` and a codim-2 point between two of them
is located by bisection in ``λ2`` (each trial a located fold), then linear
interpolation: ``grazing_fold`` where the fold orbit's ``r_min − 1`` changes sign
(the fold curve meets the grazing curve).
"""

from __future__ import annotations

import numpy as np

from ...model.parameters import ParameterError
from ..branch import Branch, SpecialPoint
from ..orbits import ORBIT_SETTINGS, Shooting, find_orbit, orbit_problem
from ..palc import ContinuationSettings, continue_problem
from ..problem import ParameterLens
from .core import Codim2Point, Curve, CurvePoint

DETAIL = "the fold orbit grazes the stator (r_min = 1): the fold curve meets the grazing curve"
DELTA = 0.002


def _orbit_at(params, name: str, state, period, settings):
    """The orbit of ``params`` near ``(state, period)`` and its shooting problem, continued in ``name``."""
    lens = ParameterLens(params, name)
    shooting = Shooting(lens)
    result = find_orbit(lens, shooting, np.asarray(state, dtype=float), float(period), settings)
    return (lens, shooting, result.x) if result.converged else None


def _first_fold(run):
    return next((ev.point for ev in run.events if ev.type == "fold" and ev.point.info.get("ok")), None)


def _next_fold(params, first, second, lam1, lam2, target, side, state, period, delta, max_points):
    """From the fold at ``(lam1, lam2)``: the orbit at ``lam1 + side·δ``, continued in ``second`` towards
    ``target``; a fold met on the way is the next curve point ``(lam1 + side·δ, λ2_fold)``, else the fold of the
    branch in ``first`` at ``target``. Returns ``(λ1, λ2, point)`` or ``None``."""
    settings = ContinuationSettings(**{**ORBIT_SETTINGS.__dict__, "max_points": max_points})
    for attempt in range(4):
        shifted = lam1 + side * delta * 2 ** attempt
        got = _orbit_at(params.replace(**{first: shifted, second: lam2}), second, state, period, settings)
        if got is None:
            continue
        lens, shooting, x = got
        run = continue_problem(orbit_problem(lens, shooting), x, lam2, np.sign(target - lam2), settings,
                               stop_at=target)
        fold = _first_fold(run)
        if fold is not None:
            return shifted, float(fold.lam), fold
        if run.status != "ok" or not run.points:
            continue
        end = run.points[-1]
        got = _orbit_at(params.replace(**{first: shifted, second: float(end.lam)}), first, end.x[:4], end.x[4],
                        settings)
        if got is None:
            continue
        lens, shooting, x = got
        fold = _first_fold(continue_problem(orbit_problem(lens, shooting), x, shifted, -side, settings))
        if fold is not None:
            return float(fold.lam), float(end.lam), fold
    return None


def fold_orbit_curve(branch: Branch, special: SpecialPoint, vary: str, low: float, high: float, step: float,
                     box=None, max_points: int = 60) -> Curve:
    """The fold ``special`` of the orbit branch ``branch`` (in ``λ1 = branch.parameter``) located at
    ``vary = v`` for ``v`` from its value in ``branch.params`` up to ``high`` and down to ``low`` in steps ``step``."""
    if branch.kind != "periodic_orbit" or special.type != "fold":
        raise ParameterError("special", "allowed: a fold of a periodic-orbit branch")
    if not step > 0:
        raise ParameterError("step", f"got {step!r}; allowed: a number > 0")
    first = branch.parameter
    lo1, hi1 = (-np.inf, np.inf) if box is None else box
    before = [p.value for p in branch.points if abs(p.value - special.value) > 1e-12]
    side = float(np.sign(before[0] - special.value)) if before else 1.0
    v0 = float(getattr(branch.params, vary))
    curve = Curve("fold", "backward whirl", first, vary, branch.params)
    halves, reasons = [], []
    for direction, end in ((1.0, high), (-1.0, low)):
        pts, state, period, lam1, lam2 = [], special.state, special.period, special.value, v0
        reason = f"reached {vary} = {end:g}"
        while direction * (end - lam2) > 1e-12 and len(pts) < 4 * max_points:
            target = lam2 + direction * min(step, abs(end - lam2))
            found = _next_fold(branch.params, first, vary, lam1, lam2, target, side, state, period, DELTA,
                               max_points)
            if found is None:
                reason = f"no fold found beyond {vary} = {lam2:g} (the curve may end or turn there)"
                break
            lam1, new2, point = found
            if not lo1 <= lam1 <= hi1:
                reason = f"the curve left the range of {first}, {lo1:g}..{hi1:g}"
                break
            if direction * (new2 - lam2) <= 0:
                reason = f"the curve turns back in {vary} near {lam2:g}"
                break
            lam2 = new2
            state, period = point.x[:4], point.x[4]
            pts.append(CurvePoint(float(lam1), float(lam2), tuple(float(s) for s in point.x[:4]),
                                  point.info["r_max"], False, {"period": float(point.x[4]),
                                                               "r_min": point.info["r_min"]}))
        halves.append(pts)
        reasons.append(reason)
    origin = CurvePoint(float(special.value), v0, tuple(special.state), special.r_max, False,
                        {"period": special.period, "r_min": special.r_min})
    curve.points = list(reversed(halves[1])) + [origin] + halves[0]
    curve.reason = "; ".join(reasons)
    curve.special = _grazing_folds(curve.points, branch, first, vary, side, max_points)
    return curve


def _grazing_folds(points, branch, first, vary, side, max_points, bisections: int = 10) -> list[Codim2Point]:
    """``grazing_fold`` where the fold orbit's ``r_min − 1`` changes sign between two curve points (both within
    0.5 of the clearance, so that a jump to another orbit is not taken for one), refined by ``bisections``
    bisections in ``vary``, each a located fold."""
    out = []
    for a, b in zip(points[:-1], points[1:]):
        ga, gb = a.detail["r_min"] - 1.0, b.detail["r_min"] - 1.0
        if not (ga * gb < 0.0 and abs(ga) < 0.5 and abs(gb) < 0.5):
            continue
        lo, hi = a, b
        for _ in range(bisections):
            mid = 0.5 * (lo.second + hi.second)
            found = _next_fold(branch.params, first, vary, lo.first, lo.second, mid, side, lo.state,
                               lo.detail["period"], DELTA, max_points)
            if found is None:
                break
            lam1, lam2, point = found
            probe = CurvePoint(lam1, lam2, tuple(float(v) for v in point.x[:4]), point.info["r_max"], False,
                               {"period": float(point.x[4]), "r_min": point.info["r_min"]})
            if (probe.detail["r_min"] - 1.0) * ga > 0.0:
                lo = probe
            else:
                hi = probe
        t = (lo.detail["r_min"] - 1.0) / (lo.detail["r_min"] - hi.detail["r_min"])
        out.append(Codim2Point("grazing_fold", lo.first + t * (hi.first - lo.first),
                               lo.second + t * (hi.second - lo.second), lo.state,
                               f"{DETAIL} (between two located folds {abs(hi.second - lo.second):.1e} apart in {vary})"))
    return out


__all__ = ["fold_orbit_curve"]
