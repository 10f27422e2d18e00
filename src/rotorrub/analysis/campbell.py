"""Campbell diagrams and the zero-mean-slip backward-whirl predictor (docs/model.md §4).

**Natural frequencies.** Without forcing and damping, the whirl ``Z = A e^{iωτ}``
of the complex form (docs/model.md §3) with an isotropic stiffness ``k`` solves
``−ω² + Jp Ω ω + k = 0``; the magnitudes of its two roots are

    ω_FW = (Jp Ω + sqrt(Jp² Ω² + 4k)) / 2      (forward, with the spin)
    ω_BW = (−Jp Ω + sqrt(Jp² Ω² + 4k)) / 2     (backward, against it)

i.e. the roots of ``ω² ∓ Jp Ω ω − k = 0``. Three stiffnesses are of interest:

* linear (no contact): ``k = 1`` — 1.6084 / 0.6217 at Ω = 6.9;
* stiffened (permanent contact, the paper's Fig. 7b): ``k = 1 + β`` —
  2.0944 / 1.1077 at Ω = 6.9, backward 1.2638 at Ω = 4;
* full annular contact at radius ``r``: ``k(r) = 1 + β (1 − 1/r)``
  (the contact force ``−β (1 − 1/r) Z`` is a spring of that stiffness on a
  circular orbit of radius r).

**Zero-mean-slip backward whirl** (:func:`zero_slip_whirl`; it was called the
"rolling predictor", and ``rolling_whirl`` remains its alias). It is a circular
whirl whose slip vanishes; the simulated backward-whirl solutions are *not*
rolling: their slip changes sign within every cycle (−2.7…+3.7 at Ω = 8
against a surface speed R̂Ω = 8, shared MODEL.md §3.3) and their frequency locks
to the backward natural frequency stiffened by ``k(r)`` at their own radius
(dry whip rather than rolling dry whirl). The predictor gives that radius and
frequency for the idealised circular motion. Look for a full annular rub
``Z = r e^{−iωτ}`` (``r > 1``, ``ω > 0``), unforced. In the complex form
``Z' = −iω Z``, ``Z'' = −ω² Z``, so

    −ω² − 2iζω − Jp Ω ω + k(r) + i β (1 − 1/r) μs = 0.

The real part is the natural-frequency condition of the backward mode with
``k(r)``: ``ω = ω_BW(Ω, k(r))``. The imaginary part says the friction that
sustains the whirl against damping is ``μs = 2ζω / (β (1 − 1/r))`` — small
and positive, so the slip ``v_rel = R̂Ω − rω`` (docs/model.md §2 with
``φx φy' − φy φx' = −r²ω``) sits inside the regularisation band of the friction
law for the idealised circular whirl. Zero slip (``v_rel = 0``) gives ``ω = R̂Ω/r`` and
with the real part

    (R̂Ω/r)² + Jp Ω (R̂Ω/r) = 1 + β (1 − 1/r)
    ⇔ (1 + β) r² − (β + Jp R̂ Ω²) r − R̂² Ω² = 0,

    r = [β + Jp R̂ Ω² + sqrt((β + Jp R̂ Ω²)² + 4 (1 + β) R̂² Ω²)] / (2 (1 + β)).

At Ω = 6.9 (defaults, R̂ = 1) ``r = 6.61`` and ``ω = 1.044``, against the
simulated full annular rub (ê = 0.353, μ = 0.1) with ``r`` between 5.8 and 6.6
and its whirl peak at −1.04: the unbalance adds a forced forward component
of small amplitude around the whirl, which makes the motion quasi-periodic.
The frequency lies below the stiffened backward frequency 1.1077 because
``k(r) < 1 + β`` for finite ``r`` (docs/model.md §3 on R̂: with R̂ = 1 the radius and
so the frequency follow from the zero-slip condition). With ``refine=True`` the
slip ``v_rel = v(μs)`` that the friction law needs to provide ``μs`` is kept
(ramp: ``v = v_min μs/μ0``; tanh: ``v = v0 artanh(μs/μ0)``) and the pair
``(r, ω)`` is solved numerically; the solution exists only if ``μ0`` exceeds
the needed ``μs`` — no backward whirl without friction (docs/model.md §5).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.parameters import RotorParameters


def natural_frequencies(speed, Jp: float, k=1.0):
    """``(ω_FW, ω_BW)`` (positive magnitudes) at spin speeds ``speed`` for stiffness ``k`` (arrays broadcast)."""
    om = np.asarray(speed, dtype=float)
    k = np.asarray(k, dtype=float)
    g = Jp * om
    root = np.sqrt(g * g + 4.0 * k)
    return 0.5 * (root + g), 0.5 * (root - g)


def annular_stiffness(radius, beta: float):
    """``k(r) = 1 + β (1 − 1/r)`` for full annular contact at radius ``r ≥ 1`` (``1`` below contact)."""
    r = np.asarray(radius, dtype=float)
    return 1.0 + beta * np.where(r > 1.0, 1.0 - 1.0 / np.where(r > 1.0, r, 1.0), 0.0)


def campbell(speeds, params: RotorParameters | None = None, radius=None, rolling: bool = False) -> dict:
    """Campbell diagram data, JSON-ready.

    ``{"speeds", "linear": {"forward", "backward"}, "stiffened": {...}}`` with
    positive frequencies; ``radius`` adds ``"annular": {"radius", "stiffness",
    "forward", "backward"}`` for ``k(r)``, and ``rolling=True`` adds
    ``"rolling": {"radius", "frequency"}`` from :func:`zero_slip_whirl` (the key keeps the old name) at every
    speed (``None`` where it has no solution). Only ``Jp``, ``beta`` (and for
    ``rolling`` ``R``, ``zeta``, ``mu``) of ``params`` are used.

        >>> d = campbell([6.9])
        >>> round(d["stiffened"]["backward"][0], 4)
        1.1077
    """
    params = RotorParameters(speed=1.0) if params is None else params
    om = np.atleast_1d(np.asarray(speeds, dtype=float))
    if om.ndim != 1 or not np.all(np.isfinite(om)) or np.any(om < 0.0):
        raise ValueError(f"speeds: got {speeds!r}; allowed: finite numbers >= 0")
    fw, bw = natural_frequencies(om, params.Jp, 1.0)
    sfw, sbw = natural_frequencies(om, params.Jp, 1.0 + params.beta)
    out = {
        "speeds": om.tolist(),
        "linear": {"forward": fw.tolist(), "backward": bw.tolist()},
        "stiffened": {"forward": sfw.tolist(), "backward": sbw.tolist()},
    }
    if radius is not None:
        r = float(radius)
        if not math.isfinite(r) or r < 1.0:
            raise ValueError(f"radius: got {radius!r}; allowed: a finite number >= 1")
        k = float(annular_stiffness(r, params.beta))
        afw, abw = natural_frequencies(om, params.Jp, k)
        out["annular"] = {"radius": r, "stiffness": k, "forward": afw.tolist(), "backward": abw.tolist()}
    if rolling:
        rows = [zero_slip_whirl(params, s) if s > 0.0 else {"radius": None, "frequency": None} for s in om]
        out["rolling"] = {
            "radius": [row["radius"] for row in rows],
            "frequency": [row["frequency"] for row in rows],
        }
    return out


def zero_slip_radius(speed, Jp: float, beta: float, R: float = 1.0):
    """Radius of the zero-mean-slip circular backward whirl (module docstring), vectorised over ``speed``."""
    om = np.asarray(speed, dtype=float)
    b = beta + Jp * R * om * om
    return (b + np.sqrt(b * b + 4.0 * (1.0 + beta) * (R * om) ** 2)) / (2.0 * (1.0 + beta))


def _slip_for(mu_needed: float, params: RotorParameters) -> float:
    """The slip speed at which the friction law gives ``μs = mu_needed`` (inside its band)."""
    q = mu_needed / params.mu
    if params.friction == "tanh":
        return params.v_min * math.atanh(q)
    return params.v_min * q


def zero_slip_whirl(params: RotorParameters, speed: float | None = None, refine: bool = False) -> dict:
    """Predicted zero-mean-slip backward whirl at ``speed`` (default ``params.speed``; module docstring).

    Returns ``{"radius", "frequency", "slip", "friction_needed", "exists"}``:
    ``frequency`` is the positive magnitude ``ω`` of the whirl ``Z = r e^{−iωτ}``
    (the full spectrum shows it at ``−ω``), ``friction_needed`` the
    ``μs = 2ζω/(β(1 − 1/r))`` that balances damping, ``exists`` whether
    ``μ0`` provides it. ``refine=False`` is zero slip (``v_rel = 0``);
    ``refine=True`` keeps the small slip the friction law needs (module
    docstring). Where the refined solution does not exist, radius and
    frequency are ``None``.
    """
    om = float(params.speed if speed is None else speed)
    if not math.isfinite(om) or om <= 0.0:
        raise ValueError(f"speed: got {speed!r}; allowed: a finite number > 0")
    R, beta, jp, zeta = params.R, params.beta, params.Jp, params.zeta
    if beta <= 0.0 or R <= 0.0:
        return {"radius": None, "frequency": None, "slip": None, "friction_needed": None, "exists": False}
    r = float(zero_slip_radius(om, jp, beta, R))
    w = R * om / r
    need = 2.0 * zeta * w / (beta * (1.0 - 1.0 / r))
    exists = params.mu > need
    if not refine:
        return {"radius": r, "frequency": w, "slip": 0.0, "friction_needed": need, "exists": bool(exists)}

    def parts(rr):
        k = float(annular_stiffness(rr, beta))
        ww = float(natural_frequencies(om, jp, k)[1])
        mu_needed = 2.0 * zeta * ww / (beta * (1.0 - 1.0 / rr))
        return ww, mu_needed

    def residual(rr):
        ww, mu_needed = parts(rr)
        return R * om - rr * ww - _slip_for(mu_needed, params)

    from scipy.optimize import brentq  # here: scipy.optimize costs 0.3 s to import, and only this needs it

    none = {"radius": None, "frequency": None, "slip": None, "friction_needed": None, "exists": False}
    big = 1e8
    if params.mu <= 0.0 or parts(big)[1] >= params.mu:
        return none
    # the needed μs falls from +∞ at r = 1; the friction law provides it only beyond r_min
    lo = brentq(lambda rr: parts(rr)[1] - params.mu * (1.0 - 1e-9), 1.0 + 1e-12, big, xtol=1e-14)
    hi = big
    if residual(lo) <= 0.0 or residual(hi) >= 0.0:
        return none
    rr = brentq(residual, lo, hi, xtol=1e-13, rtol=1e-14)
    ww, mu_needed = parts(rr)
    return {
        "radius": float(rr),
        "frequency": ww,
        "slip": float(R * om - rr * ww),
        "friction_needed": mu_needed,
        "exists": True,
    }


#: the names these had while the predictor was called "rolling" (kept: results on disk and callers use them)
rolling_radius = zero_slip_radius
rolling_whirl = zero_slip_whirl

# ---------------------------------------------------------------- any model: the linear part's eigenvalues


def _contact_whirl(model, vector, contact: int) -> tuple[float, float]:
    """Forward and backward whirl amplitudes of an eigenvector's motion at a contact.

    The motion ``Re(v e^{iωt})`` moves the contact point by ``Re(a e^{iωt})``,
    ``Re(b e^{iωt})`` in its plane (``a``, ``b`` from :meth:`Model.observe`,
    which is affine in the state for the displacement); its whirl
    ``x + iy = ½((a + ib) e^{iωt} + (ā + i b̄) e^{−iωt})`` has the forward
    amplitude ``|a + ib|/2`` and the backward ``|ā + i b̄|/2`` for ``ω > 0``.
    """
    n = model.n_states
    states = np.vstack([np.zeros(n), vector.real, vector.imag])
    obs = model.observe(np.zeros(3), states)[contact]
    a = complex(obs.x[1] - obs.x[0], obs.x[2] - obs.x[0])
    b = complex(obs.y[1] - obs.y[0], obs.y[2] - obs.y[0])
    return abs(a + 1j * b), abs(a.conjugate() + 1j * b.conjugate())


def log_decrement(damping_ratio: float) -> float:
    """``δ = 2π ζ / sqrt(1 − ζ²)``: the log of the ratio of successive peaks of a damped mode (``ζ < 1``)."""
    return 2.0 * math.pi * damping_ratio / math.sqrt(1.0 - damping_ratio * damping_ratio)


def _eigen(model, speed: float):
    a = np.asarray(model.linear_state_matrix(float(speed)), dtype=float)
    lam, vec = np.linalg.eig(a)
    tol = 1e-12 * max(1.0, float(np.abs(lam).max()))
    return lam, vec, tol


def model_frequencies(model, speed: float, contact: int = 0) -> list[dict]:
    """The linear part's modes at ``speed``: ``[{"frequency", "damping_ratio", "log_decrement", "whirl"}]``,
    lowest first.

    From the eigenvalues ``λ = σ ± iω`` of :meth:`Model.linear_state_matrix`
    (``ω > 0`` kept once, in rad per model time unit; ``damping_ratio = −σ/|λ|``,
    ``log_decrement = −2πσ/ω``) and the whirl of each mode at contact ``contact``: ``"forward"`` when its
    forward amplitude there is the larger, ``"backward"`` when the backward is,
    ``None`` when the mode does not move the contact or whirls either way (a
    repeated pair of an isotropic rotor without gyroscopic coupling). For the overhung rotor these are the
    roots of ``ω² ∓ Jp Ω ω − 1 = 0`` with damping (``tests/analysis/test_campbell.py``). The real
    eigenvalues (no oscillation) are :func:`model_real_modes`.
    """
    lam, vec, tol = _eigen(model, speed)
    rows = []
    for k in np.nonzero(lam.imag > tol)[0]:
        fw, bw = _contact_whirl(model, vec[:, k], contact)
        tie = abs(fw - bw) <= 1e-6 * max(fw, bw) or max(fw, bw) <= 1e-9 * np.abs(vec[:, k]).max()
        whirl = None if tie else ("forward" if fw > bw else "backward")
        rows.append({"frequency": float(lam[k].imag), "damping_ratio": float(-lam[k].real / abs(lam[k])),
                     "log_decrement": float(-2.0 * math.pi * lam[k].real / lam[k].imag), "whirl": whirl})
    rows.sort(key=lambda row: row["frequency"])
    return rows


def model_real_modes(model, speed: float) -> list[dict]:
    """The real eigenvalues ``λ`` of the linear part at ``speed`` (modes that do not oscillate), most unstable
    first: ``[{"rate": λ, "kind": "diverging" (λ > 0), "overdamped" (λ < 0) or "neutral" (λ = 0)}]``
    (rate in 1 per model time unit). Reported, not dropped: a diverging one makes the linear part unstable."""
    lam, _, tol = _eigen(model, speed)
    out = []
    for v in sorted((float(x.real) for x in lam[np.abs(lam.imag) <= tol]), reverse=True):
        kind = "diverging" if v > tol else ("overdamped" if v < -tol else "neutral")
        out.append({"rate": v, "kind": kind})
    return out


def critical_speeds(model, speeds, rows=None, contact: int = 0, order: float = 1.0) -> list[dict]:
    """Where a mode's damped frequency crosses the ``order``× line ``ω = order·Ω``: ``[{"speed", "frequency",
    "mode", "whirl"}]`` in model units, by speed.

    Along the grid ``speeds`` the ``j``-th lowest frequency ``ω_j(Ω)`` is a continuous curve; a sign change of
    ``ω_j(Ω) − order·Ω`` between two grid speeds brackets a critical, found by Brent's method on the
    eigenvalues themselves (``xtol`` 1e-12 relative), so the grid step sets which criticals are seen, not
    their accuracy. Where the number of oscillating modes changes between two grid speeds (a pair turning
    real), that interval is skipped. ``mode`` is 1-based in order of frequency; ``whirl`` that mode's at the
    critical. For an isotropic disc ``J_t θ'' + Ω J_p G θ' + k θ = 0`` the forward critical is
    ``sqrt(k/(J_t − J_p))`` (``tests/analysis/test_campbell.py``).
    """
    from scipy.optimize import brentq  # here: scipy.optimize costs 0.3 s to import, and only this needs it

    om = np.atleast_1d(np.asarray(speeds, dtype=float))
    rows = [model_frequencies(model, s, contact) for s in om] if rows is None else rows
    found = []
    for i in range(len(om) - 1):
        a, b = rows[i], rows[i + 1]
        if len(a) != len(b) or om[i + 1] == om[i]:
            continue
        for j in range(len(a)):
            ga, gb = a[j]["frequency"] - order * om[i], b[j]["frequency"] - order * om[i + 1]
            if ga == 0.0 and i > 0:
                continue  # counted at the end of the previous interval
            if ga * gb > 0.0 or (gb == 0.0 and ga == 0.0):
                continue

            def g(s, j=j, n=len(a)):
                r = model_frequencies(model, s, contact)
                return (r[j]["frequency"] if len(r) == n else math.nan) - order * s

            if ga == 0.0:
                s = float(om[i])
            elif gb == 0.0:
                s = float(om[i + 1])
            else:
                try:
                    s = float(brentq(g, float(om[i]), float(om[i + 1]), xtol=1e-12 * max(1.0, abs(om[i + 1])),
                                     rtol=4.0 * np.finfo(float).eps))
                except (ValueError, RuntimeError):  # the mode count changed inside: the grid's interpolation
                    s = float(om[i] - ga * (om[i + 1] - om[i]) / (gb - ga))
            at = model_frequencies(model, s, contact)
            mode = at[j] if len(at) == len(a) else a[j]
            found.append({"speed": s, "frequency": mode["frequency"], "mode": j + 1, "whirl": mode["whirl"],
                          "damping_ratio": mode["damping_ratio"]})
    found.sort(key=lambda c: c["speed"])
    return found


def model_campbell(model, speeds, contact: int = 0) -> dict:
    """Campbell data of any model's linear part: ``{"speeds", "modes": [[{...} per mode] per speed],
    "real": [[{...} per real eigenvalue] per speed], "critical_speeds": [...]}`` (:func:`model_frequencies`,
    :func:`model_real_modes`, :func:`critical_speeds` of the 1× line), model units."""
    om = np.atleast_1d(np.asarray(speeds, dtype=float))
    if om.ndim != 1 or not np.all(np.isfinite(om)) or np.any(om < 0.0):
        raise ValueError(f"speeds: got {speeds!r}; allowed: finite numbers >= 0")
    modes = [model_frequencies(model, s, contact) for s in om]
    return {"speeds": om.tolist(), "modes": modes, "real": [model_real_modes(model, s) for s in om],
            "critical_speeds": critical_speeds(model, om, modes, contact)}


def model_campbell_si(result: dict, scales) -> dict:
    """The SI view of :func:`model_campbell` for a model with ``scales``: speeds in rpm, frequencies in Hz,
    real eigenvalues in 1/s (``Ω[rpm] = Ω·60/(2π T)``, ``f[Hz] = ω/(2π T)``, ``λ[1/s] = λ/T``)."""
    T = float(scales.time_s)
    rpm, hz = 60.0 / (2.0 * math.pi * T), 1.0 / (2.0 * math.pi * T)
    return {
        "speeds_rpm": [s * rpm for s in result["speeds"]],
        "frequency_hz": [[m["frequency"] * hz for m in row] for row in result["modes"]],
        "real_per_s": [[r["rate"] / T for r in row] for row in result["real"]],
        "critical_speeds": [{"speed_rpm": c["speed"] * rpm, "frequency_hz": c["frequency"] * hz, "mode": c["mode"],
                             "whirl": c["whirl"]} for c in result["critical_speeds"]],
    }


__all__ = ["natural_frequencies", "annular_stiffness", "campbell", "critical_speeds", "log_decrement",
           "model_campbell", "model_campbell_si", "model_frequencies", "model_real_modes",
           "rolling_radius", "rolling_whirl", "zero_slip_radius", "zero_slip_whirl"]
