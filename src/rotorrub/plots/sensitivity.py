"""How the backward whirl depends on R̂, the contact radius over the clearance in the slip speed (docs/model.md §3.3).

The paper sets R̂ = 1; a real disc has R̂ of order 10². :func:`r_hat_figure`
draws, for several R̂, the zero-mean-slip backward whirl of
:func:`rotorrub.analysis.campbell.zero_slip_whirl` (closed form, docs/model.md
§4): its radius, its whirl frequency against the stiffened backward natural
frequency, and where it exists (the friction it needs, ``2ζω/(β(1 − 1/r))``,
below μ0). It is the predictor of the continued branch (at R̂ = 1 the branch
from Ω = 8 has ``r`` within a few per cent of it), not a continuation for each R̂.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

R_HAT_VALUES = (1.0, 3.0, 10.0, 30.0, 100.0)


def r_hat_curves(params, speeds, values=R_HAT_VALUES) -> dict:
    """``{R̂: {"radius", "frequency", "exists"}}`` arrays over ``speeds`` (closed form)."""
    from ..analysis.campbell import zero_slip_whirl

    out = {}
    for R in values:
        p = params.replace(R=float(R))
        rows = [zero_slip_whirl(p, float(s)) for s in speeds]
        out[float(R)] = {key: np.array([np.nan if row[key] is None else float(row[key]) for row in rows])
                         for key in ("radius", "frequency")}
        # a whirl of radius ≤ 1 is no full annular rub: it does not exist as one
        out[float(R)]["exists"] = np.array([bool(row["exists"]) and row["radius"] is not None and row["radius"] > 1.0
                                            for row in rows])
    return out


def r_hat_figure(params, speeds=None, values=R_HAT_VALUES) -> Figure:
    """Three panels over Ω̂ for each R̂: radius (log), whirl frequency, existence (see the module docstring)."""
    from ..analysis.campbell import natural_frequencies
    from .study import PALETTE

    speeds = np.linspace(0.5, 8.0, 151) if speeds is None else np.asarray(speeds, dtype=float)
    curves = r_hat_curves(params, speeds, values)
    fig = Figure(figsize=(13, 4.6), layout="constrained")
    ax_r, ax_w, ax_e = fig.subplots(1, 3)
    for i, (R, c) in enumerate(curves.items()):
        colour = PALETTE[i % len(PALETTE)]
        ok = c["exists"]
        ax_r.semilogy(speeds, np.where(ok, c["radius"], np.nan), color=colour, label=f"R̂ = {R:g}")
        ax_r.semilogy(speeds, np.where(ok, np.nan, c["radius"]), color=colour, ls=":", lw=0.8)
        ax_w.plot(speeds, np.where(ok, c["frequency"], np.nan), color=colour, label=f"R̂ = {R:g}")
        ax_e.plot(speeds, np.where(ok, i, np.nan), color=colour, lw=6, solid_capstyle="butt")
    ax_w.plot(speeds, natural_frequencies(speeds, params.Jp, 1.0 + params.beta)[1], "k--", lw=0.8,
              label="stiffened BW, k = 1 + β")
    ax_r.axhline(5.0, color="0.5", lw=0.8, ls="--")
    ax_r.text(speeds[0], 5.3, "r > 5: beyond small rotations and a linear stator", fontsize=7, color="0.3")
    ax_r.set_ylabel("whirl radius r / clearance (dotted: needs more friction than μ0)")
    ax_w.set_ylabel("backward whirl frequency ω / ωn")
    ax_e.set_yticks(range(len(curves)), [f"R̂ = {R:g}" for R in curves])
    ax_e.set_ylim(-0.7, len(curves) - 0.3)
    ax_e.set_title("where it exists (friction needed < μ0)", fontsize="small")
    for ax in (ax_r, ax_w, ax_e):
        ax.set_xlabel("Ω̂ = spin speed / ωn")
    ax_r.legend(fontsize=7)
    ax_w.legend(fontsize=7)
    fig.suptitle(f"backward whirl against R̂ (zero-mean-slip predictor, docs/model.md §4), ê-independent; "
                 f"μ0 = {params.mu:g}, β = {params.beta:g}, ζ = {params.zeta:g}", fontsize="medium")
    return fig


__all__ = ["R_HAT_VALUES", "r_hat_curves", "r_hat_figure"]
