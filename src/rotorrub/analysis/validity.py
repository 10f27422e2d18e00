"""Whether a result lies where the contact model vouches for it, and what it says at the probes.

One rule for every model (docs/models.md, "Validity"): at each contact the
largest penetration over the kept window,

    p_max = max_t (r(t) − δ),   r = |rotor − stator centre| at the contact, δ its clearance,

is compared with the contact's ``max_penetration`` (:attr:`rotorrub.model.interface.Contact.penetration_limit`;
default one clearance for models, 4 clearances for the built-in rotor, i.e. its r ≤ 5 of docs/model.md §3.4).
Beyond it the result is *outside the contact model's validity*: a linear (or
Hertz) stator law pushed many clearances deep says nothing about a real
stator. The largest normal force ``max N(t)`` is reported beside it (for a
linear law ``k_s p_max`` where the contact has no damping).

:func:`contact_extremes` gives the numbers per contact (model units),
:func:`verdict` the one ``validity`` entry of a report, :func:`probe_reports`
the displacement at a model's ``[[probe]]`` nodes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..vocabulary import finite_or_none
from .spectrum import find_peaks, signal_spectrum

#: the words every summary, report and figure uses for a result beyond the rule
OUTSIDE = "outside the contact model's validity"
#: the rule, as the reports state it
RULE = ("largest penetration r - clearance at each contact <= its max_penetration (default one clearance; "
        "the built-in rotor: 4 clearances, r <= 5)")


def contact_extremes(model, observables) -> list[dict[str, Any]]:
    """Per contact: ``penetration`` p_max and ``limit`` (model length), ``clearances`` p_max/δ, ``force`` max N
    (model force) and ``outside`` (p_max > limit), from the contact's observables over the kept window."""
    out = []
    for spec, obs in zip(model.contacts, observables):
        pen = max(float(np.max(obs.r)) - spec.clearance, 0.0)
        limit = spec.penetration_limit
        out.append({"penetration": pen, "clearances": pen / spec.clearance, "limit": limit,
                    "limit_clearances": limit / spec.clearance, "force": float(np.max(obs.normal_force)),
                    "outside": bool(pen > limit)})
    return out


def verdict(model, extremes: list[dict[str, Any]]) -> dict[str, Any]:
    """The report's ``validity``: ``status`` ``"inside"`` or ``"outside"``, the ``reason`` (each contact beyond
    the rule, in µm where the model has SI scales) and the ``rule``."""
    sc = model.scales
    um = None if sc is None else sc.length_m * 1e6
    reasons = []
    for spec, e in zip(model.contacts, extremes):
        if not e["outside"]:
            continue
        if um is None:
            amount = f"penetration {e['penetration']:.4g}"
            limit = f"max_penetration {e['limit']:.4g}"
        else:
            amount = f"penetration {e['penetration'] * um:.4g} µm"
            limit = f"max_penetration {e['limit'] * um:.4g} µm"
        reasons.append(f"contact {spec.name}: {amount} = {_clearances(e['clearances'])} > {limit} "
                       f"({_clearances(e['limit_clearances'])})")
    if not reasons:
        return {"status": "inside", "reason": None, "rule": RULE}
    return {"status": "outside", "reason": OUTSIDE + ": " + "; ".join(reasons), "rule": RULE}


def _clearances(n: float) -> str:
    return f"{n:.3g} clearance" + ("" if f"{n:.3g}" == "1" else "s")


def probe_reports(response, n_peaks: int = 8) -> list[dict[str, Any]]:
    """Per ``[[probe]]`` of the model: ``name``, ``r_min``, ``r_max`` and ``peaks`` of the whirl ``x + iy`` there,
    in SI (m, Hz signed) where the model has scales, else model units."""
    model = response.model
    sc = model.scales
    length = sc.length_m if sc is not None else 1.0
    hz = 1.0 / (2.0 * np.pi * sc.time_s) if sc is not None else 1.0
    out = []
    for p in model.probe(response.t, response.y):
        r = p.r
        spec = signal_spectrum(response.t, p.x + 1j * p.y, one_sided=False, coordinate="Z")
        out.append({"name": p.name, "r_min": finite_or_none(float(r.min()) * length),
                    "r_max": finite_or_none(float(r.max()) * length),
                    "peaks": [{"frequency": float(pk["frequency"]) * hz, "amplitude": float(pk["amplitude"]) * length}
                              for pk in find_peaks(spec, n=n_peaks)]})
    return out


def bearing_reports(response) -> list[dict[str, Any]]:
    """Per bearing or seal of a ROSS model (:meth:`~rotorrub.model.ndof_rotor.NDofRotor.bearing_loads`): ``name``,
    ``load_max`` and ``load_mean`` of ``|F| = |(Fx, Fy)|`` [N] over the kept window."""
    loads = getattr(response.model, "bearing_loads", None)
    if loads is None:
        return []
    out = []
    for name, fx, fy in loads(response.t, response.y):
        f = np.hypot(fx, fy)
        out.append({"name": name, "load_max": finite_or_none(float(f.max())), "load_mean": finite_or_none(float(f.mean()))})
    return out


__all__ = ["OUTSIDE", "RULE", "bearing_reports", "contact_extremes", "probe_reports", "verdict"]
