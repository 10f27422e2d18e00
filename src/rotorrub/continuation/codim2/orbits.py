"""Grazing of periodic orbits (backward whirl) in two parameters, by shooting with the tangency condition
(docs/maps.md §2.4).

A periodic orbit of the rotating-frame field that grazes the stator touches
``r = 1`` tangentially: at some time ``τm`` of its period, ``r = 1`` and
``r' = 0``. With ``s0`` the orbit's point of largest radius (the phase
condition ``qx qx' + qy qy' = 0`` at ``s0``), unknowns
``y = (s0, T, λ1, τm)`` and the second parameter ``λ2`` continued:

    φ_T(s0) − s0 = 0                       (periodicity, 4)
    qx qx' + qy qy' = 0     at s0           (phase: an extremum of r, 1)
    qx qx' + qy qy' = 0     at φ_τm(s0)      (tangency, 1)
    qx² + qy² − 1 = 0        at φ_τm(s0)      (on the clearance, 1)

The Jacobian is exact in the state, period and tangency time (the monodromy
``Φ(τm)`` and ``Φ(T)`` of one run of the 20-state tangent system with outputs at
``τm`` and ``T``; no saltation matrix, docs/model.md §4) and a central difference
in the parameters. ``M = Φ(T)`` gives the Floquet multipliers of the grazing
orbit; codim-2 points on the curve (docs/maps.md §3): ``grazing_fold`` (a
nontrivial multiplier through +1: ``∏(ρ − 1)``), ``grazing_period_doubling``
(``∏(ρ + 1)``), ``grazing_neimark_sacker`` (``∏(ρi ρj − 1)``, a complex pair on
the unit circle).
"""

from __future__ import annotations

import math

import numpy as np

from ...solver.integrator import STATUS_OK, integrate
from ..frame import rotating_rhs, rotating_tangent_rhs
from ..newton import newton
from ..orbits import ATOL, MAX_STEPS, RTOL, field_at, floquet, multiplier_event_confirmed, sample_orbit
from .core import CURVE_SETTINGS, Curve, CurvePoint, DefiningSystem, PairLens, fill, trace

DETAILS = {
    "grazing_fold": "the grazing orbit is also a fold of periodic orbits (a multiplier at +1)",
    "grazing_period_doubling": "the grazing orbit has a multiplier at -1",
    "grazing_neimark_sacker": "the grazing orbit has a complex pair of multipliers on the unit circle",
}
SOLUTION = "backward whirl"
ORBIT_CURVE_SETTINGS = CURVE_SETTINGS.__class__(**{**CURVE_SETTINGS.__dict__, "tol": 1e-9, "ds_max": 1.0,
                                                   "locate_tol": 1e-7, "max_locate": 40})


def _flows(s0, times, p, tangent: bool):
    """States (and monodromies) at ``times`` (increasing, > 0) of the rotating-frame flow from ``s0``."""
    if tangent:
        y0 = np.zeros(20)
        y0[:4] = s0
        y0[4::5] = 1.0
        rhs = rotating_tangent_rhs
    else:
        y0 = np.array(s0, dtype=float)
        rhs = rotating_rhs
    if not (np.all(np.isfinite(y0)) and np.all(np.diff(times) > 0) and times[0] > 0):
        return None
    buf = np.zeros((len(times), y0.shape[0]))
    stats = np.zeros(3, dtype=np.int64)
    status, _, _ = integrate(rhs, 0.0, y0, np.asarray(times, dtype=float), p, RTOL, ATOL, 0.0, MAX_STEPS, buf, stats)
    return buf if status == STATUS_OK else None


def _radial(s):
    """``r r' = qx qx' + qy qy'`` and its gradient."""
    return s[0] * s[2] + s[1] * s[3], np.array([s[2], s[3], s[0], s[1]])


