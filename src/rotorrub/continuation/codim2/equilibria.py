"""Codim-2 curves of synchronous whirl: folds, Hopf points and contact of equilibria in the rotating frame
(docs/maps.md §2).

Unknowns ``y = (s, λ1, …)`` with ``s`` the rotating-frame state and ``λ1`` the
branch's parameter; the second parameter ``λ2`` is continued. ``f`` is the
branch ``mode`` of the rotating-frame field (:mod:`..frame`), ``J`` its
Jacobian. The defining systems (bordered, with the null vector or eigenpair as
unknowns, as MatCont's and BifurcationKit's standard augmented systems):

* fold:    ``f(s) = 0,  J v = 0,  c·v = 1``                          (9 unknowns ``s, λ1, v``)
* Hopf:    ``f(s) = 0,  J vr + ω vi = 0,  J vi − ω vr = 0,  c·vr = 1,  c·vi = 0``
                                                                        (14 unknowns ``s, λ1, vr, vi, ω``)
* contact: ``f_free(s) = 0,  qx² + qy² = 1``                            (5 unknowns ``s, λ1``)

``c`` is renewed at each accepted point (so that it satisfies the normalisation there).
Codim-2 points, by the sign change of a test function (docs/maps.md §3):

* on a fold curve: ``cusp`` ``w·B(v, v)`` (the fold's quadratic coefficient; ``w`` the left null vector oriented by
  ``w·∂f/∂λ1 > 0``, ``B`` the second derivative of ``f``); ``bogdanov_takens`` ``w·v`` (the zero eigenvalue
  becomes double, a Jordan block); ``fold_hopf`` ``∏(λi + λj)`` over the three other eigenvalues (a pair on the
  axis, confirmed complex); ``end_at_boundary``: the fold reaches ``r = 1`` (the contact boundary);
* on a Hopf curve: ``fold_hopf`` (``λ3 λ4``: a real eigenvalue through zero), ``hopf_hopf`` (``Re(λ3 + λ4)``,
  confirmed complex); ``end_at_boundary``; a Bogdanov–Takens end shows as ``ω → 0``
  (the curve stops with that reason);
* on a contact curve: ``boundary_fold`` (``det J`` of the contact side changes sign: a fold curve of the contact
  branch ends here, the boundary equilibrium turns from persistence into a non-smooth fold) and ``boundary_hopf``
  (the contact side's ``∏(λi + λj)``, confirmed complex: a Hopf curve ends here).
"""

from __future__ import annotations

import math

import numpy as np

from ...model.parameters import ParameterError
from ..equilibria import field, jacobian, region
from ..frame import MODE_FREE, rotating_switching
from ..newton import newton
from .core import (CURVE_SETTINGS, OUTSIDE, Curve, CurvePoint, DefiningSystem, PairLens, fd_jacobian, fill,
                   hopf_products, trace)

DETAILS = {
    "cusp": "two folds meet (the fold's quadratic coefficient vanishes): hysteresis starts or ends",
    "bogdanov_takens": "the zero eigenvalue is double (Jordan block): a Hopf curve ends on the fold curve",
    "fold_hopf": "a zero eigenvalue and a pair +-i w at once: fold and Hopf curves cross (zero-Hopf)",
    "hopf_hopf": "two pairs on the imaginary axis (double Hopf)",
    "boundary_fold": "the contact side's equilibrium has a zero eigenvalue at r = 1: a fold curve ends here",
    "boundary_hopf": "the contact side's equilibrium has a pair +-i w at r = 1: a Hopf curve ends here",
    "end_at_boundary": "the curve reaches r = 1, the boundary of its smooth piece",
}
SOLUTION = "synchronous whirl"


def _shift(lens: PairLens, y, lam2):
    return lens.record(float(y[4]), float(lam2))


def _region_tools(lens, mode):
    def region_of(y, lam2):
        return 0 if region(y[:4], _shift(lens, y, lam2)) == mode else OUTSIDE

    def switching(y, lam2):
        return float(rotating_switching(0.0, np.asarray(y[:4], dtype=float), _shift(lens, y, lam2), mode))

    return region_of, switching


def _d_first(lens, s, lam1, lam2, mode):
    h = 1e-7 * (1.0 + abs(lam1))
    return (field(s, lens.record(lam1 + h, lam2), mode) - field(s, lens.record(lam1 - h, lam2), mode)) / (2.0 * h)


