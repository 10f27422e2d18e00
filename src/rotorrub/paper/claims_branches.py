"""Claims answered by continuation (issue 10): where synchronous full rub and backward whirl exist and are stable.

Each function returns one claims row (the keys of :mod:`rotorrub.paper.claims`:
``id, statement, paper, ours, verdict, note`` and ``data``). The inputs are the
paper's branch set (:func:`rotorrub.paper.branches.paper_branch_set`) and the
stored sweeps ``fig5`` / ``fig8`` (from rest), ``run_down`` / ``run_up``
(continued down / up the speed, μ = 0.1). Every interval is read off the
branch: consecutive stable points of the given motion
(:func:`rotorrub.continuation.summary.intervals`), with the located special
points (contact, fold, grazing) that bound it. Each row also checks the
branches against the sweeps: every sweep point of that motion must lie on the
stable interval (to within the sweep's speed step), and the lower end of the
stable backward whirl must agree, within the step, with the lowest speed at
which the continued-down sweep is still in full-annular backward whirl.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..continuation.summary import intervals
from ..vocabulary import Motion, PointStatus, Verdict

ES = (0.353, 0.494)
STRATEGIES = (("from rest", None), ("continued down", "run_down"), ("continued up", "run_up"))


def _row(cid, statement, paper, ours, outcome: tuple[Verdict, str], note="", data=None) -> dict[str, Any]:
    verdict, reason = outcome
    row = {"id": cid, "statement": statement, "paper": paper, "ours": ours, "verdict": verdict.value,
           "reason": reason, "note": note,
           "depends_on": "nothing: a branch is a solution and its stability, whatever the start of a run"}
    if data is not None:
        row["data"] = data
    return row


def _differs(reason: str) -> tuple[Verdict, str]:
    return Verdict.DIFFERS, reason


AGREES = (Verdict.AGREES, "")


def _branch(branch_set, name: str, e: float, mu: float):
    found = branch_set.select(continuation=name, e=e, mu=mu)
    return found[0] if found else None


def sweep_speeds(ds, motion: Motion, e: float, mu: float) -> tuple[np.ndarray, float] | None:
    """The speeds at which a stored speed sweep at ``(e, mu)`` has ``motion`` (valid points), and its speed step.

    ``None`` when the sweep does not hold ``(e, mu)`` (neither swept nor fixed there).
    """
    sub = ds
    for name, value in (("e", e), ("mu", mu)):
        if name in sub.dims:
            values = np.asarray(sub[name].values, dtype=float)
            if not np.any(np.isclose(values, value, rtol=0, atol=1e-9)):
                return None
            sub = sub.sel({name: value}, method="nearest")
        else:
            fixed = (sub.attrs.get("parameters") or {}).get(name)
            if fixed is None or abs(float(fixed) - value) > 1e-9:
                return None
    meanings = np.asarray(sub["motion"].attrs["flag_meanings"].split(), dtype=object)
    names = sub["motion"].copy(data=meanings[np.asarray(sub["motion"].values, dtype=int)])
    hit = (names == motion.label) & sub["done"] & (sub["status"] == int(PointStatus.OK))
    rest = [d for d in hit.dims if d != "speed"]  # several starts per point: a speed counts when any start has it
    hit = np.asarray((hit.any(dim=rest) if rest else hit).values, dtype=bool)
    speeds = np.asarray(sub["speed"].values, dtype=float)
    step = float(np.min(np.abs(np.diff(np.sort(speeds))))) if speeds.size > 1 else 0.0
    return np.sort(speeds[hit]), step


def _fmt_intervals(iv: list[tuple[float, float]]) -> str:
    return ", ".join(f"{a:.4f}–{b:.4f}" for a, b in iv) or "none"


def _fmt_speeds(s: np.ndarray) -> str:
    return "none" if s.size == 0 else f"{s.min():.2f}–{s.max():.2f} ({s.size} points)"


def _inside(speeds: np.ndarray, iv: list[tuple[float, float]], step: float) -> np.ndarray:
    """The sweep speeds that lie outside every interval widened by one step."""
    if speeds.size == 0:
        return speeds
    inside = np.zeros(speeds.shape, dtype=bool)
    for a, b in iv:
        inside |= (speeds >= a - step - 1e-9) & (speeds <= b + step + 1e-9)
    return speeds[~inside]


def _specials(branch, kinds) -> str:
    return ", ".join(f"{s.type} {s.value:.4f}" for s in branch.special if s.type in kinds) or "none"


def _sweeps(datasets: dict[str, Any], fig: str) -> dict[str, Any]:
    return {label: datasets[key or fig] for label, key in STRATEGIES if (key or fig) in datasets}


def synchronous_full_rub(branch_set, datasets: dict[str, Any]) -> dict:
    """Synchronous full annular rub: stable from contact to its fold without friction, never stable with it."""
    data, ours, outside = {}, [], []
    for e, fig in zip(ES, ("fig5", "fig8")):
        for mu in (0.0, 0.1):
            b = _branch(branch_set, "synchronous", e, mu)
            if b is None or not b.points:
                return _row("branch-sync-full-rub", "synchronous full annular rub: existence and stability intervals",
                            "no interval stated", "no synchronous branch", _differs(f"no branch for ê = {e}, μ = {mu}"))
            iv = intervals(b, Motion.FULL_RUB_FORWARD, True)
            exists = intervals(b, Motion.FULL_RUB_FORWARD, None)
            found = {}
            for label, ds in _sweeps(datasets, fig).items():
                got = sweep_speeds(ds, Motion.FULL_RUB_FORWARD, e, mu)
                if got is None:
                    continue
                speeds, step = got
                bad = _inside(speeds, iv, step)
                found[label] = {"speeds": speeds.tolist(), "step": step, "outside_stable": bad.tolist()}
                if bad.size:
                    outside.append(f"ê = {e}, μ = {mu}, {label}: {_fmt_speeds(bad)}")
            data[f"e={e},mu={mu}"] = {"stable": iv, "exists": exists, "special": _specials(b, ("contact", "fold")),
                                      "sweeps": found}
            ours.append(f"ê = {e}, μ = {mu:g}: exists {_fmt_intervals(exists)}, stable {_fmt_intervals(iv)} "
                        f"({_specials(b, ('contact', 'fold'))})")
    friction_stable = [k for k, v in data.items() if k.endswith("mu=0.1") and v["stable"]]
    verdict = AGREES
    if outside:
        verdict = _differs("sweep points in synchronous full rub where the branch is not stable: " + "; ".join(outside))
    elif friction_stable:
        verdict = _differs("a stable synchronous full rub with friction: " + ", ".join(friction_stable))
    return _row(
        "branch-sync-full-rub",
        "synchronous full annular rub (forward, r > 1) over Ω 0.5–8: stable without friction from contact to its "
        "fold, never stable with friction (μ = 0.1), and the sweeps find it only where it is stable",
        "no interval stated; the μ = 0 diagrams of Figs. 5/8 jump at the resonance",
        "; ".join(ours),
        verdict,
        "Equilibrium branch of the rotating frame by pseudo-arclength continuation; stability from the eigenvalues "
        "of its Jacobian. With friction the branch goes unstable where it first touches the stator (the Jacobian "
        "jumps at r = 1), so every run that reaches contact leaves it. Agreement means: no sweep point "
        "(from rest, continued down or up) is in synchronous full rub outside the stable interval widened by the "
        "sweep's speed step.",
        data,
    )


def backward_whirl(branch_set, datasets: dict[str, Any], e: float, paper: str, paper_low: float) -> dict:
    """The stable full-annular backward whirl at μ = 0.1: its interval against the paper's onset and the sweeps."""
    cid = f"branch-bw-{e}"
    fig = "fig5" if e == ES[0] else "fig8"
    statement = (f"with friction (μ = 0.1), ê = {e}: where full-annular backward whirl exists and is stable "
                 f"(the paper: {paper})")
    b = _branch(branch_set, "backward_whirl", e, 0.1)
    if b is None or not b.points:
        reason = "no branch" if b is None else f"the branch did not start: {b.reason}"
        return _row(cid, statement, paper, reason, _differs(reason))
    iv = intervals(b, Motion.FULL_RUB_BACKWARD, True)
    low = min((a for a, _ in iv), default=None)
    grazing = [s.value for s in b.special if s.type == "grazing"]
    found, outside, lines = {}, [], []
    for label, ds in _sweeps(datasets, fig).items():
        got = sweep_speeds(ds, Motion.FULL_RUB_BACKWARD, e, 0.1)
        if got is None:
            continue
        speeds, step = got
        bad = _inside(speeds, iv, step)
        found[label] = {"speeds_min": float(speeds.min()) if speeds.size else None, "count": int(speeds.size),
                        "step": step, "outside_stable": bad.tolist()}
        lines.append(f"{label}: {_fmt_speeds(speeds)}")
        if bad.size:
            outside.append(f"{label}: {_fmt_speeds(bad)}")
    ours = (f"branch: stable {_fmt_intervals(iv)}" + (f", grazing (r_min → 1) at {grazing[0]:.4f}" if grazing else "")
            + "; sweeps in backward whirl: " + ("; ".join(lines) or "none"))
    consistency = []
    down = found.get("continued down")
    if down and down["speeds_min"] is not None and low is not None:
        gap = abs(down["speeds_min"] - low)
        consistency.append(f"the continued-down sweep is last in backward whirl at Ω = {down['speeds_min']:.2f}, "
                           f"{gap:.3f} from the branch's lower end {low:.4f} (step {down['step']:g})")
        if gap > down["step"] + 1e-9:
            outside.append(f"the continued-down sweep leaves backward whirl at {down['speeds_min']:.2f}, more than a "
                           f"step from the branch's end {low:.4f}")
    if outside:
        verdict = _differs("the sweeps and the branch disagree: " + "; ".join(outside))
    elif low is None:
        verdict = _differs("no stable full-annular backward whirl on the branch")
    elif low < paper_low - 0.5:
        verdict = _differs(f"the backward whirl exists and is stable down to Ω = {low:.2f}, far below the paper's "
                           f"{paper_low:g}; the paper's onset is where its runs reach it, not where it exists")
    else:
        verdict = AGREES
    return _row(cid, statement, paper, ours, verdict,
                "Periodic-orbit branch of the rotating frame (shooting, Floquet multipliers), continued down from the "
                "orbit a run from rest at Ω = 8 lands on. Which speeds a sweep finds in backward whirl depends on its "
                "start (the paper does not state its starts); the branch says where the solution exists and is "
                "stable. " + "; ".join(consistency),
                {"stable": iv, "lower_end": low, "grazing": grazing, "special": _specials(b, ("grazing", "fold")),
                 "sweeps": found})


