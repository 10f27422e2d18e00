"""The old top-level aliases still import, with a DeprecationWarning naming the real module (one release, 0.4)."""

import importlib
import subprocess
import sys

import pytest


@pytest.mark.parametrize("alias, name, real", [("rotorrub.sweep", "run_study", "rotorrub.study.sweep"),
                                                ("rotorrub.lyapunov", "lyapunov_spectrum", "rotorrub.analysis.lyapunov")])
def test_module_aliases_warn_and_give_the_real_function(alias, name, real):
    sys.modules.pop(alias, None)
    with pytest.warns(DeprecationWarning, match=real.replace(".", r"\.")):
        module = importlib.import_module(alias)
    assert getattr(module, name) is getattr(importlib.import_module(real), name)


def test_the_old_names_of_rotorrub_store_warn_and_resolve():
    import rotorrub.store
    from rotorrub.study import store as study_store

    with pytest.warns(DeprecationWarning, match=r"rotorrub\.study\.store\.open_results"):
        assert rotorrub.store.open_results is study_store.open_results
    with pytest.raises(AttributeError):
        rotorrub.store.no_such_name  # noqa: B018


def test_the_store_room_imports_no_runner():
    """``import rotorrub.store`` (the room) loads nothing above it: the alias resolves on use only."""
    code = ("import sys, rotorrub.store.verify, rotorrub.store.root, rotorrub.store.chunks; "
            "print(sorted(m for m in sys.modules if m.startswith(('rotorrub.study', 'rotorrub.transients'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
