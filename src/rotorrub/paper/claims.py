"""The paper's quantitative statements (docs/model.md §4–5), each checked against our results.

Every check returns one row: the statement, the paper's value, ours, how it
was measured, a ``verdict`` (a :class:`rotorrub.vocabulary.Verdict` value:
``agrees``, ``agrees within FFT resolution``, ``agrees in part``, ``differs``)
and, apart, its ``reason`` (why it differs, which part agrees, or how an
agreement was reached); :func:`verdict_text` writes the two for a reader.
A statement that rests on a choice the paper does not state (the initial
state of its runs) says so in ``depends_on`` and shows the result for each
choice we ran (from rest, and continued down / up the sweep).

Inputs are the stored study datasets (:mod:`rotorrub.study.store` layout) and the
analysed operating points of Figs. 6 and 9 (:meth:`rotorrub.analysis.pipeline.PointResult.to_dict`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..analysis.campbell import natural_frequencies
from ..model.parameters import RotorParameters
from ..vocabulary import Motion, PointStatus, Verdict

#: the paper's FFT window in forcing periods (Figs. 6 and 9): its bin width is the resolution of the FFT claims
PAPER_WINDOW = 200

#: an outcome: the verdict and, apart, its reason
Outcome = tuple[Verdict, str]
AGREES: Outcome = (Verdict.AGREES, "")
AGREES_FFT: Outcome = (Verdict.AGREES_FFT, "")


def differs(reason: str) -> Outcome:
    return Verdict.DIFFERS, reason


def verdict_text(row: dict) -> str:
    """The verdict of a claim row with its reason, as a reader sees it (``"differs: <reason>"``)."""
    return Verdict(row["verdict"]).text(row.get("reason", ""))


def verdict_counts(rows: list[dict]) -> dict[str, int]:
    """How many claims have each verdict, in the order of :class:`Verdict`."""
    counts = {v.value: sum(1 for r in rows if r["verdict"] == v.value) for v in Verdict}
    return {k: n for k, n in counts.items() if n}


def _row(cid, statement, paper, ours, outcome: Outcome, note="", depends_on=None, data=None) -> dict[str, Any]:
    verdict, reason = outcome
    row = {"id": cid, "statement": statement, "paper": paper, "ours": ours, "verdict": verdict.value,
           "reason": reason, "note": note}
    if depends_on:
        row["depends_on"] = depends_on
    if data is not None:
        row["data"] = data
    return row


def motion_names(ds) -> np.ndarray:
    """The stored motion codes decoded to their labels (:class:`rotorrub.vocabulary.Motion`)."""
    return Motion.decode(ds["motion"].values)


def _valid(ds) -> np.ndarray:
    return np.asarray(ds["done"].values, dtype=bool) & (np.asarray(ds["status"].values) == PointStatus.OK)


def backward_speeds(ds, **select) -> np.ndarray:
    """Speeds of a (1-D after ``select``) speed sweep whose motion is full-rub backward whirl."""
    sub = ds.sel(**select) if select else ds
    names = motion_names(sub)
    ok = _valid(sub)
    speeds = np.asarray(sub["speed"].values)
    return np.sort(speeds[(names == "full_rub_backward") & ok])


def _fmt_speeds(s: np.ndarray) -> str:
    if s.size == 0:
        return "none"
    return f"{s.min():.2f}–{s.max():.2f} ({s.size} points)"


# ---------------------------------------------------------------- closed forms


def campbell_claims(params: RotorParameters) -> list[dict]:
    rows = []
    fw, bw = natural_frequencies(6.9, params.Jp, 1.0)
    ok = abs(float(fw) - 1.61) <= 0.005 and abs(float(bw) - 0.62) <= 0.005
    rows.append(_row("campbell-linear-6.9", "natural frequencies of the linear system at Ω = 6.9 are 1.61 and 0.62",
                     "1.61, 0.62", f"{float(fw):.4f}, {float(bw):.4f}", AGREES if ok else differs("see values"),
                     "roots of ω² − Jp Ω ω − 1 = 0 (docs/model.md §4)"))
    fw, bw = natural_frequencies(6.9, params.Jp, 1.0 + params.beta)
    ok = abs(float(fw) - 2.0945) <= 5e-4 and abs(float(bw) - 1.10) <= 0.01
    rows.append(_row("campbell-stiffened-6.9", "stiffened system (k = 1 + β) at Ω = 6.9: FW 2.0945 and BW 1.10",
                     "2.0945, 1.10", f"{float(fw):.4f}, {float(bw):.4f}", AGREES if ok else differs("see values"),
                     "roots of ω² − Jp Ω ω − (1 + β) = 0; the paper's 1.10 is 1.1077 rounded down"))
    _, bw = natural_frequencies(4.0, params.Jp, 1.0 + params.beta)
    ok = abs(float(bw) - 1.26) <= 0.005
    rows.append(_row("campbell-stiffened-4", "stiffened BW natural frequency at Ω = 4 is 1.26",
                     "1.26", f"{float(bw):.4f}", AGREES if ok else differs("see value"), "docs/model.md §4"))
    return rows


# ---------------------------------------------------------------- Fig. 3


def no_contact_at_3(ds3a) -> dict:
    ok = _valid(ds3a)
    rmax = np.where(ok, np.asarray(ds3a["r_max"].values), np.nan)
    worst = float(np.nanmax(rmax))
    n = int(ok.sum())
    es, mus = np.asarray(ds3a["e"].values), np.asarray(ds3a["mu"].values)
    touching = [(float(es[i]), float(mus[j])) for i, j in zip(*np.nonzero(rmax >= 1.0))]
    if not touching and n == ok.size:
        verdict, ours = AGREES, f"max r over the grid {worst:.4f} ({n}/{ok.size} points)"
    else:
        low_mu = min(mu for _, mu in touching) if touching else float("nan")
        ours = (f"no contact for μ < {low_mu:g} at every ê; from rest, contact (captured backward whirl, r up to {worst:.2f}) "
                f"at {len(touching)} of {ok.size} points: " + ", ".join(f"(ê {e:g}, μ {mu:g})" for e, mu in touching[:8])
                + (" …" if len(touching) > 8 else ""))
        verdict = differs(f"from rest, the start-up transient reaches the stator for the larger ê and μ ≥ {low_mu:g}, "
                          "and friction captures a backward whirl; the steady unbalance response itself stays inside r = 1")
    return _row("no-contact-3.0", "no contact at Ω = 3.0 for all five eccentricities (Fig. 3a: straight lines)",
                "r < 1 for every ê and μ", ours, verdict,
                "Fig. 3a study, every point from rest; the synchronous amplitude m e Ω²/|1 − (1 − Jp)Ω² + 2iζΩ| is < 1 for all five ê",
                depends_on="initial state (from rest)")


def contact_at_3_8(ds3b) -> dict:
    names = motion_names(ds3b)
    ok = _valid(ds3b)
    per = np.asarray(ds3b["periodicity"].values, dtype=object)
    es = np.asarray(ds3b["e"].values)
    lines = []
    low_periodic = True
    high_qp = False
    jumps = []
    for i, e in enumerate(es):
        row_ok = ok[i]
        periodic = all(str(p).startswith("period-") for p in per[i][row_ok])
        qp = any(str(p) == "quasi-periodic" for p in per[i][row_ok])
        contact = any(n in ("bouncing", "full_rub_forward", "full_rub_backward") for n in names[i][row_ok])
        r = np.asarray(ds3b["r_max"].values[i])
        step = np.nanmax(np.diff(r)) if r.size > 1 else 0.0
        jumps.append(float(step))
        lines.append(f"ê={e:g}: {'periodic' if periodic else 'quasi-periodic points' if qp else 'mixed'}"
                     f"{', contact' if contact else ''}, largest jump in r_max {step:.2f}")
        if i < 2:
            low_periodic &= periodic
        else:
            high_qp |= qp
    jump = max(jumps[2:]) if len(jumps) > 2 else 0.0
    verdict = AGREES if (low_periodic and high_qp and jump > 0.5) else differs(
        "see the per-eccentricity summary: " + ("" if low_periodic else "lower ê not all periodic; ")
        + ("" if high_qp else "no quasi-periodic points for the higher ê; ") + ("" if jump > 0.5 else "no jump in r"))
    return _row("contact-3.8", "at Ω = 3.8 the two lower ê stay periodic; higher ê give quasi-periodic points "
                "and beyond a cut-off μ the solution jumps to larger r (Fig. 3b)",
                "periodic / quasi-periodic / jump", "; ".join(lines), verdict, "Fig. 3b study, from rest",
                depends_on="initial state (from rest)")


# ---------------------------------------------------------------- Figs. 6 and 9


def fft_peak_claim(point: dict, cid: str, statement: str, paper_bw: float, speed: float) -> dict:
    """The backward-whirl and spin peaks of a point against the paper's FFT peaks."""
    peaks = point.get("peaks") or []
    bin_width = speed / PAPER_WINDOW  # the paper's bin 2π/(200·T) with T = 2π/Ω, whatever our window
    neg = [p for p in peaks if p["frequency"] < 0]
    pos = [p for p in peaks if p["frequency"] > 0]
    bw = abs(neg[0]["frequency"]) if neg else float("nan")
    spin = min(pos, key=lambda p: abs(p["frequency"] - speed))["frequency"] if pos else float("nan")
    d_bw, d_spin = abs(bw - paper_bw), abs(spin - speed)
    strongest = peaks[0]["frequency"] if peaks else float("nan")
    ref = point.get("campbell") or {}
    roll = (ref.get("rolling") or {}).get("frequency")
    stiff = (ref.get("stiffened") or {}).get("backward")
    refs = (f"; stiffened BW {stiff:.4f}" if stiff else "") + (f", zero-mean-slip predictor {roll:.4f}" if roll else "")
    if d_bw <= 0.005 and d_spin <= 0.005:
        verdict = AGREES
    elif d_bw <= bin_width and d_spin <= bin_width:
        verdict = AGREES_FFT
    else:
        why = f"the backward peak {bw:.3f} is {d_bw / bin_width:.1f} FFT bins from the paper's {paper_bw}"
        if roll and abs(bw - roll) <= bin_width:
            why += (f"; it sits at the zero-mean-slip prediction {roll:.3f} (k(r) at the whirl radius, R̂ = 1), "
                    "below the stiffened BW frequency because k(r) = 1 + β(1 − 1/r) < 1 + β (docs/model.md §3.3)")
        verdict = differs(why)
    return _row(cid, statement, f"{paper_bw:.2f} and {speed:.2f}",
                f"{bw:.4f} (backward) and {spin:.4f} (forward); strongest {strongest:+.4f}; motion {point.get('motion')}{refs}",
                verdict, f"full spectrum of the 200-period window, sub-bin peaks; the paper's bin width 2π/(200T) = {bin_width:.3f}. "
                "With R̂ = 1 the backward whirl (dry whip: its slip changes sign every cycle) sits a little below the "
                "stiffened BW frequency (docs/model.md §3.3)",
                depends_on="R̂ (slip-speed radius, the paper's coefficient 1)")


