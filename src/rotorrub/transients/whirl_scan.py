"""The existence scan of the backward whirl: runs from each dry-whip seed over a speed grid (docs/dry-whip.md).

For rotors whose backward whirl is quasi-periodic in every frame (anisotropic
bearings), no periodic orbit exists to continue. The scan answers the
question a branch would: at each speed of the grid, each family of
:func:`rotorrub.analysis.dry_whip.families` (default: those that can roll with
the model's μ) gives a seed (:func:`~rotorrub.analysis.dry_whip.seed_state`),
and a run from it goes on until it has settled.

**Settled** (:func:`settle_run`): the run is integrated ``first`` forcing
periods, then ``block`` periods at a time from its last state (exact at
constant speed: the last state lies on the stroboscopic section, as in
:mod:`rotorrub.analysis.settle`); after each block the last ``block`` periods
are classified at the contact (:func:`rotorrub.analysis.motion.classify_motion`)
and compared with the block before. The run has settled when both blocks have
the same motion class, their ``r_min`` and ``r_max`` agree within
``tol · max(r_max, clearance)`` and their mean whirl speeds within
``tol · max(|ψ̄|, 10⁻³ Ω)``, and the window is not drifting
(:func:`rotorrub.analysis.motion.periodicity_details`: not ``unsettled``).
A run that has not settled by ``max_periods`` is reported with its last
class and ``settled = false``.

**Classes** of the end state at the contact: ``backward_rolling`` /
``backward_slipping`` (full annular contact whirling against the spin; rolling
when the slip stays inside the friction band for most samples in contact),
``forward_rub`` (full annular contact with the spin), ``bouncing`` (partial
contact), ``no_contact``, ``failed`` (the integration failed). The backward
whirl *exists and persists* at a speed where a run from a seed ends settled
in ``backward_*``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..analysis import dry_whip as dw
from ..analysis.motion import classify_motion, periodicity_details
from ..model.parameters import ParameterError, SimulationSettings
from ..solver.simulate import run_point
from ..vocabulary import Periodicity

CLASSES = ("backward_rolling", "backward_slipping", "forward_rub", "bouncing", "no_contact", "failed")


@dataclass(frozen=True)
class ScanSettings:
    """How long a run goes (forcing periods) and when it has settled (module docstring)."""

    first: int = 100
    block: int = 50
    max_periods: int = 600
    tol: float = 0.02
    samples_per_period: int = 64
    rtol: float = 1e-8
    atol: float = 1e-10

    def __post_init__(self):
        for name in ("first", "block", "max_periods", "samples_per_period"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ParameterError(name, f"got {v!r}; allowed: an integer >= 1")
        if self.max_periods < self.first + self.block:
            raise ParameterError("max_periods", f"got {self.max_periods}; allowed: >= first + block "
                                 f"({self.first + self.block})")
        if not (math.isfinite(self.tol) and 0.0 < self.tol < 1.0):
            raise ParameterError("tol", f"got {self.tol!r}; allowed: a number in (0, 1)")

    def simulation(self, periods: int) -> SimulationSettings:
        return SimulationSettings(periods=periods, keep=self.block, samples_per_period=self.samples_per_period,
                                  rtol=self.rtol, atol=self.atol)


def end_class(motion: dict) -> str:
    """The scan's class of a :func:`~rotorrub.analysis.motion.classify_motion` result (module docstring)."""
    label = motion.get("motion")
    if label is None:
        return "failed"
    if label == "full_rub_backward":
        return "backward_rolling" if motion.get("backward_kind") == "rolling" else "backward_slipping"
    return {"full_rub_forward": "forward_rub"}.get(label, label)


def _same(a: dict, b: dict, clearance: float, speed: float, tol: float) -> bool:
    if a["motion"] != b["motion"] or a["motion"] is None:
        return False
    size = tol * max(a["r_max"], b["r_max"], clearance)
    if abs(a["r_min"] - b["r_min"]) > size or abs(a["r_max"] - b["r_max"]) > size:
        return False
    wa, wb = a["whirl_speed"], b["whirl_speed"]
    if wa is None or wb is None:
        return wa is wb
    return abs(wa - wb) <= tol * max(abs(wa), abs(wb), 1e-3 * speed)


