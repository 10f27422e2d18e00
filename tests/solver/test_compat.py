"""Numba's private APIs (rotorrub.solver.compat) took effect: the cross-process cache and the refcount-free loop.

Two fresh processes share an empty ``NUMBA_CACHE_DIR`` and integrate a small
field declared :func:`~rotorrub.solver.registry.cacheable` in a module of
their own: the first compiles :func:`~rotorrub.solver.driver.integrate` (a
cache miss, and its compiled stepping loop holds no reference counting), the
second finds it in the cache (a hit, no miss: nothing compiled again). A field
without a fixed identity is the control: its second process misses.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

from rotorrub.solver import compat
from rotorrub.solver.registry import cacheable

FIELD_MODULE = textwrap.dedent(
    """
    from numba import njit
    from rotorrub.solver.registry import cacheable

    @cacheable
    @njit(cache=True, error_model="numpy")
    def spring(t, y, p, dydt):
        dydt[0] = y[1]
        dydt[1] = -p[0] * y[0]

    @njit(cache=True, error_model="numpy")
    def loose_spring(t, y, p, dydt):  # no fixed identity: the control
        dydt[0] = y[1]
        dydt[1] = -p[0] * y[0]
    """
)

CHILD = textwrap.dedent(
    """
    import json, re, sys
    import numpy as np
    import fields
    from rotorrub.solver.driver import integrate, march
    from rotorrub.solver import compat

    rhs = getattr(fields, sys.argv[1])
    out = np.zeros((1, 2)); stats = np.zeros(4, dtype=np.int64)
    status, t, _ = integrate(rhs, 0.0, np.array([1.0, 0.0]), np.array([2.0]), np.array([1.0]), 1e-10, 1e-12, 0.0,
                             10**6, out, stats)
    report = {
        "status": int(status), "t": t, "x": out[0, 0],
        "hits": sum(integrate.stats.cache_hits.values()), "misses": sum(integrate.stats.cache_misses.values()),
        "uuid": compat.fixed_uuid(rhs),
    }
    if report["misses"]:  # compiled here: the stepping loop and what it calls count no references
        ir = integrate.inspect_llvm(integrate.signatures[0])
        loops = [f for f in ir.split("\\ndefine ")[1:] if re.match(r"[^\\n]*@_ZN\\S*driver5march", f)]
        report["march_refcounts"] = sum(f.split("\\n}\\n")[0].count("@NRT_incref(") for f in loops)
        report["march_found"] = len(loops)
    print(json.dumps(report))
    """
)


def _run(tmp_path, name):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=str(tmp_path / "mod"))
    done = subprocess.run([sys.executable, "-c", CHILD, name], env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def field_dir(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("compat")
    (tmp / "mod").mkdir()
    (tmp / "mod" / "fields.py").write_text(FIELD_MODULE)
    return tmp


def test_a_second_process_loads_the_integrator_from_the_cache(field_dir):
    import math

    first = _run(field_dir, "spring")
    second = _run(field_dir, "spring")
    for run in (first, second):
        assert run["status"] == 0 and run["t"] == 2.0
        assert abs(run["x"] - math.cos(2.0)) < 1e-8
    assert first["misses"] == 1 and first["hits"] == 0  # compiled in the first process ...
    assert second["hits"] == 1 and second["misses"] == 0  # ... and only loaded in the second
    assert first["uuid"] == second["uuid"] and first["uuid"].startswith("fields.spring@")
    assert first["x"] == second["x"]
    # the loop was compiled without reference counting (compat.WITHOUT_REFCOUNTS took effect)
    assert first["march_found"] >= 1 and first["march_refcounts"] == 0


def test_without_a_fixed_identity_a_second_process_compiles_again(field_dir):
    """The control: the cache test above can fail."""
    _run(field_dir, "loose_spring")
    second = _run(field_dir, "loose_spring")
    assert second["misses"] == 1 and second["hits"] == 0
    assert second["uuid"] is None or not second["uuid"].startswith("fields.")


def test_fixed_identity_is_set_once_and_only_on_dispatchers():
    from numba import njit

    @njit
    def f(t, y, p, dydt):
        dydt[0] = 0.0

    assert compat.fixed_uuid(f) is None
    assert cacheable(f) is f
    uuid = compat.fixed_uuid(f)
    assert uuid.startswith(f"{f.py_func.__module__}.") and "@" in uuid
    assert not compat.set_fixed_uuid(f, "something else")  # handed out: it stays
    assert compat.fixed_uuid(f) == uuid

    def plain(t, y, p, dydt):
        pass

    assert cacheable(plain) is plain and not compat.set_fixed_uuid(plain, "x")


def test_the_model_fields_have_fixed_identities():
    from rotorrub.model.field import PIECEWISE_FIELDS

    for declared in PIECEWISE_FIELDS:
        for fn in declared:
            uuid = compat.fixed_uuid(fn)
            # named by the module that defines it (model/field.py, forces.py, tangent.py) and its name
            assert fn.py_func.__module__.startswith("rotorrub.model.")
            assert uuid is not None and uuid.startswith(f"{fn.py_func.__module__}.{fn.py_func.__name__}@")


def test_refcount_free_compilation_is_available():
    assert compat.WITHOUT_REFCOUNTS == {"_nrt": False}