def _describe_point(point: dict) -> str:
    lyap = point.get("lyapunov")
    largest = f"{lyap[0]:+.4f}" if lyap else "n/a"
    return f"{point.get('motion')}, {point.get('periodicity')}, λ1 {largest}"


def fig6_classification(point: dict, expect_motion: str, cid: str, statement: str) -> dict:
    """``point`` is the run from rest; ``point["search"]`` (if present) the start that found ``expect_motion``."""

    def matches(p):
        lyap = p.get("lyapunov")
        return (p.get("motion") == expect_motion and p.get("periodicity") == "quasi-periodic"
                and lyap is not None and abs(lyap[0]) < 5e-3)

    ours = f"from rest: {_describe_point(point)}"
    search = point.get("search")
    if matches(point):
        verdict = AGREES
    elif search and search.get("found") and matches(search["found"]):
        x0 = ", ".join(f"{v:.3f}" for v in search["x0"])
        ours += f"; from x0 = ({x0}) (seeded start {search['start']} of {search['tried']}): {_describe_point(search['found'])}"
        verdict = (Verdict.AGREES, f"from the start that reaches it; from rest the run lands on {point.get('motion')}")
    else:
        tried = f"; none of {search['tried']} seeded starts reached it" if search else ""
        verdict = differs(f"the run from rest lands on {point.get('motion')}, {point.get('periodicity')}{tried}")
    return _row(cid, statement, f"{expect_motion}, quasi-periodic, λ1 ≈ 0", ours, verdict,
                "one run from rest; where it lands elsewhere, seeded random starts (|φ| ≤ 1.5, |φ'| ≤ 3) look for the "
                "paper's attractor: several coexist at these speeds (docs/model.md §5)", depends_on="initial state")


