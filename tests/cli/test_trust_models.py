"""The adversarial cases of issue 24 on the input side: every bad model input answered in a line, before work.

Each row is an input, the exit code it gets and the start of its one-line
message; none prints a traceback, and a refused command leaves what was there
(an output folder) as it was. The commands run in this process (``main``);
those that need a hard timeout (a quantity that used to hang the process, a
warning on stderr) run in a child. Each case takes < 1 s, except where a model
is built (a Python model's kernels compile, a 2000-dof rotor is reduced).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from rotorrub.cli import main

ROOT = Path(__file__).parents[2]
EXAMPLES = ROOT / "examples"
MATRICES = (EXAMPLES / "overhung-as-matrices.toml").read_text()
MACHINE = (EXAMPLES / "machine.toml").read_text()
QUICK = 1.0  # seconds: a refusal before any work
BUILT = 60.0  # seconds: a refusal once a model was built (kernels compiled, a large rotor reduced)


@pytest.fixture(autouse=True, scope="module")
def _warm():
    """pint's registry and the model modules made once: their start-up is not a refusal's time."""
    from rotorrub.model import ndof_files  # noqa: F401
    from rotorrub.model.units import registry

    registry()


def cli(capsys, *args) -> tuple[int, str, str, float]:
    t0 = time.perf_counter()
    with pytest.raises(SystemExit) as exit_info:
        main([str(a) for a in args])
    elapsed = time.perf_counter() - t0
    out = capsys.readouterr()
    return exit_info.value.code, out.out, out.err, elapsed


def child(*args, timeout=60) -> tuple[int, str, float]:
    """``main(args)`` in a child process killed after ``timeout`` s; (exit code, stderr, seconds in the command,
    the unit registry made before: pint's start-up is not the parser's time)."""
    code = ("import sys, time\nfrom rotorrub.cli import main\nfrom rotorrub.model.units import registry\nregistry()\n"
            "t = time.perf_counter()\ntry:\n    main(sys.argv[1:])\n"
            "except SystemExit as e:\n    sys.stderr.write(f'\\nELAPSED {time.perf_counter() - t}\\n')\n"
            "    raise SystemExit(e.code)\n")
    proc = subprocess.run([sys.executable, "-c", code, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)
    err, _, tail = proc.stderr.rpartition("\nELAPSED ")
    return proc.returncode, err.lstrip("\n"), float(tail) if tail else float("nan")


def matrices_model(tmp_path: Path, name: str = "m", npz: Path | None = None, replace=(), extra: str = "") -> Path:
    """examples/overhung-as-matrices.toml in ``tmp_path`` (its .npz beside it), lines replaced, text appended."""
    text = MATRICES
    for old, new in replace:
        assert old in text, old
        text = text.replace(old, new)
    if npz is None:
        npz = tmp_path / "overhung-as-matrices.npz"
        npz.write_bytes((EXAMPLES / "overhung-as-matrices.npz").read_bytes())
    text = text.replace('file = "overhung-as-matrices.npz"', f'file = "{npz.name}"')
    path = tmp_path / f"{name}.toml"
    path.write_text(text + extra)
    return path


def machine_file(tmp_path: Path, key: str, value: str) -> Path:
    lines = [line for line in MACHINE.splitlines() if not line.startswith(f"{key} ")]
    path = tmp_path / "machine.toml"
    path.write_text("\n".join(lines) + f'\n{key} = "{value}"\n')
    return path


def assert_one_line(err: str) -> None:
    assert "Traceback" not in err and err.startswith("Error: ") and err.count("\n") == 1, err


# ---------------------------------------------------------------- quantities and the speed rule

POWER = "10**10**10 rpm"


@pytest.mark.parametrize("where", ["--speed", "model file", "machine file"])
def test_a_tower_of_powers_is_refused_at_once_wherever_a_quantity_is_read(tmp_path, where):
    if where == "--speed":
        args = ["run", "--machine", EXAMPLES / "machine.toml", "--speed", POWER]
        field = "speed"
    elif where == "model file":
        args = ["run", "--model", matrices_model(tmp_path, replace=[('speed = "6.9 rad/s"', f'speed = "{POWER}"')])]
        field = "model.speed"
    else:
        args = ["run", "--machine", machine_file(tmp_path, "k_s", "10**10**10 N/m"), "--speed", "3000 rpm"]
        field = "machine.k_s"
    code, err, elapsed = child(*args, timeout=30)  # main at b30a259 never returned
    assert code == 2 and err.startswith(f"Error: {field}: got '10**10**10 "), err
    assert "an exponent that is not a number" in err and "Traceback" not in err
    assert elapsed < QUICK


@pytest.mark.parametrize("args, start", [
    (["run", "--speed", "1e30"], "Error: speed: got '1e30'; allowed: a finite number > 0 and <= 1000"),
    (["run", "--machine", EXAMPLES / "machine.toml", "--speed", "1e30 rpm"],
     "Error: speed: got '1e30 rpm'; allowed: a spin speed <= 1000 × the model's unit ω1 = 1.90809e+06 rpm"),
    (["run", "--model", EXAMPLES / "overhung-as-matrices.toml", "--speed", "1e30 rpm"],
     "Error: speed: got '1e30 rpm'; allowed: a spin speed <= 1000 × the model's unit ω1 = 9549.3 rpm"),
    (["run", "--model", EXAMPLES / "overhung-as-matrices.toml", "--speed", "1001 rad/s"],
     "Error: speed: got '1001 rad/s'; allowed: a spin speed <= 1000 × the model's unit ω1 = 9549.3 rpm"),
    (["branch", "--model", EXAMPLES / "overhung-as-matrices.toml", "--speed", "1e30 rpm"],
     "Error: speed: got '1e30 rpm'; allowed: a spin speed <= 1000"),
])
def test_one_speed_rule_for_every_model(capsys, args, start):
    code, _, err, elapsed = cli(capsys, *args)
    assert code == 2 and err.startswith(start), err
    assert_one_line(err)
    assert elapsed < QUICK


def test_the_speed_rule_in_rpm_is_the_model_s_own_scale():
    """1000 ω1 in rpm from the scales, independently: the overhung rotor as matrices has ω1 = 1 rad/s, the machine
    of examples/machine.toml ωn = sqrt(kφ / (Jt + m a²)) (docs/units.md)."""
    import math

    from rotorrub.model.machine import load_machine, speed_ratio
    from rotorrub.model.parameters import ParameterError

    wn = math.sqrt(1.72e5 / (0.308 + 25 * 0.4**2))
    assert speed_ratio(load_machine(EXAMPLES / "machine.toml"), f"{999.999 * wn} rad/s") == pytest.approx(999.999)
    with pytest.raises(ParameterError, match=re.escape(f"= {1000 * wn * 60 / (2 * math.pi):.6g} rpm")):
        speed_ratio(load_machine(EXAMPLES / "machine.toml"), f"{1000.001 * wn} rad/s")


def test_a_model_file_speed_beyond_the_rule_is_refused_as_typed(tmp_path, capsys):
    path = matrices_model(tmp_path, replace=[('speed = "6.9 rad/s"', 'speed = "1e30 rpm"')])
    code, _, err, elapsed = cli(capsys, "run", "--model", path)
    assert code == 2 and err.startswith("Error: model.speed: got '1e30 rpm'; allowed: a spin speed <= 1000 × the "
                                        "model's unit ω1 = 9549.3 rpm"), err
    assert elapsed < QUICK


# ---------------------------------------------------------------- every model input, before work


def _complex(tmp_path):
    data = dict(np.load(EXAMPLES / "overhung-as-matrices.npz"))
    np.savez(tmp_path / "c.npz", **{**data, "K": data["K"] + 1e-3j})
    return tmp_path / "c.npz"


def _truncated(tmp_path):
    raw = (EXAMPLES / "overhung-as-matrices.npz").read_bytes()
    (tmp_path / "t.npz").write_bytes(raw[: len(raw) // 2])
    return tmp_path / "t.npz"


def _garbled(tmp_path):
    raw = bytearray((EXAMPLES / "overhung-as-matrices.npz").read_bytes())
    raw[120:200] = bytes(80)
    (tmp_path / "g.npz").write_bytes(bytes(raw))
    return tmp_path / "g.npz"


def _fifo(tmp_path):
    os.mkfifo(tmp_path / "f.npz")
    return tmp_path / "f.npz"


def _huge(tmp_path):
    with open(tmp_path / "h.npz", "wb") as f:  # sparse: no disk is used
        f.truncate(2 * 1024**3 + 1)
    return tmp_path / "h.npz"


def _strings(tmp_path):
    data = dict(np.load(EXAMPLES / "overhung-as-matrices.npz"))
    np.savez(tmp_path / "s.npz", **{**data, "C": np.array([["a", "b"], ["c", "d"]])})
    return tmp_path / "s.npz"


@pytest.mark.parametrize("make, start", [
    (_complex, "Error: model.file: '{path}': array K has dtype complex128 (complex: its imaginary part would be "
               "dropped)"),
    (_truncated, "Error: model.file: '{path}' is not a readable .npz (BadZipFile"),
    (_garbled, "Error: model.file: '{path}' is not a readable .npz ("),
    (_fifo, "Error: model.file: '{path}' is not a "),
    (_huge, "Error: model.file: '{path}' has 2,147,483,649 bytes; allowed: at most 2,147,483,648 bytes (2 GiB)"),
    (_strings, "Error: model.file: '{path}': array C has dtype <U1 (not a real number)"),
])
def test_a_bad_npz_is_refused_naming_model_file(tmp_path, capsys, make, start):
    npz = make(tmp_path)
    code, _, err, elapsed = cli(capsys, "run", "--model", matrices_model(tmp_path, npz=npz))
    assert code == 2 and err.startswith(start.format(path=npz)), err
    assert_one_line(err)
    assert elapsed < QUICK


def test_the_npz_checks_read_nothing_of_a_fifo_or_a_huge_file(tmp_path):
    """Directly on the reader, past the model file's own ``is_file`` check: a FIFO would block a read forever."""
    from rotorrub.model.ndof_files import _read_npz
    from rotorrub.model.parameters import ParameterError

    with pytest.raises(ParameterError, match="is not a regular file"):
        _read_npz(_fifo(tmp_path))
    with pytest.raises(ParameterError, match="allowed: at most 2,147,483,648 bytes"):
        _read_npz(_huge(tmp_path))


