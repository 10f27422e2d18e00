"""The model: the overhung rub rotor of docs/model.md.

* :mod:`.parameters` — the validated parameter table and numerical settings;
* :mod:`.friction` — the friction laws μ(v_rel);
* :mod:`.field` — the vector field, its Jacobian and tangent system (Numba kernels);
* :mod:`.dimensional` — the dimensional rotor of the paper's Eq. (1), both ways.
"""

from .parameters import ParameterError, RotorParameters, SimulationSettings

__all__ = ["ParameterError", "RotorParameters", "SimulationSettings"]