# ---------------------------------------------------------------- backward-whirl regions


RESONANCE_REGION = 2.5  # speeds below this are the primary-resonance region (Ω ≈ 1.08), not discussed by the paper


def bw_onset_claim(by_strategy: dict[str, Any], e: float, cid: str, statement: str, paper: str, check) -> dict:
    parts, verdicts, data = [], [], {}
    for label, ds in by_strategy.items():
        select = {k: v for k, v in (("e", e), ("mu", 0.1)) if k in ds.dims}
        s_all = backward_speeds(ds, **select)
        speeds = np.asarray(ds["speed"].values)
        low, s = s_all[s_all < RESONANCE_REGION], s_all[s_all >= RESONANCE_REGION]
        ok, why = check(s, speeds[speeds >= RESONANCE_REGION])
        data[label] = s_all.tolist()
        extra = f" (and {low.size} near the primary resonance, Ω < {RESONANCE_REGION:g})" if low.size else ""
        parts.append(f"{label}: BW above Ω = {RESONANCE_REGION:g} at {_fmt_speeds(s)}{extra}")
        verdicts.append((label, ok, why))
    agreeing = [label for label, ok, _ in verdicts if ok]
    if len(agreeing) == len(verdicts):
        verdict = AGREES
    elif agreeing:
        verdict = (Verdict.AGREES_IN_PART, "agrees: " + ", ".join(agreeing) + "; differs: "
                   + "; ".join(f"{label}: {why}" for label, ok, why in verdicts if not ok))
    else:
        verdict = differs("; ".join(f"{label}: {why}" for label, ok, why in verdicts))
    return _row(cid, statement, paper, "; ".join(parts), verdict,
                "motion class full_rub_backward along the μ = 0.1 speed sweep; the statement is checked above "
                f"Ω = {RESONANCE_REGION:g} (beyond the primary resonance, where the paper's statement is made); "
                "large-amplitude backward-whirl motions near the resonance are listed apart",
                depends_on="initial state", data=data)


