"""What kind of motion a kept window shows: contact pattern, whirl direction, periodicity.

**Motion** (:func:`classify_motion`), from the radial displacement
``r = sqrt(φx² + φy²)`` (contact at ``r > 1``, docs/model.md §1) of the kept samples:

* ``no_contact`` — ``r ≤ 1`` at every sample;
* ``bouncing`` — partial contact: some samples in contact, some not;
* ``full_rub_forward`` / ``full_rub_backward`` — in contact at every sample
  (full annular rub), whirling with / against the spin. The direction is the
  sign of the mean angular speed of the disc centre,
  ``ψ̄ = (arg Z(τ_end) − arg Z(τ_0)) / (τ_end − τ_0)`` with ``Z = φy − iφx``
  (docs/model.md §3) and the phase unwrapped along the samples.

For backward whirl the kind is ``rolling`` or ``sliding`` (the paper's §2):
the slip speed at the contact, ``v_rel = R̂ θ' + (φx φy' − φy φx')/r``
(docs/model.md §2; ``= R̂ θ' + r ψ'`` with ``ψ'`` the instantaneous whirl speed), is
inside the friction regularisation band ``|v_rel| < v_min`` for the share
``rolling_share`` of the samples in contact; the motion is rolling when that
share is at least ``rolling_threshold`` (default ½).

**Any model, any contact.** The same classes hold at each contact of a
:class:`~rotorrub.model.interface.Model` (``contact=`` index), from its
observables (:meth:`~rotorrub.model.interface.Model.observe`): ``r`` relative
to the stator centre against the contact's clearance, the whirl of
``Z = x + iy`` in the contact plane, and the slip speed against the
contact's ``v_min``. For the overhung rotor the disc's ``(x, y) = (φy, −φx)``
gives the formulas above, computed from the state as written there.

**Periodicity** (:func:`classify_periodicity`), from the stroboscopic Poincaré
points ``P_k`` (docs/model.md §2). The return distance of order ``N``,
``d_N = max_k |P_{k+N} − P_k| / s`` over the second half of the points,
scaled by the RMS size ``s`` of the state over the window, is compared with a
tolerance tied to the integration tolerance,
``tol = min(max(10⁴·rtol, 10⁻⁹), 10⁻³)`` (10⁻⁴ at the default rtol = 10⁻⁸: room
for the integration error and for the slowly decaying free vibration left
after the transient; capped so that a loose rtol does not turn a
quasi-periodic motion with a nearly rational rotation number into period-N). The smallest ``N``
with ``d_N ≤ tol`` gives ``period-N``; none up to ``max_period`` gives
``quasi-periodic``, or ``chaotic`` when a Lyapunov spectrum is given and its
largest exponent is significantly positive (above ``max(5·error, 10⁻³)``).

**Settled or not** (:func:`drift_details`, docs/model.md §5). Before any label
but ``period-1``, the kept window is tested for *drift*: Poincaré points that
are still on their way to an attractor (a free vibration still decaying after
the start or after a late release from contact, a slow approach) spiral in
towards a point, so their steps ``D_k = P_{k+1} − P_k`` shrink geometrically,
and their return distances can fall below ``tol`` for some ``N > 1`` by the
accident of the free vibration's rotation per period (the "period-7" of a
linear unbalance response). Two measures, both scale-free:

* the *contraction* ``c = rms|D| (last quarter) / rms|D| (first quarter)``:
  on an attractor (periodic, quasi-periodic or chaotic) the steps are
  statistically stationary and ``c ≈ 1`` (the full-rub and bouncing tori of the
  paper give 0.99–1.02 at 200 points); a decaying transient gives
  ``c = ρ^(3m/4)`` with ``ρ`` the contraction per period (0.29 at Ω = 5,
  ê = 0.353, μ = 0; 0.55 at Ω = 8);
* the *recursion residual*: the relative least-squares residual of
  ``D_{k+1} = A D_k`` with one constant matrix ``A`` — the steps of an approach
  to a fixed point of the Poincaré map (exact for the linear no-contact
  motion, to first order in contact) obey it, those of a chaotic attractor do not.

The window is ``unsettled`` when ``d_1 > tol`` (the points still move by more
than the tolerance from one period to the next), ``|ln c| ≥ ln(1/0.9)``
(the steps change by 10 % or more over the window: shrink or grow) and the
recursion residual is at most 0.05. The *drift* reported is ``d_1``, the
largest relative step over the second half of the window, beside the
contraction. A motion whose approach is slower than 10 % over the window is not
detected (it is reported as the attractor it resembles); a longer window or
``settle = "extend"`` (:mod:`rotorrub.analysis.settle`) settles it.
"""