def no_backward_whirl_without_friction(branch_set) -> dict:
    """Without friction no backward-whirl branch starts (the run from rest at Ω = 8 is synchronous; no Hopf point)."""
    parts, bad, data = [], [], {}
    for e in ES:
        bw = _branch(branch_set, "backward_whirl", e, 0.0)
        sync = _branch(branch_set, "synchronous", e, 0.0)
        hopf = [s.value for s in (sync.special if sync else []) if s.type == "hopf"]
        stable_bw = intervals(bw, Motion.FULL_RUB_BACKWARD, True) if bw is not None and bw.points else []
        data[f"e={e}"] = {"orbit_status": None if bw is None else bw.status, "orbit_reason": None if bw is None else bw.reason,
                          "hopf": hopf, "stable_backward_whirl": stable_bw}
        parts.append(f"ê = {e}: orbit start {'missing' if bw is None else bw.status}"
                     + (f" ({bw.reason})" if bw is not None and bw.status == 'failed' else "")
                     + f"; Hopf points on the synchronous branch: {', '.join(f'{h:.4f}' for h in hopf) or 'none'}")
        if stable_bw or hopf:
            bad.append(f"ê = {e}: " + (f"stable backward whirl {_fmt_intervals(stable_bw)}" if stable_bw else
                                       f"Hopf points {hopf}"))
    verdict = _differs("; ".join(bad)) if bad else AGREES
    return _row("branch-no-bw-without-friction",
                "without friction (μ = 0), ê = 0.353 and 0.494, Ω 0.5–8: no backward-whirl branch",
                "no backward whirl without friction", "; ".join(parts), verdict,
                "Continuation finds the branches connected to its starts: the run from rest at Ω = 8 and the Hopf "
                "points of the synchronous branch. A backward-whirl branch connected to neither is not excluded.",
                data)


def branch_claims(branch_set, datasets: dict[str, Any]) -> list[dict]:
    """Every branch claim, in report order."""
    return [
        synchronous_full_rub(branch_set, datasets),
        backward_whirl(branch_set, datasets, 0.353, "above Ω ≈ 6", 6.0),
        backward_whirl(branch_set, datasets, 0.494, "from Ω ≈ 3.78; all above 5.24", 3.78),
        no_backward_whirl_without_friction(branch_set),
    ]


CLAIM_IDS = ("branch-sync-full-rub", "branch-bw-0.353", "branch-bw-0.494", "branch-no-bw-without-friction")

__all__ = ["branch_claims", "synchronous_full_rub", "backward_whirl", "no_backward_whirl_without_friction",
           "sweep_speeds", "CLAIM_IDS"]