def check_onset_0353(s: np.ndarray, speeds: np.ndarray):
    if s.size == 0:
        return False, "no backward whirl found"
    if s.min() < 5.6:
        return False, f"backward whirl already at Ω = {s.min():.2f}"
    if s.max() < 6.0:
        return False, "no backward whirl above Ω = 6"
    return True, ""


def check_onset_0494(s: np.ndarray, speeds: np.ndarray):
    if s.size == 0:
        return False, "no backward whirl found"
    above = speeds[speeds > 5.24 + 1e-9]
    missing = np.setdiff1d(np.round(above, 6), np.round(s, 6))
    first = s.min()
    if abs(first - 3.78) > 0.15:
        return False, f"first backward whirl at Ω = {first:.2f}"
    if missing.size:
        return False, f"{missing.size} of {above.size} speeds above 5.24 are not backward whirl (e.g. {missing[0]:.2f})"
    return True, ""


def no_positive_lyapunov(datasets: dict[str, Any]) -> dict:
    parts, worst_all, n_pos = [], -math.inf, 0
    for e, ds in datasets.items():
        sub = ds.sel(mu=0.1)
        ok = _valid(sub) & (np.asarray(sub["lyapunov_status"].values, dtype=object) == "ok")
        lam = np.asarray(sub["lyapunov"].values)[..., 0]
        err = np.asarray(sub["lyapunov_error"].values)[..., 0]
        lam_ok = lam[ok]
        worst = float(np.max(lam_ok)) if lam_ok.size else float("nan")
        i = int(np.argmax(np.where(ok, lam, -np.inf)))
        significant = ok & (lam > np.maximum(5.0 * err, 1e-3))
        n_pos += int(significant.sum())
        worst_all = max(worst_all, worst)
        parts.append(f"ê={e}: largest λ1 {worst:+.2e} ± {err[i]:.1e} at Ω = {float(sub['speed'].values[i]):.2f}, "
                     f"{int(significant.sum())} significantly positive ({int(ok.sum())} points)")
    verdict = AGREES if n_pos == 0 else differs(f"{n_pos} points with λ1 > max(5·error, 1e-3)")
    return _row("no-positive-lyapunov", "no positive Lyapunov exponent in the friction cases (Figs. 5 and 8, μ = 0.1)",
                "λ1 ≤ 0 everywhere", "; ".join(parts), verdict,
                "λ1 counts as positive when it exceeds max(5·error estimate, 1e-3), the chaos criterion of rotorrub.analysis.motion "
                "(a quasi-periodic torus has λ1 = 0 up to the estimate's error)",
                depends_on="initial state (from rest)")


