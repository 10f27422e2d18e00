"""The paper's figures that need no simulation: Fig. 1 (schematic) and Fig. 2 (friction law)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, FancyArrowPatch, Rectangle

from ..model.friction import friction_curve


def schematic_figure() -> Figure:
    """Fig. 1: pivot bearing, overhung shaft, disc at ``a``, snubber ring at ``b`` with clearance ``c``."""
    fig = Figure(figsize=(9, 4.2), layout="constrained")
    ax = fig.subplots()
    ax.set_aspect("equal")
    ax.axis("off")
    # pivot bearing with its angular stiffness kφ and damping D
    ax.add_patch(Rectangle((-0.6, -0.55), 0.6, 1.1, fc="0.85", ec="k", hatch="///"))
    ax.add_patch(Circle((0, 0), 0.12, fc="w", ec="k", lw=1.5, zorder=3))
    ax.annotate("pivot bearing\nkφ, D", (-0.3, -0.75), ha="center", va="top", fontsize=9)
    # shaft (slightly deflected by φ)
    tilt = 0.06
    xs = np.array([0.0, 5.2])
    ax.plot(xs, tilt * xs, color="0.3", lw=4, solid_capstyle="round", zorder=2)
    ax.plot([0, 5.4], [0, 0], "k-.", lw=0.8)
    # stator / snubber ring at b, clearance c
    b = 2.6
    for sign in (+1, -1):
        ax.add_patch(Rectangle((b - 0.12, sign * 0.42 - (0.5 if sign < 0 else 0)), 0.24, 0.5, fc="tab:orange", ec="k", hatch="xx"))
    ax.annotate("", (b + 0.35, 0.42), (b + 0.35, tilt * b), arrowprops=dict(arrowstyle="<->", lw=0.8))
    ax.text(b + 0.45, 0.3, "c", fontsize=11, style="italic")
    ax.text(b, 1.05, "stator (snubber ring)\nks, μ", ha="center", fontsize=9)
    # disc at a with unbalance e
    a = 4.6
    ax.add_patch(Rectangle((a - 0.12, tilt * a - 1.1), 0.24, 2.2, fc="tab:blue", ec="k", alpha=0.85, zorder=4))
    ax.plot([a], [tilt * a + 0.6], "ko", ms=6, zorder=5)
    ax.text(a + 0.2, tilt * a + 0.6, "m e (unbalance)", fontsize=9, va="center")
    ax.text(a, tilt * a - 1.45, "disc: m, Jt, Jp", ha="center", fontsize=9)
    # spin
    ax.add_patch(FancyArrowPatch((a + 0.55, tilt * a - 0.55), (a + 0.55, tilt * a + 0.35),
                                 connectionstyle="arc3,rad=-0.6", arrowstyle="-|>", mutation_scale=12))
    ax.text(a + 0.85, tilt * a - 0.2, "Ω = θ'", fontsize=10)
    # lengths
    for x_end, label, y in ((b, "b", -1.55), (a, "a", -1.95)):
        ax.annotate("", (0, y), (x_end, y), arrowprops=dict(arrowstyle="<->", lw=0.8))
        ax.text(x_end / 2, y + 0.08, label, ha="center", fontsize=11, style="italic")
    ax.text(5.35, -0.75, "φx, φy: shaft rotations\nabout x and y", fontsize=9)
    ax.set_xlim(-1.0, 7.2)
    ax.set_ylim(-2.2, 1.7)
    ax.set_title("Fig. 1 — the overhung rotor with a snubber ring (docs/model.md §1)")
    return fig


def friction_law_figure(mu0: float = 0.1, v_min: float = 0.01, v0: float = 0.01) -> Figure:
    """Fig. 2: discontinuous Coulomb, the ramp of width ``v_min`` (default law), and ``tanh``."""
    fig = Figure(figsize=(7, 4.2), layout="constrained")
    ax = fig.subplots()
    v = np.linspace(-0.05, 0.05, 2001)
    coulomb = friction_curve(v, mu0, "coulomb")
    coulomb[np.abs(v) < 1e-12] = np.nan
    ax.plot(v, coulomb, color="k", lw=2.5, alpha=0.5, label="Coulomb (discontinuous)")
    ax.plot(v, friction_curve(v, mu0, "ramp", v_min), color="tab:red", lw=1.8, label=f"ramp, v_min = {v_min:g} (default)")
    ax.plot(v, friction_curve(v, mu0, "tanh", v0), color="tab:blue", lw=1.4, ls="--", label=f"tanh, v0 = {v0:g}")
    ax.axhline(0, color="0.6", lw=0.6)
    ax.axvline(0, color="0.6", lw=0.6)
    ax.set_xlabel("slip speed v_rel")
    ax.set_ylabel("μ(v_rel)")
    ax.set_title(f"Fig. 2 — friction laws, μ0 = {mu0:g}")
    ax.legend(loc="lower right", fontsize=8)
    return fig
