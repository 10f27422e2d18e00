"""Figures of a stored study (the paper's Figs. 3–5 and 8, docs/model.md §5), from its Dataset alone.

Every function takes the Dataset of :func:`rotorrub.study.store.open_results` and
returns a :class:`matplotlib.figure.Figure` (object API, Agg; no global
settings are touched). The x-axis is a swept parameter (``x``, default:
``speed`` when swept, else the first axis). A second swept parameter gives the
*family* view (one curve or panel per value) or, for
:func:`plot_bifurcation3d`, the third axis; further swept parameters must be
fixed with ``select={"mu": 0.1}`` (nearest value). Only points whose results
are stored and whose run succeeded are drawn.

* :func:`plot_bifurcation` — Poincaré radius ``r = sqrt(φx² + φy²)`` against
  the parameter (Figs. 5a, 8a);
* :func:`plot_bifurcation3d` — the same over two parameters in 3-D (Figs. 3, 4);
* :func:`plot_waterfall` — full-spectrum amplitude over (parameter, signed
  frequency), forward whirl above zero, backward below (Figs. 5c, 8c);
* :func:`plot_lyapunov` — the Lyapunov spectrum against the parameter (Figs. 5b, 8b);
* :func:`plot_motion_map` — the motion class over one or two parameters.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from ..analysis.validity import OUTSIDE as OUTSIDE_VALIDITY
from ..model.overhung import BUILTIN_MAX_PENETRATION
from ..model.parameters import ParameterError
from ..vocabulary import Motion, Periodicity, PointStatus

KINDS = ("bifurcation", "bifurcation3d", "waterfall", "lyapunov", "motion-map")
#: Okabe–Ito colours: told apart with any colour vision, each with enough contrast on white
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#999999")
MOTION_COLORS = {
    Motion.NOT_ANALYSED: "#dddddd",
    Motion.NO_CONTACT: "#0072B2",
    Motion.BOUNCING: "#E69F00",
    Motion.FULL_RUB_FORWARD: "#009E73",
    Motion.FULL_RUB_BACKWARD: "#D55E00",
}


def family_colour(i: int, n: int) -> str:
    """The colour of the ``i``-th of ``n`` family members (:data:`PALETTE`; no pale yellow at the end of a map)."""
    return PALETTE[i % len(PALETTE)]
FAMILY_PANELS = 6


# ---------------------------------------------------------------- selection helpers


def swept(ds) -> list[str]:
    """The swept parameters of a results Dataset, in grid order."""
    return list(ds.attrs.get("swept", [d for d in ds["done"].dims]))


def _default_x(ds, x: str | None) -> str:
    dims = swept(ds)
    if x is None:
        if not dims:
            raise ParameterError("x", "the study has no swept parameter to plot against")
        return "speed" if "speed" in dims else dims[0]
    if x not in dims:
        raise ParameterError("x", f"got {x!r}; allowed: {', '.join(dims)}")
    if ds[x].dtype.kind not in "fi":
        numeric = [d for d in dims if ds[d].dtype.kind in "fi"]
        raise ParameterError("x", f"got {x!r}, not numeric; allowed: {', '.join(numeric) or 'none'}")
    return x


def _select(ds, select: dict[str, Any] | None):
    """Fix swept parameters (nearest value) and the multi-start ``start`` index."""
    if not select:
        return ds
    dims = swept(ds) + (["start"] if "start" in ds.dims else [])
    out = ds
    for key, value in select.items():
        if key not in dims:
            raise ParameterError("select", f"got {key!r}; allowed: {', '.join(dims)}")
        if key == "start":
            out = out.isel(start=int(value))
        elif out[key].dtype.kind in "fi":
            out = out.sel({key: float(value)}, method="nearest")
        else:
            out = out.sel({key: value})
    return out


def _family(ds, x: str, allow: int = 1) -> list[str]:
    """The swept parameters left besides ``x`` after selection (at most ``allow``)."""
    rest = [d for d in swept(ds) if d != x and d in ds["done"].dims]
    if len(rest) > allow:
        raise ParameterError(
            "select", f"{len(rest)} more swept parameters ({', '.join(rest)}) besides {x!r}; "
            f"allowed: at most {allow} (fix the others with --select NAME=VALUE)")
    return rest


def label(ds, name: str) -> str:
    """Axis label of a coordinate or variable from its attributes: ``symbol (name) [units]``."""
    attrs = ds[name].attrs
    sym = attrs.get("symbol")
    text = f"{sym} ({name})" if sym else attrs.get("long_name", name)
    units = attrs.get("units")
    if units and units != "1":
        text += f" [{units}]"
    return text


#: the symbols a title names the operating point by
_SYMBOLS = {"speed": "Ω", "e": "ê", "mu": "μ"}


def _title(ds, extra: str = "") -> str:
    """The study's title, the operating point it shows — the fixed speed, ê and μ, and every swept parameter
    the selection fixed (``--select mu=0.1``: ``μ = 0.1``), the start of a multi-start point — and the strategy."""
    p = ds.attrs.get("parameters", {})
    sweep = swept(ds)
    point = [f"{_SYMBOLS[k]} = {p[k]:g}" for k in _SYMBOLS
             if k in p and k not in sweep and isinstance(p[k], (int, float)) and not isinstance(p[k], bool)]
    for name in sweep:  # chosen by the selection: a coordinate of one value
        if name in ds.coords and ds[name].ndim == 0:
            v = ds[name].values.item()
            v = v.decode() if isinstance(v, bytes) else v
            point.append(f"{_SYMBOLS.get(name, name)} = {v:g}" if isinstance(v, float) else f"{name} = {v}")
    if "start" in ds.coords and ds["start"].ndim == 0:
        point.append(f"start {int(ds['start'].values)}")
    parts = [ds.attrs.get("title", "")]
    if point:
        parts.append(", ".join(point))
    strategy = ds.attrs.get("strategy")
    if strategy:
        parts.append(f"start: {strategy}")
    if extra:
        parts.append(extra)
    return "  ·  ".join(s for s in parts if s)


def _valid(ds):
    """Mask of stored, successful runs (over the grid and ``start``)."""
    ok = ds["status"] == int(PointStatus.OK)
    return ok & ds["done"]


def _coord_values(ds, name: str) -> np.ndarray:
    return np.asarray(ds[name].values)


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, (float, int, np.floating, np.integer)) else str(v)


# ---------------------------------------------------------------- bifurcation


def _poincare_radius(ds):
    pc = ds["poincare"]
    return np.hypot(pc.sel(state="phi_x"), pc.sel(state="phi_y"))


def _scatter_points(ds, x: str):
    """``(x values, r values)`` of every stored Poincaré point of a (x [, start]) Dataset."""
    r = _poincare_radius(ds).where(_valid(ds))
    r = r.transpose(x, ...).values.reshape(ds.sizes[x], -1)
    xs = np.repeat(_coord_values(ds, x)[:, None], r.shape[1], axis=1)
    keep = np.isfinite(r)
    return xs[keep], r[keep]


def is_model_store(ds) -> bool:
    """Whether ``ds`` is the store of a ``[model]`` study (one set of variables per contact, docs/models.md §5)."""
    return "contact" in ds.dims and "contact_r_max" in ds


def _contact_clearances(ds) -> list[float]:
    """Each contact's clearance in model units (the study's fixed values; the first contact's is the length unit)."""
    p = ds.attrs.get("parameters", {})
    n = ds.sizes["contact"]
    return [float(p.get(f"contact[{i}].clearance", p.get("clearance", 1.0) if i == 0 else np.nan)) for i in range(n)]


