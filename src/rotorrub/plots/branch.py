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
    "nonsmooth": ("P", "non-smooth"),
}


def _clearance(branch) -> float | None:
    """A model branch's first clearance (its radii are in model units), ``None`` for the built-in (r in clearances)."""
    p = branch.params
    return None if hasattr(p, "e") else float(p.contacts[0].clearance)


def _segments(values, r, stable):
    """Runs of consecutive points with the same stability (each run includes the next point, for continuity)."""
    out, start = [], 0
    for i in range(1, len(values) + 1):
        if i == len(values) or stable[i] != stable[start]:
            end = min(i + 1, len(values))
            out.append((values[start:end], r[start:end], bool(stable[start])))
            start = i
    return out


#: above this radius (in clearances) the model's small rotations and linear-elastic stator are far exceeded
VALIDITY_RADIUS = 5.0


def axis_label(name: str) -> str:
    """``"Ω̂ = spin speed / ωn"`` for ``speed``, else the field's symbol and meaning (docs/model.md §2 table)."""
    from ..model.parameters import MODEL_FIELDS

    if name == "speed":
        return "Ω̂ = spin speed / ωn"
    spec = MODEL_FIELDS.get(name)
    return f"{spec.symbol} ({spec.long_name})" if spec is not None else name


def branch_title(branch) -> str:
    """``"backward-whirl orbit branch, ê = 0.353, μ = 0.1"``: what was continued, at which ê and μ."""
    p = branch.params
    if not hasattr(p, "e"):  # any model (docs/models.md): the stroboscopic map of its fixed frame
        return f"periodic orbit of the stroboscopic map in {branch.parameter}, model {getattr(p, 'name', '?')}"
    what = "synchronous whirl (equilibrium)" if branch.kind == "equilibrium" else "periodic orbit"
    fixed = [f"{sym} = {getattr(p, name):g}" for name, sym in (("e", "ê"), ("mu", "μ")) if name != branch.parameter]
    return f"{what} branch in {branch.parameter}, " + ", ".join(fixed)


def plot_branch(branch, ax=None, y: str | None = None, label: str | None = None, color: str | None = None,
                annotate: bool = True):
    """Draw ``branch`` on ``ax`` (or a new figure); return the axes.

    ``y``: ``"r_max"``, ``"r_min"`` or ``"both"`` (default: ``"r_max"`` for an
    equilibrium, ``"both"`` for an orbit). ``r_max`` is a full line and
    ``r_min`` a thin one with dots, each in the legend; stable solid,
    unstable dashed. Special points are numbered on the plot and listed in a
    table beside it (so their labels never overprint); radii beyond
    :data:`VALIDITY_RADIUS` clearances are shaded (docs/model.md §3.4).
    """
    if ax is None:
        fig = Figure(figsize=(9, 5), layout="constrained")
        ax = fig.subplots()
    if y is None:
        y = "r_max" if branch.kind == "equilibrium" else "both"
    if y not in ("r_max", "r_min", "both"):
        from ..model.parameters import ParameterError

        raise ParameterError("y", f"got {y!r}; allowed: r_max, r_min, both")
    values = branch.values
    stable = branch.stable
    color = color or ("#1b7837" if branch.kind == "equilibrium" else "#762a83")
    label = label or ("synchronous whirl" if branch.kind == "equilibrium" else "periodic orbit")
    curves = ["r_max", "r_min"] if y == "both" else [y]
    for name in curves:
        r = getattr(branch, name)
        thin = name == "r_min" and len(curves) == 2
        shown = set()
        for xs, rs, st in _segments(values, r, stable):
            key = "stable" if st else "unstable"
            ax.plot(xs, rs, "-" if st else "--", color=color, lw=(0.9 if thin else 1.8) if st else (0.8 if thin else 1.1),
                    marker="." if thin else None, ms=2, markevery=max(1, len(xs) // 40),
                    label=f"{label} {name}, {key}" if key not in shown else None)
            shown.add(key)
    state = _axes_state(ax)
    if annotate and branch.special:
        numbers = _figure_numbers(ax)
        for s in branch.special:
            k = numbers["next"]
            numbers["next"] += 1
            marker, text = MARKERS.get(s.type, ("*", s.type))
            r = s.r_min if y == "r_min" else s.r_max
            ax.plot([s.value], [r], marker, color="black", ms=6, mfc="none")
            ax.annotate(str(k), (s.value, r), textcoords="offset points", xytext=(5, 5 if k % 2 else -11),
                        fontsize=7, fontweight="bold")
            state["rows"].append(f"{k:>2}  {text} at {s.value:.5g} ({label})")
        if state["table"] is not None:  # one table per panel: the rows of every branch drawn on it
            state["table"].remove()
        state["table"] = ax.text(1.02, 0.0, "special points\n" + "\n".join(state["rows"]), transform=ax.transAxes,
                                 fontsize=7, va="bottom", ha="left", family="monospace")
    finite = [v for v in (*branch.r_max, *branch.r_min) if v == v]
    model_clearance = _clearance(branch)
    if model_clearance is None and finite and max(finite) > VALIDITY_RADIUS and max(finite) * 1.05 > state["band_top"]:
        if state["band"] is not None:  # one band per panel, up to the largest radius drawn
            state["band"].remove()
        state["band_top"] = max(finite) * 1.05
        state["band"] = ax.axhspan(VALIDITY_RADIUS, state["band_top"], color="0.85", alpha=0.5, zorder=0,
                                   label=f"r > {VALIDITY_RADIUS:g}: far outside small rotations and a linear stator")
    if not ax.get_xlabel():
        ax.set_xlabel(axis_label(branch.parameter) if model_clearance is None else f"{branch.parameter} (model units)")
    if not ax.get_ylabel():
        ax.set_ylabel("r = radial displacement / clearance" if model_clearance is None else
                      f"r at contact {branch.params.contacts[0].name} (model units; clearance {model_clearance:g})")
    if not ax.get_title():
        ax.set_title(branch_title(branch), fontsize="medium")
    _dedupe_legend(ax)
    return ax


def _axes_state(ax) -> dict:
    """What the branches drawn on ``ax`` share: the special-point table's rows and artist, the r > 5 band."""
    state = getattr(ax, "_rotorrub_branches", None)
    if state is None:
        state = {"rows": [], "table": None, "band": None, "band_top": 0.0}
        ax._rotorrub_branches = state
    return state


def _figure_numbers(ax) -> dict:
    """The special points' numbering of ``ax``'s figure: unique over all its panels."""
    fig = ax.figure
    numbers = getattr(fig, "_rotorrub_special_numbers", None)
    if numbers is None:
        numbers = {"next": 1}
        fig._rotorrub_special_numbers = numbers
    return numbers


def _dedupe_legend(ax):
    handles, labels = ax.get_legend_handles_labels()
    unique = {}
    for h, lab in zip(handles, labels):
        unique.setdefault(lab, h)
    ax.legend(unique.values(), unique.keys(), fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))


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
    clearance = 1.0
    for b in branches if isinstance(branches, (list, tuple)) else [branches]:
        if b.points:
            plot_branch(b, ax=ax)
            clearance = _clearance(b) or clearance
    ax.axhline(clearance, color="grey", lw=0.6, ls=":")
    if title:
        ax.set_title(title)
    path = Path(path)
    fig.savefig(path, dpi=130)
    return path