def fold_system(lens: PairLens, mode: int, v0) -> DefiningSystem:
    """The fold (saddle-node) of equilibria of branch ``mode``, unknowns ``(s, λ1, v)``."""
    ref = {"c": np.asarray(v0, dtype=float) / float(np.dot(v0, v0))}

    def residual(y, lam2):
        p = _shift(lens, y, lam2)
        s, v = y[:4], y[5:9]
        return np.concatenate([field(s, p, mode), jacobian(s, p, mode) @ v, [ref["c"] @ v - 1.0]])

    def describe(y, lam2):
        p = _shift(lens, y, lam2)
        s, v = y[:4], y[5:9] / np.linalg.norm(y[5:9])
        jac = jacobian(s, p, mode)
        eig = np.linalg.eigvals(jac)
        u, _, _ = np.linalg.svd(jac)
        w = u[:, -1]
        if w @ _d_first(lens, s, float(y[4]), lam2, mode) < 0.0:
            w = -w
        h = 1e-6
        bvv = (jacobian(s + h * v, p, mode) @ v - jacobian(s - h * v, p, mode) @ v) / (2.0 * h)
        others = np.delete(eig, int(np.argmin(np.abs(eig))))
        return {"eigenvalues": eig, "others": others, "cusp": float(w @ bvv), "bt": float(w @ v),
                "r": math.hypot(y[0], y[1])}

    def tests(info):
        return {"cusp": info["cusp"], "bogdanov_takens": info["bt"], "fold_hopf": hopf_products(info["others"])}

    def confirm(name, info):
        if name == "fold_hopf":
            o = info["others"]
            return bool(np.any((np.abs(o.real) < 1e-5 * (1.0 + np.abs(o.imag))) & (np.abs(o.imag) > 1e-8)))
        if name == "bogdanov_takens":
            return bool(np.sort(np.abs(info["eigenvalues"]))[1] < 1e-4)
        return True

    def on_accept(y, lam2):
        ref["c"] = y[5:9] / float(y[5:9] @ y[5:9])

    def point(y, lam2, info):
        return CurvePoint(float(y[4]), float(lam2), tuple(float(v) for v in y[:4]), info["r"], None,
                          {"eigenvalues": [complex(e) for e in info["eigenvalues"]]})

    region_of, switching = _region_tools(lens, mode)
    return DefiningSystem(residual=residual, jacobian=lambda y, lam2: fd_jacobian(residual, y, lam2), i_first=4,
                          describe=describe, tests=tests, point=point, confirm=confirm, on_accept=on_accept,
                          region_of=region_of, switching=switching, details=DETAILS)


def hopf_system(lens: PairLens, mode: int, vr0, vi0) -> DefiningSystem:
    """The Hopf point of equilibria of branch ``mode``, unknowns ``(s, λ1, vr, vi, ω)``."""
    ref = {"c": _normaliser(np.asarray(vr0, float), np.asarray(vi0, float))}

    def residual(y, lam2):
        p = _shift(lens, y, lam2)
        s, vr, vi, om = y[:4], y[5:9], y[9:13], y[13]
        jac = jacobian(s, p, mode)
        c = ref["c"]
        return np.concatenate([field(s, p, mode), jac @ vr + om * vi, jac @ vi - om * vr, [c @ vr - 1.0, c @ vi]])

    def describe(y, lam2):
        p = _shift(lens, y, lam2)
        eig = np.linalg.eigvals(jacobian(y[:4], p, mode))
        om = abs(float(y[13]))
        pair = np.argsort(np.abs(eig - 1j * om))[0], np.argsort(np.abs(eig + 1j * om))[0]
        others = np.delete(eig, list(set(int(k) for k in pair)))
        return {"eigenvalues": eig, "others": others, "omega": om, "r": math.hypot(y[0], y[1])}

    def tests(info):
        o = info["others"]
        return {"fold_hopf": float(np.prod(o).real), "hopf_hopf": float(np.sum(o).real) if len(o) == 2 else 1.0}

    def confirm(name, info):
        if name == "hopf_hopf":
            return bool(np.all(np.abs(info["others"].imag) > 1e-8))
        return True

    def on_accept(y, lam2):
        ref["c"] = _normaliser(y[5:9], y[9:13])

    def point(y, lam2, info):
        return CurvePoint(float(y[4]), float(lam2), tuple(float(v) for v in y[:4]), info["r"], None,
                          {"omega": info["omega"], "eigenvalues": [complex(e) for e in info["eigenvalues"]]})

    region_of, switching = _region_tools(lens, mode)
    return DefiningSystem(residual=residual, jacobian=lambda y, lam2: fd_jacobian(residual, y, lam2), i_first=4,
                          describe=describe, tests=tests, point=point, confirm=confirm, on_accept=on_accept,
                          region_of=region_of, switching=switching, details=DETAILS)


def _normaliser(vr, vi):
    """``c`` with ``c·vr = 1`` and ``c·vi = 0`` (``vr`` less its part along ``vi``, scaled)."""
    c = vr - (vr @ vi) / (vi @ vi) * vi
    return c / float(c @ vr)