@pytest.mark.parametrize("extra, start", [
    ('\n[[contact]]\ndofs = [1, 2]\nclearance = "1 m"\nstiffness = "1 N/m"\n',
     "Error: contact[1].dofs: got [1, 2]: dof 1 is already a dof of contact[0]; allowed: one contact per dof"),
    ('\n[[contact]]\ndofs = [0, 1]\nclearance = "2 m"\nstiffness = "1 N/m"\n',
     "Error: contact[1].dofs: got [0, 1]: dof 0 is already a dof of contact[0]"),
    ("\n[grid]\nspeed = [1, 2]\n",
     "Error: grid: unknown table of a model of kind 'matrices'; allowed: model, contact, unbalance"),
    ("\n[settings]\nperiods = 10\n", "Error: settings: unknown table of a model of kind 'matrices'"),
])
def test_a_bad_model_file_is_refused_naming_the_table(tmp_path, capsys, extra, start):
    code, _, err, elapsed = cli(capsys, "run", "--model", matrices_model(tmp_path, extra=extra))
    assert code == 2 and err.startswith(start), err
    assert_one_line(err)
    assert elapsed < QUICK


def test_a_repeated_value_is_refused(capsys):
    code, _, err, elapsed = cli(capsys, "run", "--model", EXAMPLES / "overhung-as-matrices.toml",
                                "--value", "mu=0.1", "--value", "mu=0.3")
    assert code == 2 and err.startswith("Error: value: got 'mu' twice (mu=0.1, mu=0.3); allowed: each name once"), err
    assert elapsed < QUICK


