"""The models: the overhung rub rotor of docs/model.md, and the interface any rotor model follows.

* :mod:`.parameters` — the validated parameter table and numerical settings;
* :mod:`.friction` — the friction laws μ(v_rel);
* :mod:`.field` — the vector field, its Jacobian and tangent system (Numba kernels);
* :mod:`.dimensional` — the dimensional rotor of the paper's Eq. (1), both ways;
* :mod:`.interface` — :class:`Model`, the contract every model follows (docs/models.md);
* :mod:`.overhung` — :class:`OverhungRotor`, the built-in model as a :class:`Model`;
* :mod:`.user` — :class:`FieldModel`, a model written in a page of Python;
* :mod:`.files` — :func:`load_model`, a model from a model file (``kind = "python"``, ``"matrices"``, ``"ross"``).
"""

from .parameters import ParameterError, RotorParameters, SimulationSettings


def __getattr__(name):
    # imported on first use: `rotorrub --help` loads no NumPy, an ordinary run no model-file loader
    if name in ("Contact", "ContactObservables", "Model", "Scales", "tangent_system", "with_workspace"):
        from . import interface

        return getattr(interface, name)
    if name in ("OverhungRotor", "as_model"):
        from . import overhung

        return getattr(overhung, name)
    if name in ("FieldModel", "load_python_model"):
        from . import user

        return getattr(user, name)
    if name in ("load_model", "model_from_table"):
        from . import files

        return getattr(files, name)
    raise AttributeError(name)


__all__ = ["Contact", "ContactObservables", "FieldModel", "Model", "OverhungRotor", "ParameterError",
           "RotorParameters", "Scales", "SimulationSettings", "as_model", "load_model", "load_python_model",
           "model_from_table", "tangent_system", "with_workspace"]
