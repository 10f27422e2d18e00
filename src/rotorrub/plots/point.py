"""The paper's Fig. 6/9 panel for one operating point.

Orbit of the disc centre ``(X, Y) = (φy, −φx)`` (docs/model.md §3) with the
clearance circle ``r = 1`` and the Poincaré points on top; the radial
displacement ``r(τ)`` over the kept window; and the full spectrum of
``Z = X + iY`` with forward (+) and backward (−) components. Any other model
(docs/models.md): the same panel at its first contact, ``(x, y)`` relative to
the stator centre and the clearance circle.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..solver.simulate import Response


def start_text(response: Response) -> str:
    """Where the run started: ``"from rest"`` or ``"from x0 = (φx, φy, φx', φy')"``."""
    x0 = tuple(response.settings.x0)
    if not any(x0):
        return "from rest"
    return "from x0 = (" + ", ".join(f"{v:.3f}" for v in x0) + ")"


def zoom_window(spec, peaks, speed: float) -> tuple[float, float]:
    """The frequency range of the zoom panel: around the strongest peak off the spin (the whirl), 20 bins each side.

    Where every peak is at the spin, around the spin. The window is narrower
    than the full panel's ``±3Ω`` always (it is a zoom).
    """
    res = float(spec.resolution)
    off = [pk for pk in peaks if abs(pk["frequency"] - speed) > 2.0 * res]
    centre = (off[0] if off else peaks[0])["frequency"] if peaks else speed
    half = min(max(20.0 * res, 0.1), 0.5 * speed)
    return centre - half, centre + half


def point_figure(response: Response, n_peaks: int = 4, start: str | None = None) -> Figure:
    """A 2×2 figure: orbit + Poincaré section, r(τ), full spectrum, spectrum zoom.

    ``start`` says where the run began in the title (default :func:`start_text`).
    """
    from ..analysis.spectrum import find_peaks, full_spectrum

    p = response.params
    fig = Figure(figsize=(11, 8.5), layout="constrained")
    axes = fig.subplots(2, 2)
    c = response.clearance
    if p is not None:
        X, Y = response.y[:, 1], -response.y[:, 0]
        pc = response.poincare
        PX, PY = pc[:, 1], -pc[:, 0]
        labels, where = ("X = φ̂y", "Y = −φ̂x"), "the disc centre"
    else:
        obs = response.contacts()[0]
        n = response.samples_per_period
        X, Y, PX, PY = obs.x, obs.y, obs.x[n - 1 :: n], obs.y[n - 1 :: n]
        labels, where = ("x", "y"), f"contact {response.model.contacts[0].name}"
    ax = axes[0, 0]
    ax.plot(X, Y, lw=0.4, color="tab:blue", label="orbit")
    ax.plot(PX, PY, ".", color="tab:red", ms=4, label="Poincaré section")
    circle = np.linspace(0, 2 * np.pi, 361)
    ax.plot(c * np.cos(circle), c * np.sin(circle), "k--", lw=0.8, label=f"clearance r = {c:g}")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(labels[0])
    ax.set_ylabel(labels[1])
    ax.set_title(f"orbit of {where}")
    ax.legend(loc="upper right", fontsize=8)

    ax = axes[0, 1]
    ax.plot(response.t, response.r, lw=0.5)
    ax.axhline(c, color="k", ls="--", lw=0.8)
    ax.set_xlabel("τ")
    ax.set_ylabel("r̂")
    ax.set_title("radial displacement, kept window")

    spec = full_spectrum(response)
    peaks = find_peaks(spec, n=n_peaks)
    speed = response.model.speed
    lo, hi = zoom_window(spec, peaks, speed)
    for ax, (a, b) in ((axes[1, 0], (-3.0 * speed, 3.0 * speed)), (axes[1, 1], (lo, hi))):
        ax.semilogy(spec.frequency, np.maximum(spec.amplitude, 1e-12), lw=0.7)
        for pk in peaks:
            if a <= pk["frequency"] <= b:
                ax.annotate(f"{pk['frequency']:+.3f}", (pk["frequency"], pk["amplitude"]),
                            textcoords="offset points", xytext=(0, 4), ha="center", fontsize=7)
        ax.set_xlabel("frequency ω / ωn  (+ forward, − backward)")
        ax.set_ylabel("|Z(ω)|")
        ax.set_xlim(a, b)
        inside = spec.amplitude[(spec.frequency >= a) & (spec.frequency <= b)]
        top = float(np.max(inside)) if inside.size else float(np.max(spec.amplitude))
        floor = max(top * 1e-8, 1e-12)
        ax.set_ylim(floor, top * 3)
    axes[1, 0].set_title("full spectrum of Z = X + iY")
    axes[1, 1].set_title(f"zoom: {lo:+.3f} … {hi:+.3f} (bin {spec.resolution:.4f})")
    if p is not None:
        fig.suptitle(f"Ω̂ = {p.speed:g}, ê = {p.e:g}, μ = {p.mu:g}, started {start or start_text(response)}  "
                     f"({response.status})")
    else:
        values = ", ".join(f"{k} = {v:g}" for k, v in list(response.model.parameters().items())[:4])
        fig.suptitle(f"{response.model.name}: {values}, started {start or start_text(response)}  "
                     f"({response.status})")
    return fig


def save_point_figure(response: Response, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig = point_figure(response)
    fig.savefig(path, dpi=110)
    return path
