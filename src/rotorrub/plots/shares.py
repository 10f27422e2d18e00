"""Attractor shares along a parameter: a stacked plot of the shares and each share with its Wilson 95 % interval."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .basin import _COLOURS, _EXTRA

_AXIS = {"speed": "Ω̂ (spin speed / natural frequency)", "e": "ê (unbalance / clearance)", "mu": "μ (friction)"}


def _colours(shares) -> list[str]:
    """One colour per attractor: its motion class's (the basin map's), later ones of a class from a spare list."""
    out, used, extra = [], set(), iter(_EXTRA * 8)
    for t in shares.tracks:
        from ..vocabulary import Motion

        c = _COLOURS.get(Motion(t["motion"]).label, next(extra))
        while c in used:
            c = next(extra)
        used.add(c)
        out.append(c)
    return out


def shares_figure(shares) -> Figure:
    """Top: the shares stacked against the parameter; bottom: each share with its Wilson 95 % band."""
    from ..vocabulary import Motion

    share, low, high = shares.shares()
    x = shares.values
    colours = _colours(shares)
    names = [f"{k}: {Motion(t['motion']).label} ({ {1: 'fwd', -1: 'bwd'}.get(t['whirl'], '-') })"
             for k, t in enumerate(shares.tracks)]
    fig = Figure(figsize=(8, 7), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    stacked = np.nan_to_num(share.T)
    if stacked.size:
        top.stackplot(x, stacked, colors=colours, labels=names, step="mid", alpha=0.9)  # one step a value
    top.set_ylim(0, 1)
    top.set_ylabel("share of the disturbed starts")
    top.legend(loc="upper center", bbox_to_anchor=(0.5, 1.25), ncol=3, fontsize=8)
    for k, c in enumerate(colours):
        alive = np.zeros(x.size, dtype=bool)
        alive[shares.tracks[k]["index"]] = True
        y = np.where(alive, share[:, k], np.nan)
        bottom.fill_between(x, np.where(alive, low[:, k], np.nan), np.where(alive, high[:, k], np.nan),
                            color=c, alpha=0.25, lw=0)
        bottom.errorbar(x, y, yerr=[y - np.where(alive, low[:, k], np.nan), np.where(alive, high[:, k], np.nan) - y],
                        fmt="o-", color=c, ms=3, lw=1.2, capsize=2)
    bottom.set_ylim(0, 1)
    bottom.set_ylabel("share, Wilson 95 % band")
    bottom.set_xlabel(_AXIS.get(shares.along, shares.along))
    point = shares.point()
    point = point.get("values", point)  # a model's describe() holds its values apart
    what = shares.disturbance.text() if shares.disturbance else "given starts"
    fixed = ", ".join(f"{k} = {point[k]:g}" for k in ("e", "mu", "speed") if k in point and k != shares.along)
    fig.suptitle(f"attractor shares along {shares.along}: {fixed}; {shares.draws.shape[0]} starts from {what}",
                 fontsize=9)
    return fig


def save_shares_figure(shares, path) -> Path:
    """Write :func:`shares_figure` to ``path`` (format from the suffix)."""
    path = Path(path)
    shares_figure(shares).savefig(path, dpi=120)
    return path


__all__ = ["save_shares_figure", "shares_figure"]