# ---------------------------------------------------------------- Python models: faults caught at load

TINY = '''"""A free isotropic oscillator (x, y) under unbalance, clearance 1, no contact force."""
import math

import numpy as np
from numba import njit

from rotorrub.model import Contact, ContactObservables, FieldModel


@njit(cache=True)
def rhs(t, y, p, dydt):
    w = p[0]
    dydt[0] = y[2]
    dydt[1] = y[3]
    dydt[2] = -y[0] - 2.0 * p[2] * y[2] + p[1] * w * w * math.cos(w * t)
    dydt[3] = -y[1] - 2.0 * p[2] * y[3] + p[1] * w * w * math.sin(w * t)


@njit(cache=True)
def jacobian(t, y, p, J):
    J[:, :] = 0.0
    J[0, 2] = 1.0
    J[1, 3] = 1.0
    J[2, 0] = -1.0
    J[3, 1] = -1.0
    J[2, 2] = -2.0 * p[2]
    J[3, 3] = -2.0 * p[2]


def observe(model, t, y):
    z = np.zeros_like(y[:, 0])
    return [ContactObservables(y[:, 0], y[:, 1], y[:, 2], y[:, 3], z, z)]


def make_model(**values):
    return FieldModel(name="tiny", state_names=("x", "y", "vx", "vy"), contacts=(Contact("stator", 1.0),),
                      rhs=rhs, jacobian=jacobian, observe=observe, values={"speed": 1.5, "e": 0.1, "zeta": 0.05,
                                                                          **values})
'''
FAULTS = {
    "raises": ("def make_model(**values):\n", "def make_model(**values):\n    raise ValueError('no such rotor')\n"),
    "fewer_states": ('("x", "y", "vx", "vy")', '("x", "y", "vx")'),
    "more_states": ('("x", "y", "vx", "vy")', '("x", "y", "vx", "vy", "z")'),
    "not_numba": ("@njit(cache=True)\ndef rhs", "def rhs"),
    "rhs_raises": ("    w = p[0]\n", "    w = p[0]\n    if w > 0:\n        raise ValueError('rhs refuses')\n"),
    "rhs_nan": ("    dydt[0] = y[2]\n", "    dydt[0] = np.nan\n"),
    "wrong_jacobian": ("    J[2, 0] = -1.0\n", "    J[2, 0] = -2.0\n"),
}


