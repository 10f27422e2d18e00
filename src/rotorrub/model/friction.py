"""Friction laws μ(v_rel) at the rotor–stator contact (docs/model.md §2, the paper's Fig. 2).

``ramp`` (law code 0, the paper's default): ``μ0·sign(v)`` for ``|v| ≥ v_min``
and ``μ0·v/v_min`` inside the band. ``tanh`` (code 1): ``μ0·tanh(v/v0)``.
``μ0 = 0`` switches friction off. The coefficient is signed: ``μ > 0`` when the
rotor surface slips forward over the stator (``v_rel > 0``), so the friction
moment opposes the slip (docs/model.md §3.2).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

RAMP, TANH = 0, 1


@njit(cache=True)
def friction_coefficient(v, mu0, law, v_reg):
    """Return ``(μ(v), dμ/dv)`` for law code ``law`` (0 ramp, 1 tanh)."""
    if mu0 == 0.0:
        return 0.0, 0.0
    if law == TANH:
        th = math.tanh(v / v_reg)
        return mu0 * th, mu0 * (1.0 - th * th) / v_reg
    if v >= v_reg:
        return mu0, 0.0
    if v <= -v_reg:
        return -mu0, 0.0
    return mu0 * v / v_reg, mu0 / v_reg


def friction_curve(v, mu0: float = 0.1, law: str = "ramp", v_reg: float = 0.01) -> np.ndarray:
    """μ(v) on an array of slip speeds; ``law`` may also be ``"coulomb"`` (discontinuous)."""
    v = np.asarray(v, dtype=float)
    if law == "coulomb":
        return mu0 * np.sign(v)
    if law == "tanh":
        return mu0 * np.tanh(v / v_reg)
    if law == "ramp":
        return mu0 * np.clip(v / v_reg, -1.0, 1.0)
    raise ValueError(f"law: got {law!r}; allowed: ramp, tanh, coulomb")