def settle_run(model, x0, settings: ScanSettings = ScanSettings(), contact: int = 0):
    """``(response, periods, settled)``: ``model`` run from ``x0`` until settled (module docstring)."""
    clearance = float(model.contacts[contact].clearance)
    response = run_point(model, settings.simulation(settings.first), x0)
    done = settings.first
    before = classify_motion(response, contact=contact) if response.ok else None
    while response.ok and done + settings.block <= settings.max_periods:
        nxt = run_point(model, settings.simulation(settings.block), response.final_state)
        done += settings.block
        if not nxt.ok:
            return nxt, done, False
        now = classify_motion(nxt, contact=contact)
        drifting = periodicity_details(nxt)["periodicity"] == Periodicity.UNSETTLED.label()
        response = nxt
        if _same(before, now, clearance, model.speed, settings.tol) and not drifting:
            return response, done, True
        before = now
    return response, done, False


def end_state(model, response, contact: int = 0, scales=None) -> dict:
    """What a settled run ended on at the contact: class, whirl, radius, penetration, force, slip (model units, SI)."""
    out = {"class": "failed", "motion": None, "status": response.status}
    if not response.ok:
        return out
    motion = classify_motion(response, contact=contact)
    obs = response.contacts()[contact]
    clearance = float(model.contacts[contact].clearance)
    r = obs.r
    ws = motion["whirl_speed"]
    out.update({
        "class": end_class(motion), "motion": motion["motion"], "backward_kind": motion["backward_kind"],
        "whirl_frequency": ws, "r_min": motion["r_min"], "r_max": motion["r_max"],
        "penetration_mean": float(np.mean(np.maximum(r - clearance, 0.0))),
        "penetration_max": float(max(motion["r_max"] - clearance, 0.0)),
        "force_mean": float(np.mean(obs.normal_force)), "force_max": float(np.max(obs.normal_force)),
        "contact_share": motion["contact_fraction"], "rolling_share": motion["rolling_share"],
        "mean_slip": motion["mean_slip"],
        "slip_rms": float(np.sqrt(np.mean(obs.slip_speed[r > clearance] ** 2))) if np.any(r > clearance) else None,
    })
    if scales is not None:
        L, T, F = scales.length_m, scales.time_s, scales.force_N
        um = 1e6 * L

        def conv(v, k):
            return None if v is None else v * k

        out.update({
            "whirl_frequency_hz": conv(ws, 1.0 / (2.0 * math.pi * T)), "r_min_um": conv(motion["r_min"], um),
            "r_max_um": conv(motion["r_max"], um), "penetration_mean_um": out["penetration_mean"] * um,
            "penetration_max_um": out["penetration_max"] * um, "force_mean_N": out["force_mean"] * F,
            "force_max_N": out["force_max"] * F, "mean_slip_m_s": conv(motion["mean_slip"], L / T),
            "slip_rms_m_s": conv(out["slip_rms"], L / T),
        })
    return out


def _family_row(f: dw.Family, scales) -> dict:
    row = {"number": f.number, "frequency": f.frequency, "radius": f.radius, "normal_force": f.normal_force,
           "mu_needed": f.mu_needed, "mu": f.mu, "rolls": f.rolls, "ellipticity": f.ellipticity}
    if scales is not None:
        row.update(frequency_hz=f.frequency / (2.0 * math.pi * scales.time_s),
                   radius_um=f.radius * scales.length_m * 1e6, normal_force_N=f.normal_force * scales.force_N)
    return row


