"""The structure of the solver: kernels built as closures over the field (no generated source), registry, layering.

No golden output: these check what the kernels are made of (which field and
which tableau each one binds), that the model declares its piecewise fields
without importing the solver, that no solver module executes generated
source, and that each module stays one concept in size.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np

import rotorrub
from rotorrub.model import field as model_field
from rotorrub.solver import kernels, tableau
from rotorrub.solver.registry import is_piecewise, piecewise_field

SRC = Path(rotorrub.__file__).resolve().parent


def _free(fn) -> dict:
    """The free variables of closure ``fn`` by name."""
    return dict(zip(fn.__code__.co_freevars, (c.cell_contents for c in fn.__closure__ or ())))


def test_piecewise_kernels_bind_the_declared_branch_and_each_tableau():
    k = kernels._kernels(model_field.rub_rhs)
    expected = {
        "dop853": (tableau.A, tableau.C, 1, tableau.N_STAGES, True),
        "dense": (tableau.A, tableau.C, tableau.N_STAGES + 1, tableau.N_DENSE_STAGES - 1, False),
        "dopri5": (tableau.DP5_A, tableau.DP5_C, 1, tableau.DP5_N_STAGES, True),
    }
    for name, (a, c, first, last, lands) in expected.items():
        free = _free(getattr(k, name))
        assert free["branch"] is model_field.rub_branch_rhs
        assert free["a"] is a and free["c"] is c
        assert (free["first"], free["last"], free["lands"]) == (first, last, lands)
    assert _free(k.eval)["branch"] is model_field.rub_branch_rhs
    assert k.switching is model_field.rub_switching
    assert kernels._kernels(model_field.rub_rhs) is k  # built once per field


def test_generic_kernels_see_one_region():
    from numba import njit

    @njit
    def decay(t, y, p, dydt):
        dydt[0] = -y[0]

    assert not is_piecewise(decay) and piecewise_field(decay) is None
    k = kernels._kernels(decay)
    branch = _free(k.dop853)["branch"]
    assert _free(branch.py_func)["field"] is decay
    dydt = np.zeros(1)
    assert branch(0.0, np.array([2.0]), np.zeros(0), -1, dydt) == 0 and dydt[0] == -2.0
    assert k.switching(0.0, np.zeros(1), np.zeros(0), 0) > 0.0  # inside everywhere: no switching points


def test_the_model_declares_its_piecewise_fields_and_the_solver_registers_them():
    for declared in model_field.PIECEWISE_FIELDS:
        assert isinstance(declared, model_field.PiecewiseField)
        assert piecewise_field(declared.rhs) == declared and is_piecewise(declared.rhs)
    assert model_field.RUB_FIELD.rhs is model_field.rub_rhs
    assert model_field.RUB_TANGENT_FIELD.branch_rhs is model_field.rub_tangent_branch_rhs


def _imports(path: Path) -> set[str]:
    """Absolute names of the modules ``path`` imports (relative imports resolved within rotorrub)."""
    package = ".".join(("rotorrub",) + path.relative_to(SRC).parent.parts)
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[: len(base) - node.level + 1]
                names.add(".".join(base + ([node.module] if node.module else [])))
            else:
                names.add(node.module)
    return names


def test_the_model_does_not_import_the_solver():
    for path in sorted((SRC / "model").glob("*.py")):
        assert not any(name.startswith("rotorrub.solver") for name in _imports(path)), path.name


def test_no_solver_module_executes_generated_source_and_each_is_one_concept():
    for path in sorted((SRC / "solver").glob("*.py")):
        tree = ast.parse(path.read_text())
        calls = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
        assert not calls & {"exec", "eval", "compile"}, path.name
        assert len(path.read_text().splitlines()) < 600, path.name
    assert "scipy" not in " ".join(_imports(SRC / "solver" / "tableau.py"))
