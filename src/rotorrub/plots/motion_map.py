"""Draw a motion map (:class:`rotorrub.transients.motion_map.MotionMap`): regions, the continued curves over them,
the codim-2 points marked (docs/maps.md §4)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

REGION_COLOURS = ("#ffffff", "#cfe8cf", "#f6d8a8", "#a8c8f0", "#f0a8a8", "#c9a8e8")
EXTRA_COLOURS = ("#c9a8e8", "#e8a8d8", "#a8e8e0", "#d8d8a0", "#b0b0e8")
CURVE_STYLES = {"fold/backward whirl": ("tab:purple", "--"), "contact": ("k", "-"), "fold": ("tab:blue", "--"), "hopf": ("tab:red", "-."), "grazing": ("tab:green", "-")}
CODIM2_MARKERS = {"cusp": "^", "bogdanov_takens": "s", "fold_hopf": "D", "hopf_hopf": "P", "boundary_fold": "o",
                  "boundary_hopf": "o", "grazing_fold": "*", "grazing_period_doubling": "*",
                  "grazing_neimark_sacker": "*", "end_at_boundary": "x"}


def plot_motion_map(mm, ax=None):
    """Cells coloured by their set of stable motion classes (each coexistence its own colour, named in the
    legend), ``unsteady`` cells hatched, the curves and their codim-2 points; returns the axes. An axis with a
    machine's unit (``mm.scales``: rpm, µm) is drawn in it."""
    from ..transients.motion_map import REGIONS

    if ax is None:
        ax = Figure(figsize=(9, 5.5), layout="constrained").subplots()
    scales = getattr(mm, "scales", None) or {}
    fx, fy = (float(scales.get(n, {}).get("factor", 1.0)) for n in (mm.first, mm.second))
    x, y = np.asarray(mm.first_values) * fx, np.asarray(mm.second_values) * fy
    regions = mm.regions
    keys = np.where(regions == REGIONS.index("coexistence"), 100 + mm.stable.astype(int), regions)
    values = sorted(set(keys.ravel().tolist()))
    colours, names = [], []
    extra = iter(EXTRA_COLOURS)
    for v in values:
        if v >= 100:
            colours.append(next(extra, "#999999"))
            names.append(" + ".join(mm_label(m) for m in _classes(v - 100)))
        else:
            colours.append(REGION_COLOURS[v])
            names.append(REGIONS[v].replace("_", " "))
    index = np.searchsorted(values, keys)
    ax.pcolormesh(_edges(x), _edges(y), index, cmap=ListedColormap(colours), vmin=-0.5, vmax=len(values) - 0.5,
                  shading="flat")
    if np.any(mm.unsteady):
        ax.contourf(x, y, mm.unsteady.astype(float), levels=[0.5, 1.5], colors="none", hatches=["..."])
    labelled = []
    for curve in mm.curves:
        colour, style = CURVE_STYLES.get(f"{curve.kind}/{curve.solution}",
                                         CURVE_STYLES.get(curve.kind, ("grey", ":")))
        ax.plot(curve.values(mm.first) * fx, curve.values(mm.second) * fy, color=colour, ls=style, lw=1.4,
                label=f"{curve.kind} ({curve.solution})")
        for s in curve.special:
            px, py = (s.first, s.second) if curve.first == mm.first else (s.second, s.first)
            px, py = px * fx, py * fy
            ax.plot(px, py, CODIM2_MARKERS.get(s.type, "o"), color=colour, ms=7, mec="k")
            if not any(abs(px - a) < 1e-6 and abs(py - b) < 1e-6 for a, b in labelled):
                labelled.append((px, py))
                ax.annotate(s.type.replace("_", " "), (px, py), fontsize=7, xytext=(4, 4), textcoords="offset points")
    folds = [q for q in getattr(mm, "row_points", []) if q["type"] == "fold" and q["solution"] == "backward whirl"]
    if folds:
        ax.plot([q[mm.first] * fx for q in folds], [q[mm.second] * fy for q in folds], "v", color="tab:purple", ms=4,
                label="fold of backward whirl (on a row)")
    for colour, name in zip(colours, names):
        ax.plot([], [], "s", color=colour, mec="grey", ms=9, label=name)
    ax.set_xlim(x[0], x[-1])
    ax.set_ylim(y[0], y[-1])
    ax.set_xlabel(_label(mm.first, scales))
    ax.set_ylabel(_label(mm.second, scales))
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return ax


def _label(name: str, scales: dict) -> str:
    unit = scales.get(name, {}).get("unit")
    return f"{name} [{unit}]" if unit else name


def _classes(mask: int):
    from ..vocabulary import Motion

    return [m for m in Motion if m is not Motion.NOT_ANALYSED and mask & (1 << (int(m) - 1))]


def mm_label(motion) -> str:
    return {"no_contact": "no contact", "bouncing": "partial rub", "full_rub_forward": "full forward rub",
            "full_rub_backward": "backward whirl"}[motion.label]


def motion_map_figure(mm) -> Figure:
    """The map drawn on a new figure (a :class:`MotionMap`, or what a map store holds: ``load_map``)."""
    fig = Figure(figsize=(9, 5.5), layout="constrained")
    plot_motion_map(mm, ax=fig.subplots())
    return fig


def save_motion_map_figure(mm, path) -> Path:
    """Draw the map and write the figure (PNG, SVG or PDF by suffix)."""
    fig = motion_map_figure(mm)
    path = Path(path)
    fig.savefig(path, dpi=130)
    return path


def _edges(v):
    v = np.asarray(v, dtype=float)
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


__all__ = ["motion_map_figure", "plot_motion_map", "save_motion_map_figure"]