def python_model(tmp_path: Path, fault: str | None, extra: str = "") -> tuple[Path, Path]:
    source = TINY
    if fault is not None:
        old, new = FAULTS[fault]
        assert old in source, old
        source = source.replace(old, new)
    module = tmp_path / f"{fault or 'tiny'}.py"
    module.write_text(source)
    path = tmp_path / f"{fault or 'tiny'}.toml"
    path.write_text(f'[model]\nkind = "python"\nfile = "{module.name}"\n{extra}')
    return path, module


def _line(module: Path, text: str) -> int | None:
    return next((i for i, line in enumerate(module.read_text().splitlines(), 1) if line.startswith(text)), None)


@pytest.mark.parametrize("fault, start", [
    ("raises", "Error: model.factory: make_model() raised at {module}:{raise}: ValueError: no such rotor"),
    ("fewer_states", "Error: model.file: rhs ({module}:{rhs}) writes dydt beyond its 3 states (state_names)"),
    ("more_states", "Error: model.file: rhs ({module}:{rhs}) gives dydt[4] = nan at x0 (not finite, not written"),
    ("not_numba", "Error: model.file: rhs of model 'tiny' ({module}:{rhs}) is not a Numba kernel"),
    ("rhs_raises", "Error: model.file: rhs ({module}:{rhs}) raised at x0: ValueError: rhs refuses"),
    ("rhs_nan", "Error: model.file: rhs ({module}:{rhs}) gives dydt[0] = nan at x0"),
])
def test_a_python_model_fault_is_caught_at_load_with_its_file_and_line(tmp_path, capsys, fault, start):
    path, module = python_model(tmp_path, fault)
    code, out, err, elapsed = cli(capsys, "run", "--model", path, "--periods", "20", "--keep", "5")
    lines = {"module": module, "raise": _line(module, "    raise ValueError"), "rhs": _line(module, "def rhs") - (
        0 if fault == "not_numba" else 1)}
    assert code == 2 and err.startswith(start.format(**lines)), err
    assert_one_line(err)
    assert out == "" and elapsed < BUILT


def test_a_wrong_jacobian_is_refused_on_request(tmp_path, capsys):
    path, module = python_model(tmp_path, "wrong_jacobian", 'check_jacobian = "refuse"\n')
    code, _, err, elapsed = cli(capsys, "run", "--model", path, "--periods", "20", "--keep", "5")
    # J[2, 0] is -2 where the field's ∂f2/∂x = -1: off by 1 against max|J_fd| = 1
    assert code == 2 and err.startswith(f"Error: model.file: jacobian ({module}:{_line(module, 'def jacobian') - 1}) "
                                        "differs from central differences of rhs by 1 (relative"), err
    assert_one_line(err)
    assert elapsed < BUILT


