"""rotorrub: nonlinear dynamics of an overhung rotor rubbing on its stator.

The model (docs/model.md): a two-degree-of-freedom overhung rotor with gyroscopic
coupling, a linear-elastic stator contact and Coulomb friction.

The public names are imported on first use (module ``__getattr__``, PEP 562), so
that ``import rotorrub`` — and with it ``rotorrub --help`` / ``--version`` — loads
neither Numba nor SciPy. ``rotorrub.simulate`` and ``from rotorrub import simulate``
work as before.
"""

from __future__ import annotations

from importlib import import_module

#: the one place of the version: pyproject.toml reads it (``[tool.setuptools.dynamic]``), ``--version`` prints it and
#: every store records it (``rotorrub_version``); CHANGELOG.md says what each release changed
__version__ = "0.4.0"

# public name → the module that defines it
_LAZY = {
    "ParameterError": "rotorrub.model.parameters",
    "RotorParameters": "rotorrub.model.parameters",
    "SimulationSettings": "rotorrub.model.parameters",
    "Response": "rotorrub.solver.simulate",
    "simulate": "rotorrub.solver.simulate",
}

__all__ = ["ParameterError", "RotorParameters", "SimulationSettings", "Response", "simulate", "__version__"]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'rotorrub' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