from __future__ import annotations

import math

import numpy as np

from ..vocabulary import Motion, Periodicity, finite_or_none

#: the labels :func:`classify_motion` returns (:class:`rotorrub.vocabulary.Motion`, analysed classes only)
MOTIONS = tuple(m.label for m in Motion if m is not Motion.NOT_ANALYSED)


def _overhung(response) -> bool:
    from ..model.overhung import OverhungRotor

    return getattr(response, "model", None) is None or isinstance(response.model, OverhungRotor)


def _response_cache(response, name: str) -> dict | None:
    """A dict kept on ``response`` under ``name`` (``None`` for an object that cannot hold one).

    Derived signals are computed once per run: a :class:`~rotorrub.solver.simulate.Response`
    is not changed after it is made (a continued run is a new one).
    """
    store = getattr(response, "__dict__", None)
    if store is None:
        return None
    return store.setdefault(name, {})


def contact_signals(response, contact: int = 0):
    """``(r, Z, slip, clearance, v_min)`` at contact ``contact``: radius, whirl ``x + iy``, slip speed, and the contact's bounds.

    Computed once per response and contact (the arrays are shared: do not modify them).
    """
    cache = _response_cache(response, "_contact_signals")
    if cache is not None and contact in cache:
        return cache[contact]
    signals = _contact_signals(response, contact)
    if cache is not None:
        cache[contact] = signals
    return signals


def _contact_signals(response, contact: int):
    if _overhung(response):
        y = np.asarray(response.y)
        v_min = getattr(getattr(response, "params", None), "v_min", 0.0)
        return np.hypot(y[:, 0], y[:, 1]), y[:, 1] - 1j * y[:, 0], None, 1.0, v_min
    obs = response.contacts()[contact]
    spec = response.model.contacts[contact]
    return obs.r, obs.x + 1j * obs.y, obs.slip_speed, float(spec.clearance), float(spec.v_min)


def whirl_speed(response, contact: int = 0) -> float:
    """Mean angular speed of the whirl ``ψ̄`` at a contact (overhung: the disc centre; rad per unit τ; ``> 0`` with the spin)."""
    t = np.asarray(response.t)
    if np.asarray(response.y).shape[0] < 2 or t[-1] <= t[0]:
        return float("nan")
    z = contact_signals(response, contact)[1]
    phase = np.unwrap(np.angle(z))
    return float((phase[-1] - phase[0]) / (t[-1] - t[0]))


def slip_speed(response, contact: int = 0) -> np.ndarray:
    """``v_rel = R̂ θ'(τ) + (φx φy' − φy φx')/r`` at the kept samples (docs/model.md §2; 0-safe at r = 0).

    Another model: its contact's ``slip_speed`` observable.
    """
    if not _overhung(response):
        return contact_signals(response, contact)[2]
    p = response.params
    y = np.asarray(response.y)
    t = np.asarray(response.t)
    r = np.hypot(y[:, 0], y[:, 1])
    cross = y[:, 0] * y[:, 3] - y[:, 1] * y[:, 2]
    tangential = np.divide(cross, r, out=np.zeros_like(r), where=r > 0.0)
    return p.R * (p.speed + p.speed_rate * t) + tangential


def classify_motion(response, rolling_threshold: float = 0.5, contact: int = 0) -> dict:
    """Contact pattern and whirl of the kept window at contact ``contact`` (see the module docstring).

    Returns ``{"motion", "whirl_speed", "rolling_share", "backward_kind",
    "contact_fraction", "r_min", "r_max", "mean_slip"}``; ``rolling_share`` and
    ``mean_slip`` are over the samples in contact (``None`` without contact),
    ``backward_kind`` is ``"rolling"``/``"sliding"`` for ``full_rub_backward``
    and ``None`` otherwise. A failed run gives ``motion = None``.
    """
    out = {
        "motion": None,
        "whirl_speed": None,
        "rolling_share": None,
        "backward_kind": None,
        "contact_fraction": None,
        "r_min": None,
        "r_max": None,
        "mean_slip": None,
    }
    if not response.ok or np.asarray(response.y).shape[0] < 2:
        return out
    index = contact
    r, _, _, clearance, v_min = contact_signals(response, index)
    contact = r > clearance
    ws = whirl_speed(response, index)
    out.update(
        whirl_speed=finite_or_none(ws),
        contact_fraction=float(contact.mean()),
        r_min=float(r.min()),
        r_max=float(r.max()),
    )
    if contact.any():
        v = slip_speed(response, index)[contact]
        out["rolling_share"] = float(np.mean(np.abs(v) < v_min))
        out["mean_slip"] = float(v.mean())
    if not contact.any():
        motion = Motion.NO_CONTACT
    elif not contact.all():
        motion = Motion.BOUNCING
    elif ws < 0.0:
        motion = Motion.FULL_RUB_BACKWARD
    else:
        motion = Motion.FULL_RUB_FORWARD
    out["motion"] = motion.label
    if motion is Motion.FULL_RUB_BACKWARD:
        out["backward_kind"] = "rolling" if out["rolling_share"] >= rolling_threshold else "sliding"
    return out


