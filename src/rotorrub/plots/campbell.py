"""Campbell diagram figure (the paper's Fig. 7; docs/model.md §4), drawn with the Agg canvas.

No global matplotlib state is touched: the figure is a bare
:class:`matplotlib.figure.Figure` on a :class:`~matplotlib.backends.backend_agg.FigureCanvasAgg`,
so importing this module changes no backend or rc setting.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def _simulated_points(simulated):
    """``(speeds, frequencies)`` arrays from dicts ``{"speed", "frequency"}``, pairs, or a dict of lists."""
    if simulated is None:
        return np.zeros(0), np.zeros(0)
    if isinstance(simulated, dict):
        s = simulated.get("speeds", simulated.get("speed"))
        f = simulated.get("frequencies", simulated.get("frequency"))
        return np.asarray(s, dtype=float).ravel(), np.asarray(f, dtype=float).ravel()
    rows = list(simulated)
    if rows and isinstance(rows[0], dict):
        return (np.array([r["speed"] for r in rows], dtype=float),
                np.array([r["frequency"] for r in rows], dtype=float))
    a = np.asarray(rows, dtype=float).reshape(-1, 2)
    return a[:, 0], a[:, 1]


def plot_campbell(result: dict, ax=None, simulated=None, title: str | None = None):
    """Draw a :func:`rotorrub.analysis.campbell.campbell` result; return the figure.

    Lines: linear FW/BW (solid), stiffened FW/BW (dashed), the 1× line
    ``ω = Ω`` (dotted), annular FW/BW at radius r and the zero-mean-slip
    backward-whirl predictor when present. ``simulated`` points (signed
    frequencies: ``▲`` forward, ``▼`` backward, drawn at ``|ω|``), e.g. the
    strongest peaks of simulated responses, are drawn on top.
    """
    if ax is None:
        fig = Figure(figsize=(6.4, 4.8))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
    else:
        fig = ax.figure
    om = np.asarray(result["speeds"], dtype=float)
    lin, st = result["linear"], result["stiffened"]
    ax.plot(om, lin["forward"], "C0-", label="linear FW (k = 1)")
    ax.plot(om, lin["backward"], "C1-", label="linear BW (k = 1)")
    ax.plot(om, st["forward"], "C0--", label="stiffened FW (k = 1 + β)")
    ax.plot(om, st["backward"], "C1--", label="stiffened BW (k = 1 + β)")
    if "annular" in result:
        an = result["annular"]
        ax.plot(om, an["forward"], "C2-.", label=f"annular FW (r = {an['radius']:g})")
        ax.plot(om, an["backward"], "C3-.", label=f"annular BW (r = {an['radius']:g})")
    if "rolling" in result:
        f = np.array([np.nan if v is None else v for v in result["rolling"]["frequency"]], dtype=float)
        ax.plot(om, f, "C4-", lw=2.0, alpha=0.7, label="zero-mean-slip BW predictor (k(r) at its radius)")
    if om.size:
        ax.plot(om, om, "k:", lw=1.0, label="1× (ω = Ω)")
    s, f = _simulated_points(simulated)
    if s.size:
        fwd = f >= 0.0
        if fwd.any():
            ax.plot(s[fwd], f[fwd], "k^", ms=5, label="simulated FW")
        if (~fwd).any():
            ax.plot(s[~fwd], -f[~fwd], "kv", ms=5, label="simulated BW")
    top = max([float(np.nanmax(st["forward"])) if om.size else 1.0] + ([float(np.nanmax(np.abs(f)))] if s.size else []))
    ax.set_ylim(0.0, 1.15 * top)
    if om.size and om.max() > om.min():
        ax.set_xlim(float(om.min()), float(om.max()))
    ax.set_xlabel("spin speed Ω̂")
    ax.set_ylabel("whirl frequency |ω| (rad per unit τ)")
    ax.set_title(title or "Campbell diagram")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="upper left")
    return fig


def save_campbell(result: dict, path, simulated=None, dpi: int = 120) -> Path:
    """Draw and write a Campbell diagram to ``path`` (format from the suffix, e.g. ``.png``).

    Missing parent folders are created, as for every figure rotorrub writes.
    """
    path = Path(path)
    fig = plot_campbell(result, simulated=simulated)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    return path


def save_model_campbell(result: dict, path, dpi: int = 120) -> Path:
    """Write the Campbell diagram of a model (:func:`rotorrub.analysis.campbell.model_campbell`, with its ``si``
    view when present: rpm and Hz): each mode's frequency (forward solid, backward dashed), the 1× line and
    the critical speeds (circles)."""
    fig = Figure(figsize=(6.4, 4.8))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    si = result.get("si")
    om = np.asarray(si["speeds_rpm"] if si else result["speeds"], dtype=float)
    rows = si["frequency_hz"] if si else [[m["frequency"] for m in row] for row in result["modes"]]
    n = max((len(r) for r in rows), default=0)
    for j in range(n):
        f = np.array([r[j] if j < len(r) else np.nan for r in rows], dtype=float)
        whirl = [row[j]["whirl"] if j < len(row) else None for row in result["modes"]]
        for kind, style in (("forward", "-"), ("backward", "--"), (None, ":")):
            sel = np.array([w == kind for w in whirl])
            if sel.any():
                ax.plot(om, np.where(sel, f, np.nan), f"C{j % 10}{style}", lw=1.2,
                        label=f"mode {j + 1}" if kind == "forward" or not any(w == "forward" for w in whirl) else None)
    line = om / 60.0 if si else om  # 1×: f = rpm/60 Hz, or ω = Ω
    ax.plot(om, line, "k:", lw=1.0, label="1×")
    crit = si["critical_speeds"] if si else result["critical_speeds"]
    if crit:
        ax.plot([c["speed_rpm" if si else "speed"] for c in crit], [c["frequency_hz" if si else "frequency"]
                for c in crit], "ko", mfc="none", ms=7, label="critical speeds (1×)")
    top = max([float(np.nanmax(r)) for r in rows if len(r)] or [1.0])
    ax.set_ylim(0.0, 1.15 * top)
    if om.size and om.max() > om.min():
        ax.set_xlim(float(om.min()), float(om.max()))
    ax.set_xlabel("spin speed [rpm]" if si else "spin speed Ω (model units)")
    ax.set_ylabel("damped natural frequency [Hz]" if si else "frequency (rad per unit time)")
    ax.set_title(f"Campbell diagram: {result.get('model', 'model')} (solid forward, dashed backward whirl)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="upper left")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi, bbox_inches="tight")
    return path


__all__ = ["plot_campbell", "save_campbell", "save_model_campbell"]
