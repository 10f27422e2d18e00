"""Continued branches (docs/continuation.md §5): stable solid, unstable dashed, special points marked and labelled.

:func:`plot_branch` draws one :class:`~rotorrub.continuation.Branch` on a
Matplotlib axes (a new figure when none is given), so it can overlay a
bifurcation diagram (:func:`rotorrub.plots.study.plot_bifurcation` draws
Poincaré ``r`` against the swept parameter on the same axes units). An
equilibrium is one radius; an orbit is drawn by its ``r_max`` and ``r_min``
(the band its Poincaré points fill). Object API only: no global settings.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

MARKERS = {
    "fold": ("o", "fold"),
    "hopf": ("s", "Hopf"),
    "period_doubling": ("D", "PD"),
    "neimark_sacker": ("^", "NS"),
    "grazing": ("v", "grazing"),
    "contact": ("x", "contact"),
    "friction_band": ("+", "band"),
}


def _segments(values, r, stable):
    """Runs of consecutive points with the same stability (each run includes the next point, for continuity)."""
    out, start = [], 0
    for i in range(1, len(values) + 1):
        if i == len(values) or stable[i] != stable[start]:
            end = min(i + 1, len(values))
            out.append((values[start:end], r[start:end], bool(stable[start])))
            start = i
    return out


def plot_branch(branch, ax=None, y: str | None = None, label: str | None = None, color: str | None = None,
                annotate: bool = True):
    """Draw ``branch`` on ``ax`` (or a new figure); return the axes.

    ``y``: ``"r_max"``, ``"r_min"`` or ``"both"`` (default: ``"r_max"`` for an
    equilibrium, ``"both"`` for an orbit).
    """
    if ax is None:
        fig = Figure(figsize=(8, 5), layout="constrained")
        ax = fig.subplots()
    if y is None:
        y = "r_max" if branch.kind == "equilibrium" else "both"
    if y not in ("r_max", "r_min", "both"):
        from ..model.parameters import ParameterError

        raise ParameterError("y", f"got {y!r}; allowed: r_max, r_min, both")
    values = branch.values
    stable = branch.stable
    color = color or ("tab:green" if branch.kind == "equilibrium" else "tab:purple")
    label = label or ("synchronous whirl (branch)" if branch.kind == "equilibrium" else "periodic orbit (branch)")
    curves = ["r_max", "r_min"] if y == "both" else [y]
    first = True
    for name in curves:
        r = getattr(branch, name)
        for xs, rs, st in _segments(values, r, stable):
            ax.plot(xs, rs, "-" if st else "--", color=color, lw=1.6 if st else 1.1,
                    label=(f"{label}, {'stable' if st else 'unstable'}" if first or not st else None))
            first = False
    if annotate:
        seen = set()
        for s in branch.special:
            marker, text = MARKERS.get(s.type, ("*", s.type))
            for r in ([s.r_max] if y == "r_max" or branch.kind == "equilibrium" else [s.r_min] if y == "r_min" else [s.r_max, s.r_min]):
                ax.plot([s.value], [r], marker, color="black", ms=6, mfc="none",
                        label=text if s.type not in seen else None)
                seen.add(s.type)
            ax.annotate(f"{text} {s.value:.4g}", (s.value, s.r_max), textcoords="offset points", xytext=(4, 6), fontsize=7)
    if not ax.get_xlabel():
        ax.set_xlabel(branch.parameter)
    if not ax.get_ylabel():
        ax.set_ylabel("r")
    _dedupe_legend(ax)
    return ax


def _dedupe_legend(ax):
    handles, labels = ax.get_legend_handles_labels()
    unique = {}
    for h, lab in zip(handles, labels):
        unique.setdefault(lab, h)
    ax.legend(unique.values(), unique.keys(), fontsize=7, loc="best")


def overlay_figure(ds, branches, select: dict | None = None, title: str | None = None) -> Figure:
    """A bifurcation diagram of a sweep (:func:`rotorrub.plots.study.plot_bifurcation`) with ``branches`` on top."""
    from .study import plot_bifurcation

    fig = Figure(figsize=(9, 5.5), layout="constrained")
    ax = fig.subplots()
    plot_bifurcation(ds, x=branches[0].parameter, select=select, ax=ax)
    colors = ["tab:green", "tab:purple", "tab:orange", "tab:blue", "tab:red"]
    for i, b in enumerate(branches):
        if b.points:
            plot_branch(b, ax=ax, color=colors[i % len(colors)])
    if title:
        ax.set_title(title, fontsize="medium")
    return fig


def save_branch_figure(branches, path, title: str | None = None) -> Path:
    """Draw one or more branches on one axes and write the figure (PNG, SVG or PDF by suffix)."""
    fig = Figure(figsize=(8, 5), layout="constrained")
    ax = fig.subplots()
    for b in branches if isinstance(branches, (list, tuple)) else [branches]:
        if b.points:
            plot_branch(b, ax=ax)
    ax.axhline(1.0, color="grey", lw=0.6, ls=":")
    if title:
        ax.set_title(title)
    path = Path(path)
    fig.savefig(path, dpi=130)
    return path


__all__ = ["plot_branch", "overlay_figure", "save_branch_figure", "MARKERS"]
