"""Run-up / coast-down figures: the per-revolution envelope against speed, its spectrogram, hysteresis."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..vocabulary import Motion

_MOTION_COLOURS = {Motion.NO_CONTACT: "#4c72b0", Motion.BOUNCING: "#dd8452", Motion.FULL_RUB_FORWARD: "#55a868",
                   Motion.FULL_RUB_BACKWARD: "#c44e52", Motion.NOT_ANALYSED: "#8c8c8c"}


def _trace(ax, response, label=None, alpha=1.0):
    for m in np.unique(response.motion):
        sel = response.motion == m
        ax.plot(response.speed[sel], response.r_max[sel], ".", ms=1.5, color=_MOTION_COLOURS[Motion(int(m))],
                alpha=alpha, label=f"{label + ': ' if label else ''}{Motion(int(m)).label}")
    ax.plot(response.speed, response.r_min, lw=0.4, color="0.5", alpha=alpha)


def ramp_figure(response, window: int = 32) -> Figure:
    """Two panels: r_max (coloured by motion class) and r_min per revolution, and the spectrogram (+/−).

    A model's ramp (``rotorrub runup --model``) is drawn by :func:`model_ramp_figure`."""
    if hasattr(response, "contact_names"):
        return model_ramp_figure(response, window)
    from ..transients.spectrogram import spectrogram
    from ..transients.runup import synchronous_amplitude

    fig = Figure(figsize=(9, 8), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    _trace(ax1, response)
    grid = np.linspace(min(response.speed_from, response.speed_to), max(response.speed_from, response.speed_to), 400)
    ax1.plot(grid, synchronous_amplitude(response.params, grid), "k:", lw=0.8, label="steady, no contact (§4)")
    ax1.axhline(1.0, color="k", ls="--", lw=0.6)
    ax1.set_ylabel("r̂ per revolution (max: dots, min: line)")
    ax1.set_title(f"{response.direction} {response.speed_from:g} → {response.speed_to:g} at |dΩ̂/dτ| = {abs(response.rate):g}"
                  f"  (ê = {response.params.e:g}, μ = {response.params.mu:g})", fontsize=9)
    ax1.legend(fontsize=7, markerscale=6)
    n_rev = response.speed.size
    if n_rev >= 8:
        sg = spectrogram(response, window=min(window, max(4, n_rev // 4)))
        amp = np.log10(np.maximum(sg.amplitude, 1e-6))
        top = float(np.nanmax(amp))
        low = max(float(amp[np.isfinite(amp)].min()), top - 4)
        mesh = ax2.pcolormesh(sg.speed, sg.frequency, amp.T, shading="nearest", cmap="viridis", vmin=low, vmax=top)
        fig.colorbar(mesh, ax=ax2, label="log10 |Z(ω)| (full-spectrum amplitude)")
        ax2.plot(grid, grid, "w:", lw=0.6, label="ω = Ω̂ (unbalance)")
        # the frequency range the signal fills (within three decades of its largest component), with a margin
        strong = np.asarray(sg.frequency)[np.any(amp >= top - 3, axis=0)]
        if strong.size:
            span = 1.15 * max(abs(strong.min()), abs(strong.max()), 0.5)
            ax2.set_ylim(-span, span)
        ax2.legend(fontsize=7, loc="upper left")
    ax2.set_xlabel("instantaneous speed Ω̂")
    ax2.set_ylabel("frequency ω (+ forward, − backward)")
    ax2.set_title("spectrogram: log10 |Z(ω)|, short-time full spectra", fontsize=9)
    return fig


def hysteresis_figure(up, down, steady=None) -> Figure:
    """Run-up and coast-down traces over the steady bifurcation diagram.

    ``steady`` is optional: an :class:`xarray.Dataset` of a speed sweep (a
    ``speed`` coordinate with ``r_max``/``r_min``, as ``rotorrub sweep``
    writes), drawn as grey bars from ``r_min`` to ``r_max`` at each speed.
    """
    fig = Figure(figsize=(9, 5), layout="constrained")
    ax = fig.subplots()
    if steady is not None:
        s = steady.squeeze()
        sp = np.asarray(s["speed"].values, dtype=float)
        lo = np.asarray(s["r_min"].values, dtype=float).reshape(sp.size, -1)
        hi = np.asarray(s["r_max"].values, dtype=float).reshape(sp.size, -1)
        for j in range(lo.shape[1]):
            ax.vlines(sp, lo[:, j], hi[:, j], color="0.75", lw=1.5, label="steady" if j == 0 else None)
    ax.plot(up.speed, up.r_max, lw=0.8, color="#D55E00", label=f"run-up r_max (|dΩ̂/dτ| = {abs(up.rate):g})")
    ax.plot(down.speed, down.r_max, lw=0.8, color="#0072B2", label=f"coast-down r_max (|dΩ̂/dτ| = {abs(down.rate):g})")
    ax.plot(up.speed, up.r_min, lw=0.5, color="tab:red", alpha=0.5)
    ax.plot(down.speed, down.r_min, lw=0.5, color="tab:blue", alpha=0.5)
    ax.axhline(1.0, color="k", ls="--", lw=0.6)
    ax.set_xlabel("instantaneous speed Ω̂")
    ax.set_ylabel("r̂ per revolution")
    ax.set_title(f"hysteresis: run-up and coast-down  (ê = {up.params.e:g}, μ = {up.params.mu:g})", fontsize=9)
    ax.legend(fontsize=8)
    return fig


def model_ramp_figure(response, window: int = 32, contact: int = 0) -> Figure:
    """A model's ramp: r per revolution at each contact, the contact force, and the spectrogram at ``contact``.

    In rpm, µm, N and Hz where the model has SI scales (model units otherwise); the linear 1× criticals are
    dashed vertical lines, the clearances dashed horizontal ones.
    """
    from ..transients.spectrogram import spectrogram

    sc = response.model.scales
    if sc is not None:
        sx, sl, sf, sh = 30.0 / np.pi / sc.time_s, sc.length_m * 1e6, sc.force_N, 1.0 / (2 * np.pi * sc.time_s)
        ux, ul, uf, uh = "rpm", "µm", "N", "Hz"
    else:
        sx = sl = sf = sh = 1.0
        ux, ul, uf, uh = "model units", "model units", "model units", "rad / time unit"
    fig = Figure(figsize=(9, 10), layout="constrained")
    ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True)
    speed = np.asarray(response.speed) * sx
    for c, name in enumerate(response.contact_names):
        line, = ax1.plot(speed, response.r_max[c] * sl, lw=0.8, label=f"{name}: r max")
        ax1.plot(speed, response.r_min[c] * sl, lw=0.4, color=line.get_color(), alpha=0.6)
        ax1.axhline(response.model.contacts[c].clearance * sl, color=line.get_color(), ls="--", lw=0.6)
        ax2.plot(speed, response.force_max[c] * sf, lw=0.8, color=line.get_color(), label=name)
    for w in response.criticals:
        for ax in (ax1, ax2):
            ax.axvline(w * sx, color="k", ls=":", lw=0.7)
    ax1.set_ylabel(f"r per revolution [{ul}] (max, min; clearance dashed)")
    ax1.set_title(f"{response.model.name}: {response.direction} {response.speed_from * sx:.6g} → "
                  f"{response.speed_to * sx:.6g} {ux} at {abs(response.rate) * sx / (sc.time_s if sc else 1.0):.4g} "
                  f"{ux + '/s' if sc else 'per time unit'}  (dotted: linear 1× criticals)", fontsize=9)
    ax1.legend(fontsize=7)
    ax2.set_ylabel(f"largest contact force [{uf}]")
    n_rev = response.speed.size
    if n_rev >= 8:
        sg = spectrogram(response, window=min(window, max(4, n_rev // 4)), contact=contact)
        amp = np.log10(np.maximum(sg.amplitude * sl, 1e-6 * max(float(np.nanmax(sg.amplitude * sl)), 1e-300)))
        top = float(np.nanmax(amp))
        low = max(float(amp[np.isfinite(amp)].min()), top - 4)
        mesh = ax3.pcolormesh(sg.speed * sx, sg.frequency * sh, amp.T, shading="nearest", cmap="viridis",
                              vmin=low, vmax=top)
        fig.colorbar(mesh, ax=ax3, label=f"log10 |Z(f)| [{ul}]")
        ax3.plot(speed, speed * sh / sx, "w:", lw=0.6, label="1× (unbalance)")
        strong = np.asarray(sg.frequency)[np.any(amp >= top - 3, axis=0)]
        if strong.size:
            span = 1.15 * max(abs(strong.min()), abs(strong.max())) * sh
            ax3.set_ylim(-span, span)
        ax3.legend(fontsize=7, loc="upper left")
    ax3.set_xlabel(f"spin speed [{ux}]")
    ax3.set_ylabel(f"frequency [{uh}] (+ forward, − backward)")
    ax3.set_title(f"spectrogram at {response.contact_names[contact]}: short-time full spectra of x + iy", fontsize=9)
    return fig


def save_model_ramp_figure(response, path) -> Path:
    path = Path(path)
    model_ramp_figure(response).savefig(path, dpi=130)
    return path


def save_ramp_figure(response, path) -> Path:
    path = Path(path)
    ramp_figure(response).savefig(path, dpi=130)
    return path


def save_hysteresis_figure(up, down, path, steady=None) -> Path:
    path = Path(path)
    hysteresis_figure(up, down, steady).savefig(path, dpi=130)
    return path


__all__ = ["hysteresis_figure", "model_ramp_figure", "ramp_figure", "save_hysteresis_figure", "save_model_ramp_figure",
           "save_ramp_figure"]