def model_physical_dataset(ds):
    """A copy of a model store in SI display units, from the model's scales the store records (``model_scales``).

    The model's length unit is ``length_m`` metres, its time unit ``time_s``
    seconds (docs/ndof.md §1: L the first clearance, T = 1/ω1), so the
    ``speed`` coordinate Ω T becomes rpm = speed · 60 / (2π T) and the contact
    radii ``contact_r_max``/``contact_r_min`` (r / L) become µm = r · L · 1e6;
    ``attrs["contact_clearance"]`` is each clearance in µm. A model without
    SI scales (a Python model that gives none) is refused naming ``units``.
    """
    if not is_model_store(ds):
        raise ParameterError("units", "si needs a study with a [machine] table or a [model] store; allowed: nd")
    sc = ds.attrs.get("model_scales")
    if not sc:
        raise ParameterError("units", "si: the store's model has no SI scales (model.scales); allowed: nd")
    um = float(sc["length_m"]) * 1e6
    rpm = 60.0 / (2.0 * np.pi * float(sc["time_s"]))
    out = ds.copy()
    if "speed" in out.coords:
        out = out.assign_coords(speed=out["speed"] * rpm)
        out["speed"].attrs.update({"long_name": "spin speed", "symbol": "Ω", "units": "rpm"})
    for name in ("contact_r_max", "contact_r_min", "contact_penetration_max", "probe_r_max", "probe_r_min"):
        if name not in out:
            continue
        attrs = dict(out[name].attrs, units="µm")
        out[name] = out[name] * um
        out[name].attrs.update(attrs)
    out.attrs["contact_clearance"] = [c * um for c in _contact_clearances(ds)]
    out.attrs["units_system"] = "si"
    return out