def grazing_system(lens: PairLens) -> DefiningSystem:
    """The grazing periodic orbit, unknowns ``(s0, T, λ1, τm)`` (module docstring)."""

    def parts(y, lam2, tangent):
        s0, T, lam1, tm = y[:4], y[4], y[5], y[6]
        if not (0.0 < tm < T):
            return None
        return _flows(s0, [tm, T], lens.record(lam1, lam2), tangent)

    def residual(y, lam2):
        out = parts(y, lam2, False)
        if out is None:
            return np.full(7, np.nan)
        s0, sm, sT = y[:4], out[0, :4], out[1, :4]
        return np.concatenate([sT - s0, [_radial(s0)[0], _radial(sm)[0], sm[0] ** 2 + sm[1] ** 2 - 1.0]])

    def jacobian(y, lam2):
        lam1 = float(y[5])
        out = parts(y, lam2, True)
        if out is None:
            raise np.linalg.LinAlgError("the tangency time left the period")
        p = lens.record(lam1, lam2)
        sm, sT = out[0, :4], out[1, :4]
        mm, mT = out[0, 4:20].reshape(4, 4).T, out[1, 4:20].reshape(4, 4).T
        jac = np.zeros((7, 7))
        jac[:4, :4] = mT - np.eye(4)
        jac[:4, 4] = field_at(sT, p)
        jac[4, :4] = _radial(y[:4])[1]
        gm = _radial(sm)[1]
        fm = field_at(sm, p)
        jac[5, :4] = gm @ mm
        jac[5, 6] = gm @ fm
        dr = np.array([2.0 * sm[0], 2.0 * sm[1], 0.0, 0.0])
        jac[6, :4] = dr @ mm
        jac[6, 6] = dr @ fm

        def d_param(which):
            base = lam1 if which == 1 else lam2
            h = 1e-6 * (1.0 + abs(base))
            recs = [lens.record(lam1 + h, lam2), lens.record(lam1 - h, lam2)] if which == 1 else \
                [lens.record(lam1, lam2 + h), lens.record(lam1, lam2 - h)]
            plus, minus = (_flows(y[:4], [y[6], y[4]], r, False) for r in recs)
            if plus is None or minus is None:
                raise np.linalg.LinAlgError("a parameter-difference run failed")
            dm, dT = (plus[0, :4] - minus[0, :4]) / (2 * h), (plus[1, :4] - minus[1, :4]) / (2 * h)
            return np.concatenate([dT, [0.0, gm @ dm, dr @ dm]])

        jac[:, 5] = d_param(1)
        return jac, d_param(2)

    def describe(y, lam2):
        out = parts(y, lam2, True)
        if out is None:
            return {"ok": False, "r": float("nan")}
        mono = out[1, 4:20].reshape(4, 4).T
        info = floquet(mono, float(y[4]))
        info.update(ok=True, r=math.hypot(y[0], y[1]), T=float(y[4]))
        return info

    def tests(info):
        if not info.get("ok"):
            return {}
        rho = info["nontrivial"]
        ns = 1.0 + 0.0j
        for i in range(len(rho)):
            for j in range(i + 1, len(rho)):
                ns *= rho[i] * rho[j] - 1.0
        return {"grazing_fold": float(np.prod(rho - 1.0).real), "grazing_period_doubling": float(np.prod(rho + 1.0).real),
                "grazing_neimark_sacker": float(ns.real)}

    def confirm(name, info):
        rho = info.get("nontrivial", np.array([]))
        if name == "grazing_fold":
            return bool(np.any(np.abs(rho - 1.0) < 1e-3))
        return multiplier_event_confirmed(name.replace("grazing_", ""), rho)

    def point(y, lam2, info):
        return CurvePoint(float(y[5]), float(lam2), tuple(float(v) for v in y[:4]), 1.0, info.get("stable"),
                          {"period": float(y[4]), "r_max": info.get("r"), "tangency_time": float(y[6]),
                           "multipliers": [complex(v) for v in info.get("multipliers", [])]})

    return DefiningSystem(residual=residual, jacobian=jacobian, i_first=5, describe=describe, tests=tests,
                          point=point, confirm=confirm, details=DETAILS, step_tol=1e-7)


def grazing_start(lens: PairLens, state, period: float, lam1: float, n: int = 512):
    """``(s0, T, λ1, τm)`` from a located grazing point: the orbit sampled, ``s0`` at its largest radius and ``τm``
    the time from there to its smallest."""
    p = lens.record(lam1, lens.value2)
    y = sample_orbit(np.asarray(state, dtype=float), period, p, n)[:-1]
    r = np.hypot(y[:, 0], y[:, 1])
    k_max, k_min = int(np.argmax(r)), int(np.argmin(r))
    h = period / n
    tm = ((k_min - k_max) % n) * h
    return np.concatenate([y[k_max], [period, lam1, tm]])


def grazing_curve(lens: PairLens, state, period, lam1: float, to=None, direction: int = 1, max_points: int = 400,
                  settings=None) -> Curve:
    """Continue the grazing orbit at ``(state, period, λ1)`` in ``lens.second`` (towards ``to`` or ``direction``)."""
    settings = settings or ORBIT_CURVE_SETTINGS
    curve = Curve("grazing", SOLUTION, lens.first, lens.second, lens.params)
    system = grazing_system(lens)
    lam2 = lens.value2
    y0 = grazing_start(lens, state, period, lam1)
    start = newton(lambda y: system.residual(y, lam2), lambda y: system.jacobian(y, lam2)[0], y0, tol=1e-10,
                   step_tol=1e-9, max_iter=30, max_step=0.2)
    if not start.converged:
        curve.status, curve.reason = "failed", f"the grazing system has no solution at the start: {start.reason}"
        return curve
    if to is not None:
        direction = 1 if to > lam2 else -1
    run = trace(system, lens, start.x, direction, to, settings, max_points)
    return fill(curve, run, system, lens)


__all__ = ["grazing_system", "grazing_start", "grazing_curve"]
