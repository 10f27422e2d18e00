"""Interactive (plotly) versions of the figures a reader wants to zoom into and hover.

Each point of a bifurcation graph says its swept value, Poincaré r and motion
class when hovered; the report embeds these graphs next to the static PNGs.
"""

from __future__ import annotations

import numpy as np


def bifurcation_graph(ds, x: str = "speed", family: str | None = None):
    """Poincaré r against ``x``, one trace per value of ``family`` (hover: x, r, motion, periodicity)."""
    import plotly.graph_objects as go

    from ..vocabulary import Motion

    fig = go.Figure()
    pc = np.asarray(ds["poincare"].values)
    radius = np.hypot(pc[..., 0], pc[..., 1])  # (..., section)
    names = Motion.decode(ds["motion"].values) if "motion" in ds else None
    period = np.asarray(ds["periodicity"].values, dtype=object) if "periodicity" in ds else None
    dims = list(ds["r_max"].dims)
    xs_all = np.asarray(ds[x].values)
    families = [None] if family is None else list(np.asarray(ds[family].values))
    for j, fv in enumerate(families):
        idx = [slice(None)] * len(dims)
        if family is not None:
            idx[dims.index(family)] = j
        idx = tuple(idx)
        r = radius[idx]
        keep = r.shape[-1]
        xs = np.repeat(xs_all, keep)
        rr = r.reshape(-1)
        text = None
        if names is not None:
            m = np.repeat(names[idx], keep)
            per = np.repeat(period[idx], keep) if period is not None else [""] * m.size
            text = [f"{mm}, {pp}" for mm, pp in zip(m, per)]
        ok = np.isfinite(rr)
        fig.add_trace(go.Scattergl(
            x=xs[ok], y=rr[ok], mode="markers", marker={"size": 3},
            name=("all" if fv is None else f"{family} = {fv:g}" if isinstance(fv, (float, np.floating)) else f"{family} = {fv}"),
            text=None if text is None else list(np.asarray(text, dtype=object)[ok]),
            hovertemplate=f"{x} = %{{x:.3f}}<br>r = %{{y:.4f}}<br>%{{text}}<extra>%{{fullData.name}}</extra>",
        ))
    fig.add_hline(y=1.0, line_dash="dash", line_color="grey", annotation_text="clearance r = 1")
    fig.update_layout(xaxis_title=x, yaxis_title="Poincaré r", margin=dict(l=60, r=20, t=30, b=50),
                      legend=dict(orientation="h"), template="plotly_white")
    return fig


def campbell_graph(result: dict, simulated=None):
    """Campbell lines (linear, stiffened) and simulated backward-whirl peaks, hoverable."""
    import plotly.graph_objects as go

    fig = go.Figure()
    om = result["speeds"]
    for key, dash in (("linear", "solid"), ("stiffened", "dash")):
        for branch, color in (("forward", "#1f77b4"), ("backward", "#ff7f0e")):
            fig.add_trace(go.Scatter(x=om, y=result[key][branch], mode="lines", line=dict(dash=dash, color=color),
                                     name=f"{key} {branch}"))
    fig.add_trace(go.Scatter(x=om, y=om, mode="lines", line=dict(dash="dot", color="black"), name="1× (ω = Ω)"))
    if simulated:
        fig.add_trace(go.Scatter(x=[p["speed"] for p in simulated], y=[abs(p["frequency"]) for p in simulated],
                                 mode="markers", marker=dict(symbol="triangle-down", color="black", size=6),
                                 name="simulated BW peaks"))
    top = 1.15 * max(result["stiffened"]["forward"])
    fig.update_layout(xaxis_title="spin speed Ω", yaxis_title="|ω|", yaxis_range=[0, top],
                      margin=dict(l=60, r=20, t=30, b=50), template="plotly_white")
    return fig