def test_a_wrong_jacobian_is_a_warning_by_default_and_a_bad_check_is_refused(tmp_path, capsys):
    path, _ = python_model(tmp_path, "wrong_jacobian")
    with pytest.warns(RuntimeWarning, match=r"model\.file: jacobian .* differs from central differences of rhs by 1 "):
        from rotorrub.model import load_model

        load_model(path)
    bad, _ = python_model(tmp_path, None, 'check_jacobian = "maybe"\n')
    code, _, err, elapsed = cli(capsys, "run", "--model", bad)
    assert code == 2 and err.startswith("Error: model.check_jacobian: got 'maybe'; allowed: warn, refuse, off"), err
    assert elapsed < QUICK


def test_a_right_jacobian_passes_without_a_warning(tmp_path):
    """The same model without the fault loads without a warning; its Jacobian is exact (a linear field)."""
    import warnings

    from rotorrub.model import load_model

    path, _ = python_model(tmp_path, None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = load_model(path)
    from rotorrub.model.user import jacobian_error

    assert jacobian_error(model)[0] < 1e-8


# ---------------------------------------------------------------- sizes, refused before work


def test_a_model_basin_beyond_its_starts_is_refused_before_any_state_is_made(tmp_path, capsys):
    out = tmp_path / "kept"
    out.mkdir()
    (out / "result.txt").write_text("computed before")
    code, _, err, elapsed = cli(capsys, "basin", "--model", EXAMPLES / "overhung-as-matrices.toml",
                                "--x", "q0:-4:4:100000", "--y", "q1:-4:4:100000")
    assert code == 2 and err.startswith("Error: y: got a 100000 x 100000 grid (10,000,000,000 starts); allowed: at "
                                        "most 4,000,000 starts"), err
    assert_one_line(err)
    assert elapsed < QUICK and (out / "result.txt").read_text() == "computed before"


def test_a_continuation_study_beyond_its_branches_is_refused_before_any_is_made(tmp_path, capsys):
    study = tmp_path / "branches.toml"
    study.write_text("[parameters]\ne = 0.353\n[grid]\nmu = {start = 0, stop = 0.5, num = 100000}\n"
                     "zeta = {start = 0.01, stop = 0.02, num = 100000}\n[continuation]\nstart = 0.5\nto = 2.0\n")
    out = tmp_path / "b.zarr"
    code, _, err, elapsed = cli(capsys, "sweep", study, "--out", out)
    assert code == 2 and err.startswith("Error: grid: got 10,000,000,000 branches (100000 x 100000 grid points × 1 "
                                        "continuation(s)); allowed: at most 10,000 branches"), err
    assert_one_line(err)
    assert elapsed < QUICK and not out.exists()


@pytest.mark.parametrize("command", ["run", "sweep"])
def test_a_full_lyapunov_spectrum_of_a_2000_dof_rotor_is_refused_before_any_run(tmp_path, capsys, command):
    n = 2000
    np.savez_compressed(tmp_path / "big.npz", M=np.eye(n), C=0.02 * np.eye(n), G=np.zeros((n, n)),
                        K=np.diag(1.0 + 0.01 * np.arange(n)))
    path = matrices_model(tmp_path, npz=tmp_path / "big.npz")
    out = tmp_path / "s.zarr"
    if command == "run":
        args, field = ["run", "--model", path, "--lyapunov"], "lyapunov"
    else:
        study = tmp_path / "study.toml"
        study.write_text(f'[model]\nfile = "{path.name}"\n[grid]\nspeed = [1.0, 2.0]\n[analysis]\nlyapunov = true\n')
        args, field = ["sweep", study, "--out", out], "analysis.lyapunov"
    code, _, err, elapsed = cli(capsys, *args)
    assert code == 2 and err.startswith(f"Error: {field}: a model of 4,000 states has 4,000 exponents: its tangent "
                                        "system holds 16,004,001 entries"), err
    assert_one_line(err)
    assert elapsed < BUILT and not out.exists()
