"""Shared fixtures: study files written from Python values, instead of TOML copied into each test module.

``study_toml(...)`` renders a study file from one dict per table (``None``
leaves a table out); ``SHORT`` is the short run the tests use (200 periods,
last 40 kept, 32 samples a period). ``small_study`` is the continuation
study that the store, Dask and CLI tests share: a 4 × 2 grid in chunks of 2.
"""

from __future__ import annotations

import math

import pytest

#: a short run: enough for the motion classes at the tested speeds, seconds per study
SHORT = {"periods": 200, "keep": 40, "samples_per_period": 32}


def toml_value(value) -> str:
    """One TOML value: a bool, number, string, list or (inline) table."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        if isinstance(value, float) and not math.isfinite(value):
            return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"no TOML form for {value!r}")


def study_toml(*, study=None, parameters=None, grid=None, settings=None, initial=None, analysis=None,
               execution=None, extra: str = "") -> str:
    """A study file with the given tables (``{key: value}``; ``None``: the table is left out).

    ``parameters`` defaults to ``{"e": 0.353}`` and ``settings`` to :data:`SHORT`
    (pass ``{}`` for an empty table); ``extra`` is appended verbatim.
    """
    tables = {
        "study": study,
        "parameters": {"e": 0.353} if parameters is None else parameters,
        "grid": grid,
        "settings": SHORT if settings is None else settings,
        "initial": initial,
        "analysis": analysis,
        "execution": execution,
    }
    lines = []
    for name, table in tables.items():
        if table is None:
            continue
        lines.append(f"[{name}]")
        lines.extend(f"{k} = {toml_value(v)}" for k, v in table.items())
    return "\n".join(lines) + "\n" + extra


@pytest.fixture(name="study_toml", scope="session")
def study_toml_fixture():
    """:func:`study_toml`, the study-file builder."""
    return study_toml


@pytest.fixture(scope="session")
def small_study() -> str:
    """A continuation study of 4 speeds × 2 friction coefficients in chunks of 2 (store, Dask and CLI tests)."""
    return study_toml(
        study={"name": "small-study"},
        grid={"speed": {"start": 5.5, "stop": 7.0, "num": 4}, "mu": [0.0, 0.1]},
        settings={"periods": 150, "keep": 30, "samples_per_period": 32},
        initial={"strategy": "continue-down"},
        analysis={"peaks": 2},
        execution={"batch": 2},
    )


@pytest.fixture
def write_study(tmp_path):
    """``write_study(text, name="study.toml")``: the text written to a file in ``tmp_path``; returns its path."""

    def write(text: str, name: str = "study.toml"):
        path = tmp_path / name
        path.write_text(text, encoding="utf-8")
        return path

    return write