def _plot_contact_bifurcation(ds, x: str, fam: list[str], ax) -> None:
    """A model store's bifurcation diagram: the steady r range [r_min, r_max] at each contact, by whirl direction."""
    if fam:
        raise ParameterError("select", f"a model store's bifurcation has one swept parameter besides {x!r}; "
                             f"fix {', '.join(fam)} with --select NAME=VALUE")
    clear = ds.attrs.get("contact_clearance") or _contact_clearances(ds)
    names = [str(v) for v in ds["contact"].values]
    ok = _valid(ds)
    drawn = set()
    for k, name in enumerate(names):
        c = ds.isel(contact=k)
        whirl = c["contact_whirl_speed"] if "contact_whirl_speed" in c else None
        for backward, colour, text in ((False, PALETTE[0], "forward whirl"), (True, PALETTE[1], "backward whirl")):
            keep = ok if whirl is None else ok & ((whirl < 0) == backward)
            lo = c["contact_r_min"].where(keep).transpose(x, ...).values.reshape(ds.sizes[x], -1)
            hi = c["contact_r_max"].where(keep).transpose(x, ...).values.reshape(ds.sizes[x], -1)
            xs = np.repeat(_coord_values(ds, x)[:, None], lo.shape[1], axis=1)
            m = np.isfinite(lo) & np.isfinite(hi)
            if not m.any():
                continue
            lab = text if len(names) == 1 else f"{name}: {text}"
            ax.vlines(xs[m], lo[m], hi[m], color=colour, lw=2.0)
            ax.plot(np.r_[xs[m], xs[m]], np.r_[lo[m], hi[m]], "_", ms=6, color=colour, label=lab)
            drawn.add(lab)
        if np.isfinite(clear[k]):
            ax.axhline(clear[k], color="0.6", lw=0.8, ls="--",
                       label="clearance" if len(names) == 1 else f"{name}: clearance")
    _shade_outside_validity(ds, x, ok, ax)
    ax.legend(fontsize="small", loc="best")
    ax.set_xlabel(label(ds, x))
    units = ds["contact_r_max"].attrs.get("units", "model length")
    where = names[0] if len(names) == 1 else "each contact"
    ax.set_ylabel(f"r at {where}: steady range r_min–r_max [{units}]")
    lo = float(ds["contact_r_min"].where(ok).min())
    hi = float(ds["contact_r_max"].where(ok).max())
    if lo > 0 and hi / lo > 20:  # backward whirl at tens of clearances beside orbits inside it
        ax.set_yscale("log")