def bw_region_growth(ds4a, ds4b) -> dict:
    extents = {}
    for e, ds in ((0.353, ds4a), (0.494, ds4b)):
        step = float(np.median(np.abs(np.diff(ds["speed"].values))))
        for mu in ds["mu"].values:
            extents[(e, float(mu))] = backward_speeds(ds, mu=float(mu)).size * step
    mus = sorted({mu for _, mu in extents})
    grows_mu = all(extents[(e, a)] <= extents[(e, b)] + 1e-9 for e in (0.353, 0.494) for a, b in zip(mus, mus[1:]))
    grows_e = all(extents[(0.353, mu)] <= extents[(0.494, mu)] + 1e-9 for mu in mus)
    text = "; ".join(f"ê={e}: " + ", ".join(f"μ={mu:g}: {extents[(e, mu)]:.2f}" for mu in mus) for e in (0.353, 0.494))
    verdict = AGREES if grows_mu and grows_e else differs(
        ("not monotone in μ; " if not grows_mu else "") + ("not larger for the larger ê" if not grows_e else ""))
    return _row("bw-region-grows", "the backward-whirl speed region grows with μ and with ê (Figs. 4, 5, 8)",
                "grows with μ and ê", "speed extent of backward whirl: " + text, verdict,
                "Fig. 4 studies, from rest; extent = number of BW speeds × grid step", depends_on="initial state (from rest)",
                data={f"{e}/{mu}": v for (e, mu), v in extents.items()})


def no_bw_without_friction(datasets: dict[str, Any]) -> dict:
    parts, total = [], 0
    for label, ds in datasets.items():
        s = backward_speeds(ds, mu=0.0)
        total += s.size
        parts.append(f"{label}: {s.size} BW points")
    return _row("no-bw-without-friction", "no backward whirl without friction (μ = 0)", "none",
                "; ".join(parts), AGREES if total == 0 else differs(f"{total} backward-whirl points at μ = 0"),
                "every μ = 0 speed sweep")