def contact_side_mode(s, p) -> int:
    """The region just outside ``r = 1`` at the state ``s`` on the clearance (the contact side's branch)."""
    out = np.array(s, dtype=float)
    out[:2] *= 1.0 + 1e-9
    return region(out, p)


def contact_system(lens: PairLens) -> DefiningSystem:
    """The equilibrium on the clearance, ``f_free(s) = 0`` and ``r = 1``, unknowns ``(s, λ1)``."""

    def residual(y, lam2):
        p = _shift(lens, y, lam2)
        return np.append(field(y[:4], p, MODE_FREE), y[0] ** 2 + y[1] ** 2 - 1.0)

    def describe(y, lam2):
        p = _shift(lens, y, lam2)
        free = np.linalg.eigvals(jacobian(y[:4], p, MODE_FREE))
        side = contact_side_mode(y[:4], p)
        jc = jacobian(y[:4], p, side)
        contact = np.linalg.eigvals(jc)
        return {"free": free, "contact": contact, "det_contact": float(np.linalg.det(jc)), "r": math.hypot(y[0], y[1]),
                "stable": bool(np.all(free.real < 0.0)), "stable_contact": bool(np.all(contact.real < 0.0))}

    def tests(info):
        return {"boundary_fold": info["det_contact"], "boundary_hopf": hopf_products(info["contact"])}

    def confirm(name, info):
        if name == "boundary_hopf":
            c = info["contact"]
            return bool(np.any((np.abs(c.real) < 1e-5 * (1.0 + np.abs(c.imag))) & (np.abs(c.imag) > 1e-8)))
        return True

    def point(y, lam2, info):
        return CurvePoint(float(y[4]), float(lam2), tuple(float(v) for v in y[:4]), info["r"], info["stable"],
                          {"stable_contact_side": info["stable_contact"]})

    return DefiningSystem(residual=residual, jacobian=lambda y, lam2: fd_jacobian(residual, y, lam2), i_first=4,
                          describe=describe, tests=tests, point=point, confirm=confirm, details=DETAILS)


def start_vector(kind: str, s, p, mode):
    """The extra unknowns at a located special point: the null vector (fold) or the eigenpair and ω (Hopf)."""
    jac = jacobian(np.asarray(s, float), p, mode)
    if kind == "fold":
        _, _, vt = np.linalg.svd(jac)
        return vt[-1]
    eig, vec = np.linalg.eig(jac)
    k = int(np.argmin(np.abs(eig.real) + (eig.imag <= 1e-8) * 1e9))
    v = vec[:, k] / np.linalg.norm(vec[:, k])
    return np.concatenate([v.real, v.imag, [float(eig[k].imag)]])


def equilibrium_curve(kind: str, lens: PairLens, state, lam1: float, to=None, direction: int = 1,
                      max_points: int = 400, settings=None) -> Curve:
    """Continue the ``kind`` (``fold``, ``hopf``, ``contact``) point at ``(state, λ1)`` of the synchronous whirl in
    ``lens.second`` from its value in ``lens.params`` (towards ``to`` if given, else in ``direction``)."""
    settings = settings or CURVE_SETTINGS
    lam2 = lens.value2
    p = lens.record(lam1, lam2)
    s = np.asarray(state, dtype=float)
    curve = Curve(kind, SOLUTION, lens.first, lens.second, lens.params)
    if kind == "contact":
        system = contact_system(lens)
        y0 = np.append(s, lam1)
    else:
        mode = region(s, p)
        if kind == "fold":
            v = start_vector("fold", s, p, mode)
            system = fold_system(lens, mode, v)
            y0 = np.concatenate([s, [lam1], v])
        elif kind == "hopf":
            extra = start_vector("hopf", s, p, mode)
            system = hopf_system(lens, mode, extra[:4], extra[4:8])
            y0 = np.concatenate([s, [lam1], extra])
        else:
            raise ParameterError("special", f"got {kind!r}; allowed: fold, hopf, contact, grazing")
    start = newton(lambda y: system.residual(y, lam2), lambda y: system.jacobian(y, lam2)[0], y0, tol=1e-11,
                   step_tol=1e-10, max_iter=30)
    if not start.converged:
        curve.status, curve.reason = "failed", f"the defining system has no solution at the start: {start.reason}"
        return curve
    if to is not None:
        direction = 1 if to > lam2 else -1
    run = trace(system, lens, start.x, direction, to, settings, max_points)
    return fill(curve, run, system, lens)


__all__ = ["fold_system", "hopf_system", "contact_system", "equilibrium_curve", "start_vector", "contact_side_mode"]