def existence_scan(model, speeds, families="rolling", settings: ScanSettings = ScanSettings(), contact: int = 0,
                   scales=None, from_rest: bool = False, progress: Callable[[dict], None] | None = None) -> dict:
    """Run from the dry-whip seeds at each of ``speeds`` (model units) until settled; JSON-ready (module docstring).

    ``families``: ``"rolling"`` (those with ``|μ_needed| ≤ μ``), ``"all"``, or
    a sequence of family numbers. ``from_rest``: also run from the model's
    default state at each speed, for comparison. ``scales`` overrides the
    model's SI scales (the overhung rotor with a machine). ``progress`` is
    called with each row as it is done. Returns ``{"rows": [...], "summary":
    {...}}``; each row has ``speed`` (and ``speed_rpm``), ``start`` (the seed's
    family, or ``"rest"``), ``periods``, ``settled`` and the :func:`end_state`.
    """
    speeds = [float(s) for s in np.atleast_1d(np.asarray(speeds, dtype=float))]
    if not speeds or not all(math.isfinite(s) and s > 0.0 for s in speeds):
        raise ParameterError("speeds", f"got {speeds!r}; allowed: finite speeds > 0")
    if not (families in ("rolling", "all") or (isinstance(families, (list, tuple))
                                               and all(isinstance(k, int) and k >= 1 for k in families))):
        raise ParameterError("families", f"got {families!r}; allowed: 'rolling', 'all' or family numbers >= 1")
    sc = scales if scales is not None else getattr(model, "scales", None)
    rows = []
    for speed in speeds:
        m = model.replace(speed=speed)
        ports = dw.contact_ports(m, speed, contact)
        found = dw.families(m, speed, contact, ports)
        if families == "rolling":
            chosen = [f for f in found if f.rolls]
        elif families == "all":
            chosen = list(found)
        else:
            chosen = [f for f in found if f.number in families]
        starts = [(f, dw.seed_state(ports, f)) for f in chosen]
        if from_rest:
            starts.append((None, None))
        base = {"speed": speed, "families_found": len(found), "families_rolling": sum(f.rolls for f in found)}
        if sc is not None:
            base["speed_rpm"] = speed / sc.time_s * 60.0 / (2.0 * math.pi)
        if not starts:
            row = {**base, "start": None, "family": None, "periods": 0, "settled": None,
                   "end": {"class": None, "motion": None, "status": "no seed: no family "
                           + ("rolls" if found else "found")}}
            rows.append(row)
            if progress is not None:
                progress(row)
            continue
        for fam, x0 in starts:
            response, periods, settled = settle_run(m, x0, settings, contact)
            row = {**base, "start": "rest" if fam is None else f"family {fam.number}",
                   "family": None if fam is None else _family_row(fam, sc), "periods": periods, "settled": settled,
                   "end": end_state(m, response, contact, sc)}
            rows.append(row)
            if progress is not None:
                progress(row)
    return {"model": model.name, "contact": model.contacts[contact].name, "mu": float(ports.mu),
            "clearance": float(ports.clearance), "criterion": _criterion(settings), "rows": rows,
            "summary": summary(rows)}


def _criterion(s: ScanSettings) -> str:
    return (f"{s.first} periods, then blocks of {s.block} until two blocks agree (motion class, r_min and r_max "
            f"within {s.tol:g} of max(r_max, clearance), mean whirl speed within {s.tol:g}) and the last is not "
            f"drifting; at most {s.max_periods} periods")


def summary(rows: list[dict]) -> dict:
    """Where the backward whirl exists and persists: the speeds (and rpm) of settled backward end states, and its kind.

    ``backward_speeds`` (any start), ``rolling_speeds`` / ``slipping_speeds``
    (a start ended so), and ``by_start``: per start (``"family 3"``,
    ``"rest"``) the speeds where it ended settled in a backward whirl, and how.
    """
    hits = [r for r in rows if r.get("settled") and str(r["end"].get("class", "")).startswith("backward")]
    out = {"backward_speeds": sorted({r["speed"] for r in hits}),
           "rolling_speeds": sorted({r["speed"] for r in hits if r["end"]["class"] == "backward_rolling"}),
           "slipping_speeds": sorted({r["speed"] for r in hits if r["end"]["class"] == "backward_slipping"}),
           "by_start": {}}
    rpm = {r["speed"]: r["speed_rpm"] for r in rows if "speed_rpm" in r}
    for r in hits:
        entry = out["by_start"].setdefault(r["start"], {"speeds": [], "classes": []})
        entry["speeds"].append(r["speed"])
        entry["classes"].append(r["end"]["class"])
        if rpm:
            entry.setdefault("rpm", []).append(rpm[r["speed"]])
    if rpm:
        for key in ("backward", "rolling", "slipping"):
            out[f"{key}_rpm"] = [rpm[s] for s in out[f"{key}_speeds"]]
    return out


__all__ = ["CLASSES", "ScanSettings", "end_class", "end_state", "existence_scan", "settle_run", "summary"]