# ---------------------------------------------------------------- periodicity


def periodicity_tolerance(rtol: float) -> float:
    """Relative tolerance of the Poincaré return test, ``min(max(10⁴·rtol, 10⁻⁹), 10⁻³)``."""
    return min(max(1e4 * float(rtol), 1e-9), 1e-3)


def return_distances(poincare, max_period: int = 16) -> np.ndarray:
    """``d_N`` for ``N = 1 … max_period`` (module docstring); ``inf`` where too few points."""
    pts = np.asarray(poincare, dtype=float)
    m = pts.shape[0]
    out = np.full(max_period, np.inf)
    if m < 3:
        return out
    scale = math.sqrt(float(np.mean(np.sum(pts * pts, axis=1))))
    scale = scale if scale > 0.0 else 1.0
    tail = pts[m // 2 :]
    for n in range(1, max_period + 1):
        if tail.shape[0] < n + 2:
            break
        d = np.linalg.norm(tail[n:] - tail[:-n], axis=1)
        out[n - 1] = float(d.max()) / scale
    return out


#: the steps of a drifting window change by at least this factor over it (both ways)
DRIFT_CONTRACTION = 0.9
#: the largest relative residual of the linear step recursion of a drifting window
DRIFT_RESIDUAL = 0.05
#: the fewest Poincaré points the drift test needs (four steps in each quarter)
DRIFT_MIN_POINTS = 17


def drift_details(poincare, tol: float) -> dict:
    """``{"unsettled", "drift", "contraction", "residual"}`` of a Poincaré sequence (module docstring).

    ``drift`` is ``d_1`` (relative, largest step over the second half);
    ``contraction`` the ratio of the RMS step of the last quarter to that of
    the first; ``residual`` the relative residual of the fitted step recursion
    ``D_{k+1} = A D_k``. ``unsettled`` is ``False`` whenever the test cannot
    be made (fewer than :data:`DRIFT_MIN_POINTS` points, no steps at all).
    """
    pts = np.asarray(poincare, dtype=float)
    out = {"unsettled": False, "drift": None, "contraction": None, "residual": None}
    m = pts.shape[0]
    if m < 3 or not np.all(np.isfinite(pts)):
        return out
    scale = math.sqrt(float(np.mean(np.sum(pts * pts, axis=1))))
    scale = scale if scale > 0.0 else 1.0
    steps = np.diff(pts, axis=0) / scale
    size = np.linalg.norm(steps, axis=1)
    out["drift"] = float(size[m // 2:].max()) if m // 2 < size.size else float(size[-1])
    if m < DRIFT_MIN_POINTS:
        return out
    q = size.size // 4
    first, last = math.sqrt(float(np.mean(size[:q] ** 2))), math.sqrt(float(np.mean(size[-q:] ** 2)))
    if first == 0.0 or last == 0.0:
        return out
    out["contraction"] = last / first
    # the recursion D_{k+1} = A D_k, fitted in the subspace the steps span (a decayed mode leaves only noise)
    before, after = steps[:-1], steps[1:]
    _, sing, vt = np.linalg.svd(before, full_matrices=False)
    basis = vt[: int(np.sum(sing > 1e-8 * sing[0]))].T
    z0, z1 = before @ basis, after @ basis
    a, *_ = np.linalg.lstsq(z0, z1, rcond=None)
    norm = float(np.linalg.norm(z1))
    out["residual"] = float(np.linalg.norm(z1 - z0 @ a)) / norm if norm > 0.0 else None
    out["unsettled"] = bool(
        out["drift"] > tol
        and abs(math.log(out["contraction"])) >= -math.log(DRIFT_CONTRACTION)
        and out["residual"] is not None and out["residual"] <= DRIFT_RESIDUAL)
    return out


def _largest(lyapunov):
    """``(λ1, error of λ1)`` from a LyapunovResult, a dict, or a sequence of exponents."""
    if lyapunov is None:
        return None, None
    if isinstance(lyapunov, dict):
        exps, err = lyapunov.get("exponents"), lyapunov.get("error")
    elif hasattr(lyapunov, "exponents"):
        exps, err = lyapunov.exponents, getattr(lyapunov, "error", None)
    else:
        exps, err = lyapunov, None
    if exps is None:
        return None, None
    exps = np.asarray(exps, dtype=float)
    if exps.size == 0 or not np.all(np.isfinite(exps)):
        return None, None
    i = int(np.argmax(exps))
    e1 = 0.0
    if err is not None:
        err = np.asarray(err, dtype=float)
        if err.shape == exps.shape and math.isfinite(err[i]):
            e1 = float(err[i])
    return float(exps[i]), e1


def periodicity_details(response, lyapunov=None, max_period: int = 16, tol: float | None = None,
                        chaos_threshold: float = 1e-3) -> dict:
    """``{"periodicity", "period", "tolerance", "return_distance", "drift", "drift_contraction"}``.

    The label and its evidence: ``period`` is N for ``period-N`` (else
    ``None``); ``return_distance`` is the smallest ``d_N`` found (relative);
    ``drift`` and ``drift_contraction`` are those of :func:`drift_details`
    (a ``period-1`` window has ``drift = d_1 ≤ tol``). A drifting window is
    ``unsettled`` whatever its return distances and exponents.
    """
    if not response.ok:
        return {"periodicity": None, "period": None, "tolerance": None, "return_distance": None,
                "drift": None, "drift_contraction": None}
    # the evidence (return distances, drift) is kept on the response: the settling test and the
    # analysis of the same run ask for it with the same arguments
    cache = _response_cache(response, "_periodicity_evidence")
    return poincare_periodicity(response.poincare, response.settings.rtol, lyapunov, max_period, tol, chaos_threshold,
                                cache=cache)


def poincare_periodicity(poincare, rtol: float, lyapunov=None, max_period: int = 16, tol: float | None = None,
                         chaos_threshold: float = 1e-3, cache: dict | None = None) -> dict:
    """:func:`periodicity_details` of a successful run from its Poincaré points alone (and the run's ``rtol``).

    Everything the label rests on is the sequence of section points, the
    tolerance and, for ``chaotic``, the Lyapunov spectrum: a stored study point
    (its ``poincare`` variable) is labelled again without running it (the
    reuse of :mod:`rotorrub.study.reuse`). ``cache``: a dict kept with these
    points, where the return distances and drift are stored by ``(max_period, tol)``.
    """
    out = {"periodicity": None, "period": None, "tolerance": None, "return_distance": None,
           "drift": None, "drift_contraction": None}
    pts = np.asarray(poincare)
    max_period = int(max(1, min(max_period, pts.shape[0] // 4)))
    tol = periodicity_tolerance(rtol) if tol is None else float(tol)
    evidence = None if cache is None else cache.get((max_period, tol))
    if evidence is None:
        evidence = (return_distances(pts, max_period), drift_details(pts, tol))
        if cache is not None:
            cache[(max_period, tol)] = evidence
    d, drift = evidence
    out["tolerance"] = tol
    finite = d[np.isfinite(d)]
    out["return_distance"] = float(finite.min()) if finite.size else None
    hits = np.nonzero(d <= tol)[0]
    out["drift"], out["drift_contraction"] = drift["drift"], drift["contraction"]
    if hits.size and hits[0] == 0:
        out["periodicity"], out["period"] = Periodicity.PERIODIC.label(1), 1
        return out
    if drift["unsettled"]:
        out["periodicity"] = Periodicity.UNSETTLED.label()
        return out
    if hits.size:
        n = int(hits[0]) + 1
        out["periodicity"] = Periodicity.PERIODIC.label(n)
        out["period"] = n
        return out
    lam, err = _largest(lyapunov)
    if lam is not None and lam > max(5.0 * err, chaos_threshold):
        out["periodicity"] = Periodicity.CHAOTIC.label()
    else:
        out["periodicity"] = Periodicity.QUASI_PERIODIC.label()
    return out


def classify_periodicity(response, lyapunov=None, max_period: int = 16, tol: float | None = None) -> str | None:
    """``"period-1"``, ``"period-N"``, ``"quasi-periodic"``, ``"chaotic"`` or ``"unsettled"`` (module docstring).

    ``lyapunov`` (a :class:`~rotorrub.analysis.lyapunov.LyapunovResult` or the exponents)
    is needed to call a motion chaotic; without it a non-repeating Poincaré
    sequence is reported as quasi-periodic. ``None`` for a failed run.
    """
    return periodicity_details(response, lyapunov, max_period, tol)["periodicity"]


__all__ = [
    "MOTIONS",
    "classify_motion",
    "classify_periodicity",
    "drift_details",
    "contact_signals",
    "periodicity_details",
    "periodicity_tolerance",
    "poincare_periodicity",
    "return_distances",
    "slip_speed",
    "whirl_speed",
]
