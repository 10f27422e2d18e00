"""A model from a model file: ``rotorrub run --model FILE.toml`` and the ``[model]`` table of a study (docs/models.md).

A model file holds one ``[model]`` table whose ``kind`` says what follows:

* ``kind = "python"`` — a model written in Python (:mod:`rotorrub.model.user`):
  ``file`` (relative to the model file), ``factory`` (default ``"make_model"``)
  and the values the factory takes, as numbers (``speed = 1.5``);
* ``kind = "matrices"`` / ``"ross"`` — the N-DOF finite-element rotor,
  :func:`rotorrub.model.ndof.from_table` with the whole file's table
  (``[model]``, ``[[contact]]``, ``[[unbalance]]``);
* ``kind = "overhung"`` — the built-in rotor of docs/model.md, values by the
  names of :class:`~rotorrub.model.parameters.RotorParameters`.

Everything is checked before any work; a bad file is refused with the dotted
key named (``model.kind: …``, ``model.file: …``).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from .interface import Model
from .parameters import ParameterError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

KINDS = ("python", "matrices", "ross", "overhung")
_PYTHON_KEYS = ("kind", "file", "factory", "check_jacobian")
#: the top-level tables a model file of each kind may hold (any other is refused, naming it)
TABLES = {"python": ("model",), "overhung": ("model",), "matrices": ("model", "contact", "unbalance", "probe"),
          "ross": ("model", "contact", "unbalance", "probe")}


def load_model(path: str | Path, key: str = "model") -> Model:
    """The model of the model file ``path`` (module docstring); ``ParameterError`` names the bad key."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ParameterError(key, f"cannot read {path}: {exc.strerror or exc}; allowed: a model file (TOML)") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(key, f"{path} is not valid TOML: {exc}") from None
    if "model" not in data or not isinstance(data["model"], dict):
        raise ParameterError(key, f"{path} has no [model] table; allowed: a [model] table with kind = "
                             f"{' | '.join(repr(k) for k in KINDS)}")
    return model_from_table(data, path.resolve().parent, key)


def model_from_table(data: dict[str, Any], base_dir: str | Path, key: str = "model") -> Model:
    """The model of a parsed model file (``data`` holds the ``[model]`` table and, for N-DOF rotors, the
    ``[[contact]]``/``[[unbalance]]`` arrays); relative file names are read from ``base_dir``."""
    table = data.get("model")
    if not isinstance(table, dict):
        raise ParameterError(key, f"got {type(table).__name__}; allowed: a table with kind = "
                             f"{' | '.join(repr(k) for k in KINDS)}")
    kind = table.get("kind")
    if kind not in KINDS:
        raise ParameterError(f"{key}.kind", f"got {kind!r}; allowed: {', '.join(KINDS)}")
    tables = TABLES[kind]
    for name in data:
        if name not in tables:
            raise ParameterError(name, f"unknown table of a model of kind {kind!r}; allowed: "
                                 f"{', '.join(tables)}")
    base_dir = Path(base_dir)
    if kind == "python":
        return _python(table, base_dir, key)
    if kind == "overhung":
        from .overhung import OverhungRotor
        from .parameters import RotorParameters

        values = {k: v for k, v in table.items() if k != "kind"}
        try:
            return OverhungRotor(RotorParameters(**values))
        except ParameterError as exc:
            raise ParameterError(f"{key}.{exc.field}", str(exc)[len(exc.field) + 2:]) from None
        except TypeError:
            from .parameters import MODEL_FIELDS

            unknown = sorted(set(values) - set(MODEL_FIELDS) - {"friction"})
            raise ParameterError(f"{key}.{unknown[0] if unknown else 'speed'}",
                                 f"allowed: {', '.join([*MODEL_FIELDS, 'friction'])} (speed required)") from None
    try:
        from . import ndof
    except ImportError:
        raise ParameterError(f"{key}.kind", f"got {kind!r}: the N-DOF rotor (rotorrub.model.ndof) is not part of "
                             "this installation yet; allowed here: python, overhung") from None
    return ndof.from_table(data, base_dir)


def _python(table: dict, base_dir: Path, key: str) -> Model:
    from .user import JACOBIAN_CHECKS, load_python_model

    file = table.get("file")
    if not isinstance(file, str) or not file:
        raise ParameterError(f"{key}.file", f"got {file!r}; allowed: the path of a Python file (relative to the "
                             "model file)")
    factory = table.get("factory", "make_model")
    if not isinstance(factory, str) or not factory.isidentifier():
        raise ParameterError(f"{key}.factory", f"got {factory!r}; allowed: a function name")
    check = table.get("check_jacobian", "warn")
    if check not in JACOBIAN_CHECKS:
        raise ParameterError(f"{key}.check_jacobian", f"got {check!r}; allowed: {', '.join(JACOBIAN_CHECKS)}")
    values = {}
    for name, value in table.items():
        if name in _PYTHON_KEYS:
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(f"{key}.{name}", f"got {value!r}; allowed: a number")
        values[name] = value
    return load_python_model(base_dir / file, factory, values, key, check_jacobian=check)


__all__ = ["KINDS", "load_model", "model_from_table"]
