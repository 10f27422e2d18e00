"""A basin map: the slice of initial states coloured by the attractor each start reaches."""

from __future__ import annotations

from pathlib import Path

from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure

# Okabe–Ito (rotorrub.plots.study.MOTION_COLORS): the classes told apart with any colour vision
_COLOURS = {"no_contact": "#0072B2", "bouncing": "#E69F00", "full_rub_forward": "#009E73",
            "full_rub_backward": "#D55E00", "not_analysed": "#999999"}
_EXTRA = ["#CC79A7", "#56B4E9", "#000000", "#8c564b", "#7f7f7f"]


def basin_figure(basin) -> Figure:
    """The map (``imshow`` of the labels, x horizontal) with a legend of attractor, class and share."""
    shares = basin.shares()
    colours = []
    extra = iter(_EXTRA * 4)
    used = set()
    for a in shares:
        c = _COLOURS.get(a["motion"], next(extra))
        if c in used:
            c = next(extra)
        used.add(c)
        colours.append(c)
    cmap = ListedColormap(["#ffffff"] + colours)
    fig = Figure(figsize=(7.5, 6), layout="constrained")
    ax = fig.subplots()
    xs, ys = basin.slice.x.values, basin.slice.y.values
    dx = (xs[1] - xs[0]) / 2 if xs.size > 1 else 0.5
    dy = (ys[1] - ys[0]) / 2 if ys.size > 1 else 0.5
    names = (basin.slice.x.name, basin.slice.y.name)
    displacement = set(names) == {"phi_x", "phi_y"}
    ax.imshow((basin.labels + 1).T, origin="lower", cmap=cmap, vmin=-0.5, vmax=len(colours) + 0.5,
              extent=(xs[0] - dx, xs[-1] + dx, ys[0] - dy, ys[-1] + dy),
              aspect="equal" if displacement else "auto", interpolation="nearest")
    import numpy as np

    if displacement:  # the clearance: a start outside the circle begins in contact (docs/model.md §1)
        t = np.linspace(0.0, 2.0 * np.pi, 361)
        ax.plot(np.cos(t), np.sin(t), color="k", lw=1.0, ls="--", label="clearance r = 1")
    elif "r0" in names:
        (ax.axvline if names[0] == "r0" else ax.axhline)(1.0, color="k", lw=1.0, ls="--", label="clearance r = 1")
    from matplotlib.patches import Patch

    handles = [Patch(color=c, label=f"{a['label']}: {a['motion']}, {a['periodicity']}  "
                                    f"{100 * a['share']:.1f}% [{100 * a['share_low']:.1f}, {100 * a['share_high']:.1f}]")
               for a, c in zip(shares, colours)]
    if basin.failed:
        handles.append(Patch(color="#ffffff", label=f"failed ({basin.failed})"))
    from matplotlib.lines import Line2D

    if displacement or "r0" in names:
        handles.append(Line2D([], [], color="k", ls="--", label="clearance r = 1 (contact outside)"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=8, ncol=1)
    p = basin.params
    from ..transients.slice import _LONG_NAMES as LABELS

    ax.set_xlabel(LABELS.get(basin.slice.x.name, basin.slice.x.name))
    ax.set_ylabel(LABELS.get(basin.slice.y.name, basin.slice.y.name))
    fixed = ", ".join(f"{k}={v:g}" for k, v in basin.slice.fixed.items()) or "other states 0"
    ax.set_title(f"basins of attraction  Ω̂ = {p.speed:g}, ê = {p.e:g}, μ = {p.mu:g}  ({fixed}; "
                 f"{100 * basin.early_stopped_share:.0f}% stopped early)", fontsize=9)
    return fig


def save_basin_figure(basin, path) -> Path:
    path = Path(path)
    basin_figure(basin).savefig(path, dpi=130)
    return path


__all__ = ["basin_figure", "save_basin_figure"]
