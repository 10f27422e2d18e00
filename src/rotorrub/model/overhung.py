"""The built-in model: the overhung rub rotor of docs/model.md as a :class:`~rotorrub.model.interface.Model`.

It wraps a :class:`~rotorrub.model.parameters.RotorParameters` and the kernels
of :mod:`rotorrub.model.field` (registered there as piecewise smooth):

* state ``(φx, φy, φx', φy')`` (``phi_x, phi_y, dphi_x, dphi_y``), time τ = ωn t;
* one contact, ``"disc"``, with clearance 1 (docs/model.md §1) and the friction
  band ``v_min`` of its friction law;
* the contact plane ``(X, Y) = (φy, −φx)``, spin positive from X to Y
  (docs/model.md §3: ``Z = X + iY = φy − iφx``);
* ``tangent_rhs`` the 21-state system with the divergence integral
  (:func:`~rotorrub.model.field.rub_tangent_divergence_rhs`);
* the linear state matrix ``A = [[0, I], [−I, −C]]``, ``C = [[2ζ, Jp Ω], [−Jp Ω, 2ζ]]``.

Nondimensional: ``scales`` is ``None`` (a ``[machine]`` gives SI numbers through
:mod:`rotorrub.model.machine`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import field as _field
from .interface import Contact, ContactObservables, Model
from .parameters import MODEL_FIELDS, RotorParameters, parse_state

STATE_NAMES = ("phi_x", "phi_y", "dphi_x", "dphi_y")
#: the values a study may vary (RotorParameters' numeric fields; ``friction`` is a word)
VALUE_NAMES = tuple(MODEL_FIELDS)


#: the built-in rotor's validity rule in the terms of every model (docs/models.md, "Validity"): r − 1 ≤ 4, i.e. r ≤ 5
BUILTIN_MAX_PENETRATION = 4.0


@dataclass(frozen=True, eq=True)
class OverhungRotor(Model):
    """The overhung rub rotor of docs/model.md at the values ``params`` (module docstring)."""

    params: RotorParameters

    name = "overhung"
    state_names = STATE_NAMES
    rhs = staticmethod(_field.rub_rhs)
    jacobian = staticmethod(_field.rub_jacobian)
    tangent_rhs = staticmethod(_field.rub_tangent_divergence_rhs)

    @classmethod
    def from_values(cls, **values: Any) -> "OverhungRotor":
        """``OverhungRotor(RotorParameters(**values))``."""
        return cls(RotorParameters(**values))

    @property
    def contacts(self) -> tuple[Contact, ...]:  # type: ignore[override]
        # valid up to r = 5 clearances (small rotations, a linear stator; docs/model.md §3.4): penetration 4
        return (Contact("disc", 1.0, self.params.v_min, max_penetration=BUILTIN_MAX_PENETRATION),)

    @property
    def speed(self) -> float:
        return self.params.speed

    @property
    def speed_rate(self) -> float:
        return self.params.speed_rate

    @property
    def forcing_period(self) -> float:
        return self.params.forcing_period

    def pack(self) -> np.ndarray:
        return self.params.pack()

    def parameters(self) -> dict[str, float]:
        return {name: getattr(self.params, name) for name in VALUE_NAMES}

    def replace(self, **changes: Any) -> "OverhungRotor":
        return OverhungRotor(self.params.replace(**changes)) if changes else self

    def parse_state(self, value: Any, name: str = "x0") -> np.ndarray:
        return np.array(parse_state(value, name), dtype=np.float64)

    def tangent_caveat(self) -> str | None:
        """Linear contact damping (``zeta_s > 0``) jumps at contact onset: no tangent map without its saltation matrix."""
        if self.params.zeta_s != 0.0:
            return ("linear contact damping (zeta_s > 0) needs a saltation matrix at contact onset, not applied by "
                    "the integrator yet; use the Hunt-Crossley form (zeta_hc) for Lyapunov spectra")
        return None

    def describe(self) -> dict[str, Any]:
        out = super().describe()
        out["values"]["friction"] = self.params.friction
        return out

    def observe(self, t: np.ndarray, y: np.ndarray) -> list[ContactObservables]:
        """The disc: ``(X, Y) = (φy, −φx)``, the total normal force and ``v_rel`` (docs/model.md §2)."""
        p = self.params
        t = np.asarray(t, dtype=float)
        y = np.asarray(y, dtype=float)
        r = np.hypot(y[:, 0], y[:, 1])
        cross = y[:, 0] * y[:, 3] - y[:, 1] * y[:, 2]
        tangential = np.divide(cross, r, out=np.zeros_like(r), where=r > 0.0)
        slip = p.R * (p.speed + p.speed_rate * t) + tangential
        radial = np.divide(y[:, 0] * y[:, 2] + y[:, 1] * y[:, 3], r, out=np.zeros_like(r), where=r > 0.0)
        force = p.beta * (r - 1.0) + 2.0 * (p.zeta_s + p.zeta_hc * (r - 1.0)) * radial
        force = np.where((r > 1.0) & (force > 0.0), force, 0.0)
        return [ContactObservables(x=y[:, 1], y=-y[:, 0], vx=y[:, 3], vy=-y[:, 2], normal_force=force,
                                   slip_speed=slip)]

    def linear_state_matrix(self, speed: float) -> np.ndarray:
        jp = self.params.Jp * float(speed)
        z2 = 2.0 * self.params.zeta
        return np.array([
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-1.0, 0.0, -z2, -jp],
            [0.0, -1.0, jp, -z2],
        ])


def as_model(value: Any) -> Model:
    """``value`` if it is a :class:`Model`; a :class:`RotorParameters` becomes the :class:`OverhungRotor` at it."""
    if isinstance(value, Model):
        return value
    if isinstance(value, RotorParameters):
        return OverhungRotor(value)
    from .parameters import ParameterError

    raise ParameterError("model", f"got a {type(value).__name__}; allowed: a rotorrub Model (e.g. OverhungRotor, "
                         "a model file loaded by rotorrub.model.load_model) or RotorParameters")


__all__ = ["OverhungRotor", "STATE_NAMES", "as_model"]