def _shade_outside_validity(ds, x: str, ok, ax) -> None:
    """Shade the values of ``x`` where a stored run is outside its contact model's validity at any contact
    (``contact_outside_validity``: penetration beyond ``max_penetration``, docs/models.md, "Validity")."""
    if "contact_outside_validity" not in ds:
        return
    flag = (ds["contact_outside_validity"] == 1).where(ok, False).any("contact")
    flag = flag.any([d for d in flag.dims if d != x]) if len(flag.dims) > 1 else flag
    xs = _coord_values(ds, x)
    if not flag.values.any() or not np.issubdtype(xs.dtype, np.number):
        return
    lo, hi = _cells(np.asarray(xs, dtype=float))
    lab = OUTSIDE_VALIDITY
    for i in np.nonzero(flag.transpose(x).values)[0]:
        ax.axvspan(lo[i], hi[i], color="0.85", alpha=0.6, zorder=0, lw=0, label=lab)
        lab = "_outside"


def _cells(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper edges of cells centred on the values ``v`` (midpoints; half a step beyond the ends)."""
    order = np.argsort(v)
    s = v[order]
    mid = 0.5 * (s[1:] + s[:-1])
    step = mid[0] - s[0] if s.size > 1 else 0.5
    e = np.r_[s[0] - step, mid, s[-1] + (s[-1] - mid[-1] if s.size > 1 else 0.5)]
    lo, hi = np.empty_like(v), np.empty_like(v)
    lo[order], hi[order] = e[:-1], e[1:]
    return lo, hi


def plot_bifurcation(ds, x: str | None = None, select: dict | None = None, ax=None,
                     marker_size: float = 1.5, color: str = "k") -> Figure:
    """Poincaré radius against a swept parameter; a second swept parameter gives a family of colours.

    A model store (:func:`is_model_store`) draws the steady r range at each contact instead, forward and
    backward whirl apart, with each clearance dashed."""
    x = _default_x(ds, x)
    ds = _select(ds, select)
    if is_model_store(ds):
        fig, ax = _figure_axes(ax, (8, 5))
        _plot_contact_bifurcation(ds, x, _family(ds, x), ax)
        ax.set_title(_title(ds), fontsize="medium")
        return fig
    fam = _family(ds, x)
    fig, ax = _figure_axes(ax, (8, 5))
    if not fam:
        xs, rs = _scatter_points(ds, x)
        ax.plot(xs, rs, ".", ms=marker_size, color=color, rasterized=True)
    else:
        name = fam[0]
        values = _coord_values(ds, name)
        for i, v in enumerate(values):
            xs, rs = _scatter_points(ds.isel({name: i}), x)
            c = family_colour(i, len(values))
            ax.plot(xs, rs, ".", ms=marker_size, color=c, label=f"{name} = {_fmt(v)}", rasterized=True)
        ax.legend(markerscale=6, fontsize="small", loc="best")
    clearance = ds.attrs.get("clearance", 1.0)
    ax.axhline(clearance, color="0.6", lw=0.8, ls="--", label="_clearance")
    # the built-in's rule in the terms of every model: penetration r − 1 ≤ 4 clearances, r ≤ 5 (docs/models.md)
    limit = clearance * (1.0 + BUILTIN_MAX_PENETRATION)
    top = ax.get_ylim()[1]
    if top > limit:
        ax.axhspan(limit, top, color="0.85", alpha=0.6, zorder=0, lw=0,
                   label=f"r > {1.0 + BUILTIN_MAX_PENETRATION:g} clearances: {OUTSIDE_VALIDITY}")
        ax.set_ylim(top=top)
        ax.legend(markerscale=6, fontsize="small", loc="best")
    ax.set_xlabel(label(ds, x))
    units = ds["poincare"].attrs.get("units", "1")  # µm at the stator for --units si (docs/units.md)
    ax.set_ylabel("Poincaré r = sqrt(φx² + φy²)" + (f" [{units}]" if units != "1" else ""))
    ax.set_title(_title(ds), fontsize="medium")
    return fig


def plot_bifurcation3d(ds, x: str | None = None, y: str | None = None, select: dict | None = None,
                       marker_size: float = 1.0) -> Figure:
    """Poincaré radius over two swept parameters in 3-D: one line of points per value of ``y``."""
    x = _default_x(ds, x)
    ds = _select(ds, select)
    fam = _family(ds, x)
    if y is None:
        if not fam:
            raise ParameterError("kind", "bifurcation3d needs a second swept parameter; allowed: bifurcation for a 1-D study")
        y = fam[0]
    elif y not in fam:
        raise ParameterError("y", f"got {y!r}; allowed: {', '.join(fam) or 'none'}")
    from mpl_toolkits.mplot3d import Axes3D  # noqa: F401  (registers the projection)

    fig = Figure(figsize=(9, 7), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    values = _coord_values(ds, y)
    for i, v in enumerate(values):
        xs, rs = _scatter_points(ds.isel({y: i}), x)
        yv = float(v) if np.asarray(values).dtype.kind in "fi" else float(i)
        ax.scatter(xs, np.full_like(xs, yv, dtype=float), rs, s=marker_size,
                   color=family_colour(i, len(values)), depthshade=False, rasterized=True)
    ax.set_xlabel(label(ds, x))
    ax.set_ylabel(label(ds, y))
    if np.asarray(values).dtype.kind not in "fi":
        ax.set_yticks(range(len(values)), [str(v) for v in values])
    ax.set_zlabel("Poincaré r")
    ax.set_title(_title(ds), fontsize="medium")
    return fig


# ---------------------------------------------------------------- waterfall


def _panels(ds, x: str, kind: str):
    """``[(title, sub-dataset)]``: one panel per value of a second swept parameter (at most 6)."""
    fam = _family(ds, x)
    if not fam:
        return [("", ds)]
    name = fam[0]
    values = _coord_values(ds, name)
    if len(values) > FAMILY_PANELS:
        raise ParameterError("select", f"{kind}: {len(values)} values of {name!r}; allowed: at most "
                             f"{FAMILY_PANELS} panels (fix it with --select {name}=VALUE)")
    return [(f"{name} = {_fmt(v)}", ds.isel({name: i})) for i, v in enumerate(values)]


def _first_start(ds):
    return ds.isel(start=0) if "start" in ds.dims else ds


def plot_waterfall(ds, x: str | None = None, select: dict | None = None, fmin: float | None = None,
                   fmax: float | None = None, floor: float = 1e-4) -> Figure:
    """Full-spectrum amplitude over (swept parameter, signed frequency) as an image, log colour.

    Positive frequencies are forward whirl, negative backward (docs/model.md §3);
    the dashed lines mark ``±`` the spin speed when ``x`` is the speed.
    Multi-start studies show ``start = 0`` unless ``select`` names another.
    """
    if "spectrum" not in ds:
        raise ParameterError("kind", "waterfall needs the spectrum; allowed: a study with [analysis] spectrum = true")
    x = _default_x(ds, x)
    ds = _first_start(_select(ds, select))
    panels = _panels(ds, x, "waterfall")
    fig = Figure(figsize=(8, 3.2 * len(panels) + 1.2), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0])
    freq = _coord_values(ds, "frequency")
    lo = freq[0] if fmin is None else fmin
    hi = freq[-1] if fmax is None else fmax
    sel = (freq >= lo) & (freq <= hi)
    mesh = None
    for ax, (title, sub) in zip(axes, panels):
        amp = sub["spectrum"].where(_valid(sub)).transpose(x, "frequency").values[:, sel].astype(float)
        xs = _coord_values(sub, x).astype(float)
        order = np.argsort(xs)
        amp, xs = amp[order], xs[order]
        vmax = np.nanmax(amp) if np.isfinite(amp).any() else 1.0
        img = np.clip(np.nan_to_num(amp, nan=floor * vmax), floor * vmax, None)
        mesh = ax.pcolormesh(_edges(xs), _edges(freq[sel]), img.T, shading="flat",
                             norm=LogNorm(vmin=floor * vmax, vmax=vmax), cmap="magma", rasterized=True)
        if x == "speed":
            ax.plot(xs, xs, color="w", lw=0.6, ls="--")
            ax.plot(xs, -xs, color="w", lw=0.6, ls="--")
            ax.set_ylim(lo, hi)
        ax.axhline(0.0, color="0.8", lw=0.5)
        ax.set_ylabel("frequency ω (+ FW, − BW)")
        if title:
            ax.set_title(title, fontsize="small")
    axes[-1].set_xlabel(label(ds, x))
    if mesh is not None:
        fig.colorbar(mesh, ax=list(axes), label="full-spectrum amplitude")
    fig.suptitle(_title(ds), fontsize="medium")
    return fig


def _edges(v: np.ndarray) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


# ---------------------------------------------------------------- Lyapunov


def plot_lyapunov(ds, x: str | None = None, select: dict | None = None, error_bars: bool = False) -> Figure:
    """The four Lyapunov exponents against a swept parameter (one panel per family value)."""
    if "lyapunov" not in ds:
        raise ParameterError("kind", "lyapunov needs the exponents; allowed: a study with [analysis] lyapunov = true")
    x = _default_x(ds, x)
    ds = _first_start(_select(ds, select))
    panels = _panels(ds, x, "lyapunov")
    fig = Figure(figsize=(8, 3.0 * len(panels) + 1.0), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(panels), 1, sharex=True, squeeze=False)[:, 0])
    colors = ["tab:red", "tab:blue", "tab:green", "tab:purple"]
    for ax, (title, sub) in zip(axes, panels):
        lam = sub["lyapunov"].where(_valid(sub)).transpose(x, "exponent").values
        err = sub["lyapunov_error"].where(_valid(sub)).transpose(x, "exponent").values if error_bars else None
        xs = _coord_values(sub, x).astype(float)
        order = np.argsort(xs)
        for k in range(lam.shape[1]):
            if err is not None:
                ax.errorbar(xs[order], lam[order, k], yerr=err[order, k], color=colors[k % 4], lw=0.9,
                            label=f"λ{k + 1}")
            else:
                ax.plot(xs[order], lam[order, k], ".-", ms=2.5, lw=0.8, color=colors[k % 4], label=f"λ{k + 1}")
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_ylabel("Lyapunov exponent")
        if title:
            ax.set_title(title, fontsize="small")
    axes[0].legend(ncols=4, fontsize="small", loc="best")
    axes[-1].set_xlabel(label(ds, x))
    fig.suptitle(_title(ds), fontsize="medium")
    return fig


# ---------------------------------------------------------------- motion map


def plot_motion_map(ds, x: str | None = None, y: str | None = None, select: dict | None = None) -> Figure:
    """The motion class over one (a strip) or two swept parameters; failed runs hatched grey."""
    if "motion" not in ds:
        raise ParameterError("kind", "motion-map needs the motion class; allowed: a study with [analysis] motion = true")
    x = _default_x(ds, x)
    ds = _first_start(_select(ds, select))
    fam = _family(ds, x)
    if y is not None and y not in fam:
        raise ParameterError("y", f"got {y!r}; allowed: {', '.join(fam) or 'none'}")
    y = y or (fam[0] if fam else None)
    codes = ds["motion"].where(_valid(ds), int(Motion.NOT_ANALYSED))
    failed = (ds["status"] == int(PointStatus.FAILED)) & ds["done"]
    if y is None:
        grid = codes.values[None, :].astype(float)
        fail = failed.values[None, :]
        ys = np.array([0.0])
    else:
        grid = codes.transpose(y, x).values.astype(float)
        fail = failed.transpose(y, x).values
        ys = _coord_values(ds, y)
    xs = _coord_values(ds, x).astype(float)
    ox = np.argsort(xs)
    grid, fail, xs = grid[:, ox], fail[:, ox], xs[ox]
    # the y values are categories (μ ∈ {0, 0.1} is two rows, not a continuous axis from −0.05 to 0.15)
    oy = np.argsort(ys.astype(float)) if ys.dtype.kind in "fi" else np.arange(len(ys))
    grid, fail = grid[oy], fail[oy]
    yv = np.arange(len(ys), dtype=float)
    unsettled = None
    if "periodicity" in ds:
        valid = _valid(ds)
        per = np.asarray((ds["periodicity"].values[None, :] if y is None
                          else ds["periodicity"].transpose(y, x).values), dtype=object)
        ok = np.asarray(valid.values[None, :] if y is None else valid.transpose(y, x).values)
        per = np.where(ok, per, "")[:, ox][oy]
        unsettled = np.asarray(per, dtype=object) == Periodicity.UNSETTLED.label()
    cmap = ListedColormap([MOTION_COLORS[m] for m in Motion])
    norm = BoundaryNorm(np.arange(len(Motion) + 1) - 0.5, cmap.N)
    fig = Figure(figsize=(8, 2.2 if y is None else 5.5), layout="constrained")
    ax = fig.add_subplot()
    ax.pcolormesh(_edges(xs), _edges(yv), grid, cmap=cmap, norm=norm, shading="flat")
    extra = []
    if fail.any():
        fy, fx = np.nonzero(fail)
        extra += ax.plot(xs[fx], yv[fy], "x", color="k", ms=4, ls="none", label="failed")
    if unsettled is not None and unsettled.any():
        uy, ux = np.nonzero(unsettled)
        extra += ax.plot(xs[ux], yv[uy], "o", mfc="none", mec="k", ms=4, ls="none",
                         label=f"unsettled ({int(unsettled.sum())}): still drifting")
    present = sorted(set(int(c) for c in np.unique(grid)))
    handles = [Patch(color=MOTION_COLORS[Motion(c)], label=Motion(c).label.replace("_", " "))
               for c in present] + extra
    ax.legend(handles=handles, fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_xlabel(label(ds, x))
    if y is None:
        ax.set_yticks([])
    else:
        ax.set_ylabel(label(ds, y))
        every = max(1, int(np.ceil(len(ys) / 12)))
        ax.set_yticks(yv[::every], [f"{v:g}" if isinstance(v, (float, np.floating)) else str(v)
                                    for v in ys[oy]][::every])
    ax.set_title(_title(ds), fontsize="medium")
    return fig


# ---------------------------------------------------------------- dispatch


def _figure_axes(ax, size):
    if ax is not None:
        return ax.figure, ax
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot()


def _colormap(name: str):
    from matplotlib import colormaps

    return colormaps[name]


PLOTTERS = {
    "bifurcation": plot_bifurcation,
    "bifurcation3d": plot_bifurcation3d,
    "waterfall": plot_waterfall,
    "lyapunov": plot_lyapunov,
    "motion-map": plot_motion_map,
}

FORMATS = (".png", ".pdf", ".svg")


def plot_study(ds, kind: str, **options) -> Figure:
    """The figure ``kind`` (one of :data:`KINDS`) of a results Dataset."""
    if kind not in PLOTTERS:
        raise ParameterError("kind", f"got {kind!r}; allowed: {', '.join(KINDS)}")
    return PLOTTERS[kind](ds, **options)


def save_study_figure(ds, kind: str, out: str | Path, dpi: int = 150, **options) -> Path:
    """Draw ``kind`` and write it to ``out`` (``.png``, ``.pdf`` or ``.svg``)."""
    out = Path(out)
    if out.suffix.lower() not in FORMATS:
        raise ParameterError("out", f"got {str(out)!r}; allowed: a file name ending in {', '.join(FORMATS)}")
    fig = plot_study(ds, kind, **options)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=dpi)
    return out


__all__ = [
    "KINDS",
    "is_model_store",
    "model_physical_dataset",
    "plot_bifurcation",
    "plot_bifurcation3d",
    "plot_lyapunov",
    "plot_motion_map",
    "plot_study",
    "plot_waterfall",
    "save_study_figure",
    "swept",
]
