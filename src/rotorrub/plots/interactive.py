"""Interactive (plotly) versions of the figures a reader wants to zoom into and hover.

Each point of a bifurcation graph says its swept value, Poincaré r and motion
class when hovered; the report embeds these graphs next to the static PNGs.

What a graph carries is what a reader can see: a bifurcation study has 200
Poincaré points at every grid point, and a periodic orbit lands them all on
one spot, so points that coincide at screen resolution (1/:data:`SCREEN_LEVELS`
of the r range, a fraction of a pixel) are drawn once, their r rounded to
:data:`DIGITS` significant digits, as float32 arrays (plotly writes them as
base64 typed arrays; plotly < 6, which the ROSS extra pins, writes the
rounded values as short decimals instead); the motion class is a trace's hover
text, not a string per point.
"""

from __future__ import annotations

import numpy as np

SCREEN_LEVELS = 2000  # distinct r values kept per swept value: ~4 per pixel of the r axis of a 520-px graph
DIGITS = 5  # significant digits of the r drawn and hovered


def graph_values(values) -> np.ndarray:
    """``values`` rounded to :data:`DIGITS` significant digits, in the compactest form plotly serialises.

    plotly ≥ 6 writes float32 arrays as base64 typed arrays (4 bytes a value);
    older plotly writes arrays as JSON lists, where a float32 value would read
    back as a 17-digit double, so the rounded float64 values (a few digits
    each) are handed over instead.
    """
    rounded = round_significant(values)
    return rounded.astype(np.float32) if _TYPED_ARRAYS else rounded


def _plotly_major() -> int:
    from importlib.metadata import version

    return int(version("plotly").split(".")[0])


_TYPED_ARRAYS = _plotly_major() >= 6


def round_significant(values, digits: int = DIGITS) -> np.ndarray:
    """``values`` rounded to ``digits`` significant digits (zeros and non-finite values kept)."""
    v = np.asarray(values, dtype=np.float64)
    out = v.copy()
    ok = np.isfinite(v) & (v != 0.0)
    scale = 10.0 ** (digits - 1 - np.floor(np.log10(np.abs(v[ok]))))
    out[ok] = np.round(v[ok] * scale) / scale
    return out


def screen_points(xs, rs, resolution: float):
    """The points ``(x, r)`` with those that coincide at ``resolution`` in r (same x) dropped; order kept."""
    xs = np.asarray(xs)
    rs = np.asarray(rs, dtype=np.float64)
    if rs.size == 0:
        return xs, rs
    cells = np.floor(rs / resolution) if resolution > 0 else rs
    _, first = np.unique(np.stack([np.unique(xs, return_inverse=True)[1].astype(np.float64), cells]), axis=1,
                         return_index=True)
    first = np.sort(first)
    return xs[first], rs[first]


def _periodicity_text(label: str) -> str:
    """The periodicity as a hover says it: an unsettled window is still drifting, not an attractor."""
    return "unsettled (still drifting: not yet on an attractor)" if label == "unsettled" else label


def bifurcation_graph(ds, x: str = "speed", family: str | None = None):
    """Poincaré r against ``x``, one colour per value of ``family`` (hover: x, r, motion, periodicity).

    One trace per (family value, motion, periodicity), grouped in the legend by
    family value; points coinciding on screen are drawn once (module docstring).
    """
    import plotly.graph_objects as go
    from plotly.colors import qualitative

    from ..vocabulary import Motion

    fig = go.Figure()
    pc = np.asarray(ds["poincare"].values)
    radius = np.hypot(pc[..., 0], pc[..., 1])  # (..., section)
    names = Motion.decode(ds["motion"].values) if "motion" in ds else None
    period = np.asarray(ds["periodicity"].values, dtype=object) if "periodicity" in ds else None
    dims = list(ds["r_max"].dims)
    xs_all = np.asarray(ds[x].values)
    finite = radius[np.isfinite(radius)]
    span = float(finite.max() - finite.min()) if finite.size else 0.0
    resolution = max(span, 1e-12) / SCREEN_LEVELS
    families = [None] if family is None else list(np.asarray(ds[family].values))
    colours = qualitative.Plotly
    for j, fv in enumerate(families):
        idx = [slice(None)] * len(dims)
        if family is not None:
            idx[dims.index(family)] = j
        idx = tuple(idx)
        r = radius[idx]
        keep = r.shape[-1]
        xs = np.repeat(xs_all, keep)
        rr = r.reshape(-1)
        if names is not None:
            m = np.repeat(names[idx], keep)
            per = np.repeat(period[idx], keep) if period is not None else np.full(m.size, "", dtype=object)
            labels = np.asarray([f"{mm}, {_periodicity_text(pp)}" if pp else f"{mm}" for mm, pp in zip(m, per)],
                                dtype=object)
        else:
            labels = np.full(rr.size, "", dtype=object)
        label = "all" if fv is None else f"{family} = {fv:g}" if isinstance(fv, (float, np.floating)) else f"{family} = {fv}"
        ok = np.isfinite(rr)
        first = True
        for text in dict.fromkeys(labels[ok]):  # in order of appearance
            sel = ok & (labels == text)
            px, pr = screen_points(xs[sel], rr[sel], resolution)
            extra = f"<br>{text}" if text else ""
            fig.add_trace(go.Scattergl(
                x=np.asarray(px, dtype=np.float32) if _TYPED_ARRAYS else np.asarray(px, dtype=np.float64),
                y=graph_values(pr), mode="markers",
                marker={"size": 3, "color": colours[j % len(colours)]},
                name=label, legendgroup=label, showlegend=first,
                hovertemplate=f"{x} = %{{x:.3f}}<br>r = %{{y:.4f}}{extra}<extra>{label}</extra>",
            ))
            first = False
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