def _panel_values(ds, x: str) -> dict:
    """The model parameters a (selected, one-panel) sweep Dataset holds fixed, besides ``x``."""
    values = dict(ds.attrs.get("parameters") or {})
    for name in ds.coords:
        if name != x and ds[name].ndim == 0:
            v = ds[name].values.item()
            values[name] = v.decode() if isinstance(v, bytes) else v
    return values


def matching_branches(branches, values: dict, x: str) -> list:
    """The branches whose parameters equal ``values`` on every model parameter besides ``x`` (to 1e-9)."""
    out = []
    for b in branches:
        p = b.params.to_dict()
        same = True
        for name, v in values.items():
            if name == x or name not in p:
                continue
            w = p[name]
            if isinstance(v, str) or isinstance(w, str):
                same = same and str(v) == str(w)
            else:
                same = same and abs(float(v) - float(w)) <= 1e-9 * max(1.0, abs(float(w)))
        if same:
            out.append(b)
    return out


def overlay_panels(ds, branches, x: str | None = None, select: dict | None = None, title: str | None = None) -> Figure:
    """Bifurcation diagrams of a sweep with the continued branches of the same parameters drawn on top.

    One panel per value of the sweep's second swept parameter (after
    ``select``); on each, the branches (of a :func:`~rotorrub.continuation.study.open_branches`
    set, or a list) whose model parameters equal the panel's on everything but
    ``x``: stable solid, unstable dashed, special points marked and labelled.
    No branch matching any panel is a :class:`~rotorrub.model.parameters.ParameterError`.
    """
    from ..model.parameters import ParameterError
    from .study import _default_x, _family, _select, plot_bifurcation

    branches = list(getattr(branches, "branches", branches))
    x = _default_x(ds, x)
    ds = _select(ds, select)
    fam = _family(ds, x)
    panels = [ds] if not fam else [ds.isel({fam[0]: i}) for i in range(ds.sizes[fam[0]])][:6]
    fig = Figure(figsize=(6.5 * len(panels), 5.5), layout="constrained")
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    colors = ["tab:green", "tab:purple", "tab:orange", "tab:blue", "tab:red"]
    drawn = 0
    for ax, panel in zip(axes, panels):
        plot_bifurcation(panel, x=x, ax=ax)
        mine = [b for b in matching_branches(branches, _panel_values(panel, x), x) if b.parameter == x]
        for i, b in enumerate(mine):
            if b.points:
                plot_branch(b, ax=ax, color=colors[i % len(colors)])
                drawn += 1
        if fam:
            v = panel[fam[0]].values.item()
            ax.set_title(f"{ax.get_title()}\n{fam[0]} = {v:g}" if isinstance(v, float) else f"{fam[0]} = {v}",
                         fontsize="small")
    if not drawn:
        raise ParameterError("branches", f"no stored branch in {x} has the parameters of the diagram "
                                         f"({', '.join(f'{k} = {v}' for k, v in _panel_values(panels[0], x).items())}); "
                                         "allowed: a branch store of the same model parameters")
    if title:
        fig.suptitle(title, fontsize="medium")
    return fig


def save_overlay_figure(ds, branches, out, x: str | None = None, select: dict | None = None, dpi: int = 150) -> Path:
    """:func:`overlay_panels` written to ``out`` (``.png``, ``.pdf`` or ``.svg``)."""
    from ..model.parameters import ParameterError

    out = Path(out)
    if out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise ParameterError("out", f"got {str(out)!r}; allowed: a file name ending in .png, .pdf, .svg")
    fig = overlay_panels(ds, branches, x=x, select=select)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)
    return out


#: ``plot(branch, ax=ax)``: the branch on ``ax`` (what ``Branch.plot`` did before 0.4)
plot = plot_branch


__all__ = ["VALIDITY_RADIUS", "axis_label", "branch_title", "plot", "plot_branch", "overlay_figure", "overlay_panels", "save_overlay_figure", "matching_branches",
           "save_branch_figure", "MARKERS"]
