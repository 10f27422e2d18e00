"""What the continuation problems share: the continued parameter and the rotating-frame field at a value of it."""

from __future__ import annotations

import numpy as np

from ..model.parameters import (
    MODEL_FIELDS,
    P_BETA,
    P_E,
    P_JP,
    P_M,
    P_MU,
    P_R,
    P_SPEED,
    P_VMIN,
    P_ZETA,
    ParameterError,
    RotorParameters,
)
from .frame import MODE_FREE, check_rotating

#: parameters a branch can be continued in, and their index in the packed record
CONTINUABLE = {
    "speed": P_SPEED,
    "mu": P_MU,
    "e": P_E,
    "beta": P_BETA,
    "zeta": P_ZETA,
    "R": P_R,
    "m": P_M,
    "Jp": P_JP,
    "v_min": P_VMIN,
}


def parameter_index(name: str) -> int:
    """The packed-record index of a continuable parameter, or a ParameterError naming ``vary``."""
    if name not in CONTINUABLE:
        raise ParameterError("vary", f"got {name!r}; allowed: {', '.join(CONTINUABLE)}")
    return CONTINUABLE[name]


def parameter_bounds(name: str) -> tuple[float, float]:
    """The allowed interval of a parameter (from its metadata), open bounds nudged inside."""
    spec = MODEL_FIELDS[name]
    low = -np.inf if spec.low is None else spec.low
    high = np.inf if spec.high is None else spec.high
    if spec.low_open or name == "speed":
        low = low + 1e-9
    return float(low), float(high)


class ParameterLens:
    """The packed record of ``params`` with one entry (``name``) set to ``λ``."""

    def __init__(self, params: RotorParameters, name: str, rotating: bool = True):
        for damping in ("zeta_s", "zeta_hc"):  # docs/units.md "Contact damping"
            if getattr(params, damping) != 0.0:
                raise ParameterError(
                    damping, f"got {getattr(params, damping)!r}; allowed: 0 (the continuation's fields and "
                    "monodromy have no contact damping yet)",
                )
        if rotating:
            check_rotating(params)
        elif params.speed_rate != 0.0:
            raise ParameterError(
                "speed_rate", f"got {params.speed_rate!r}; allowed: 0 (a steady state needs a periodic forcing)"
            )
        self.params = params
        self.name = name
        self.index = parameter_index(name)
        self.base = params.pack()
        self.bounds = parameter_bounds(name)

    @property
    def value(self) -> float:
        return float(self.base[self.index])

    def record(self, lam: float) -> np.ndarray:
        p = self.base.copy()
        p[self.index] = lam
        return p

    def at(self, lam: float) -> RotorParameters:
        """The validated parameters at ``λ`` (for a simulation started on a branch point)."""
        return self.params.replace(**{self.name: float(lam)})

    def step(self, lam: float) -> float:
        """The finite-difference step of ``∂F/∂λ``."""
        return 1e-7 * (1.0 + abs(lam))


def boundary_type(old: int, new: int) -> str:
    """The special-point type of a region change: ``contact`` at r = 1, ``friction_band`` at |v_rel| = v_min."""
    return "contact" if MODE_FREE in (old, new) else "friction_band"


__all__ = ["CONTINUABLE", "ParameterLens", "parameter_index", "parameter_bounds", "boundary_type"]
