"""Imports point down the layers and form no circle (docs/architecture.md).

Every ``import`` and ``from … import`` statement of ``src/rotorrub`` is read
from the source (module level and inside functions, relative and absolute,
``from . import x`` naming a module), each module is mapped to its layer, and
the test fails on

* an import from a lower layer to a higher one;
* an import between two rooms of one layer that :data:`SIDEWAYS` does not allow;
* a circle: modules that import each other, directly or through others.

:data:`ALLOWED` lists the imports that are known to break a rule, each with its
reason and its owner; an entry that no longer matches an import fails too, so
the list only shrinks.
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"

#: the layers, bottom up: a module may import its own layer (see SIDEWAYS) and the layers below
LAYERS = ("vocabulary", "model", "solver", "analysis", "store", "runners", "plots", "paper", "cli")

#: module (or package prefix) → (layer, room); the longest prefix wins
ROOMS = {
    "rotorrub": ("vocabulary", "top"),  # the package face: __version__, lazy public names
    "rotorrub.vocabulary": ("vocabulary", "vocabulary"),
    "rotorrub.model": ("model", "model"),
    "rotorrub.bridges": ("model", "bridges"),
    "rotorrub.solver": ("solver", "solver"),
    "rotorrub.analysis": ("analysis", "analysis"),
    "rotorrub.lyapunov": ("analysis", "analysis"),  # deprecated alias of rotorrub.analysis.lyapunov
    "rotorrub.continuation": ("analysis", "continuation"),
    "rotorrub.store": ("store", "store"),
    "rotorrub.study": ("runners", "study"),
    "rotorrub.sweep": ("runners", "study"),  # deprecated alias of rotorrub.study.sweep
    "rotorrub.transients": ("runners", "transients"),
    "rotorrub.continuation.study": ("runners", "continuation-study"),
    "rotorrub.continuation.branch_integrity": ("runners", "continuation-study"),
    "rotorrub.plots": ("plots", "plots"),
    "rotorrub.paper": ("paper", "paper"),
    "rotorrub.cli": ("cli", "cli"),
    "rotorrub.__main__": ("cli", "cli"),
}

#: (importing room, imported room) allowed within one layer; a room always may import itself
SIDEWAYS = {
    ("bridges", "model"),  # a reader of foreign rotor files builds the project's model
    ("continuation", "analysis"),  # a branch's stability and motion use the analyses of a trajectory
    ("transients", "study"),  # basin maps run on the study's backends and its progress bar
    ("continuation-study", "study"),  # continuation studies are study files with a [continuation] table
    ("continuation-study", "transients"),
}

#: (importer, imported) → reason (and owner); every entry must still match an import of the code
ALLOWED: dict[tuple[str, str], str] = {}


def _modules() -> dict[str, tuple[Path, bool]]:
    out = {}
    for file in sorted((SRC / "rotorrub").rglob("*.py")):
        parts = list(file.relative_to(SRC).with_suffix("").parts)
        is_package = file.name == "__init__.py"
        if is_package:
            parts = parts[:-1]
        out[".".join(parts)] = (file, is_package)
    return out


def _targets(module: str, is_package: bool, node, known) -> list[str]:
    """The modules of this project that one import statement loads."""
    if isinstance(node, ast.Import):
        names = [alias.name for alias in node.names]
    else:
        if node.level:
            base = module.split(".") if is_package else module.split(".")[:-1]
            base = base[: len(base) - node.level + 1]
            target = ".".join(base + ([node.module] if node.module else []))
        else:
            target = node.module or ""
        # ``from package import name``: the submodule when ``name`` is one, else the package
        names = [f"{target}.{a.name}" if f"{target}.{a.name}" in known else target for a in node.names]
    out = []
    for name in names:
        while name not in known and "." in name:
            name = name.rsplit(".", 1)[0]
        if name in known and name != module:
            out.append(name)
    return out


def import_graph() -> dict[str, set[str]]:
    """module → the modules of the project it imports (anywhere in its source)."""
    known = _modules()
    graph: dict[str, set[str]] = {m: set() for m in known}
    for module, (file, is_package) in known.items():
        for node in ast.walk(ast.parse(file.read_text(encoding="utf-8"), str(file))):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                graph[module].update(_targets(module, is_package, node, known))
    return graph


def room(module: str) -> tuple[str, str]:
    """(layer, room) of a module: its longest prefix in :data:`ROOMS`."""
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        found = ROOMS.get(".".join(parts[:n]))
        if found is not None:
            return found
    raise AssertionError(f"{module}: no layer; add it to ROOMS in tests/test_imports.py and docs/architecture.md")


def wrong_direction(a: str, b: str) -> str | None:
    """Why ``a`` may not import ``b`` (None: it may)."""
    (la, ra), (lb, rb) = room(a), room(b)
    if LAYERS.index(lb) > LAYERS.index(la):
        return f"points up: {la} → {lb}"
    if la == lb and ra != rb and (ra, rb) not in SIDEWAYS:
        return f"sideways within {la}: {ra} → {rb} is not among SIDEWAYS"
    return None


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out = []
    counter = 0
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    m = stack.pop()
                    on_stack.discard(m)
                    component.append(m)
                    if m == node:
                        break
                if len(component) > 1:
                    out.append(sorted(component))
    return out


def _without_allowed(graph):
    return {a: {b for b in bs if (a, b) not in ALLOWED} for a, bs in graph.items()}


def test_every_module_has_a_layer():
    for module in import_graph():
        room(module)


def test_imports_point_down_the_layers():
    graph = _without_allowed(import_graph())
    bad = [f"{a} → {b}: {why}" for a in sorted(graph) for b in sorted(graph[a]) if (why := wrong_direction(a, b))]
    assert not bad, "imports against the layers (docs/architecture.md):\n" + "\n".join(bad)


def test_no_circles():
    found = circles(_without_allowed(import_graph()))
    assert not found, "modules that import each other:\n" + "\n".join(" ↔ ".join(c) for c in found)


def test_allow_list_is_current():
    graph = import_graph()
    stale = [f"{a} → {b}" for a, b in ALLOWED if b not in graph.get(a, ())]
    assert not stale, "ALLOWED entries that no longer match an import (remove them):\n" + "\n".join(stale)
    for reason in ALLOWED.values():
        assert "owner:" in reason


# ---------------------------------------------------------------- the test's own checks


def test_the_walker_sees_function_level_and_relative_imports():
    source = "def f():\n    from . import b\n    from ..c import d\n    import rotorrub.x.e\n"
    known = {"rotorrub.x", "rotorrub.x.a", "rotorrub.x.b", "rotorrub.c", "rotorrub.c.d", "rotorrub.x.e"}
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            found.update(_targets("rotorrub.x.a", False, node, known))
    assert found == {"rotorrub.x.b", "rotorrub.c.d", "rotorrub.x.e"}


def test_the_rules_catch_up_sideways_and_circles():
    assert wrong_direction("rotorrub.solver.warmup", "rotorrub.plots.study")
    assert wrong_direction("rotorrub.study.store", "rotorrub.transients.basins")  # runners: study ↛ transients
    assert wrong_direction("rotorrub.transients.basins", "rotorrub.study.backends") is None
    assert wrong_direction("rotorrub.continuation.branch", "rotorrub.continuation.study")  # analysis ↛ runners
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert circles({"a": {"b"}, "b": set()}) == []
