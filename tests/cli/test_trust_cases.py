"""The cases of the adversarial round (issue 16), each with the exit code and the message it now gets.

Bad input: exit 2, one line naming the field, before any work, no traceback.
A failed computation: exit 1, its report printed all the same. Most cases run
the console entry point in this process (``main``), so they cost no
interpreter start each; those that need a real process say so.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rotorrub.cli import main

MACHINE = (Path(__file__).parents[2] / "examples" / "machine.toml").read_text()


def cli(capsys, *args) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as exit_info:
        main(list(args))
    out = capsys.readouterr()
    return exit_info.value.code, out.out, out.err


def rotorrub(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


def machine_file(tmp_path, **changes) -> Path:
    text = MACHINE
    for key, value in changes.items():
        lines = [line for line in text.splitlines() if not line.startswith(f"{key} ")]
        text = "\n".join(lines) + f"\n{key} = {value}\n"
    path = tmp_path / "m.toml"
    path.write_text(text)
    return path


# ---------------------------------------------------------------- sizes and limits, before any work


@pytest.mark.parametrize("args, start", [
    (["basin", "--speed", "3", "--x", "phi_x:-2:2:100000", "--y", "phi_y:-2:2:100000"],
     "Error: y: got a 100000 x 100000 grid (10,000,000,000 starts); allowed: at most 4,000,000 starts"),
    (["basin", "--speed", "3", "--x", "phi_x:-1e9:1e9:3", "--y", "phi_y:-2:2:3"],
     "Error: x: in 'phi_x:-1e9:1e9:3', phi_x.start: got -1000000000.0; allowed: a finite number with |value| <= 1e+06"),
    (["basin", "--speed", "3", "--x", "phi_x:-2:2:3", "--y", "phi_y:-2:2:3", "--fix", "dphi_x=1e7"],
     "Error: dphi_x: got 10000000.0; allowed: a finite number with |value| <= 1e+06"),
    (["branch", "--speed", "1", "--max-points", "1e30"],
     "Error: max_points: got '1e30'; allowed: an integer >= 2 and <= 100000"),
    (["branch", "--speed", "1", "--to", "1e6", "--max-points", "5000000"],
     "Error: max_points: got '5000000'; allowed: an integer >= 2 and <= 100000"),
    (["branch", "--speed", "1", "--max-points", "1e12"],
     "Error: max_points: got '1e12'; allowed: an integer >= 2 and <= 100000"),
    (["runup", "--from", "1", "--to", "2", "--rate", "1e-3", "--lead-in", "1e12"],
     "Error: lead_in: got '1e12'; allowed: an integer >= 0 and <= 1e+08"),
    (["runup", "--from", "1e-9", "--to", "2", "--rate", "1e-3"],
     "Error: from: got 1e-09: the lead-in of 200 periods at that speed lasts 2e+11 natural periods"),
    (["branch", "--speed", "1", "--to", "abc"], "Error: to: got 'abc', not a number"),
])
def test_sizes_and_limits_are_refused_before_any_work(capsys, args, start):
    t0 = time.perf_counter()
    code, _, err = cli(capsys, *args)
    assert code == 2 and err.startswith(start), err
    assert time.perf_counter() - t0 < 5  # no work was started


def test_integer_options_take_the_exponent_form_as_every_other_integer_option():
    from rotorrub.continuation.api import check_max_points

    assert check_max_points("1e3") == 1000 and check_max_points(400.0) == 400


def test_a_study_with_max_points_too_large_is_refused_naming_its_key(tmp_path, capsys):
    study = tmp_path / "b.toml"
    study.write_text('[parameters]\ne = 0.353\n[continuation]\nstart = 0.5\nto = 2.0\nmax_points = 1e11\n')
    code, _, err = cli(capsys, "sweep", str(study), "--out", str(tmp_path / "b.zarr"))
    assert code == 2 and err.startswith("Error: continuation.max_points: got 100000000000.0; allowed: an integer >= 2 "
                                        "and <= 100000"), err
    assert not (tmp_path / "b.zarr").exists()


# ---------------------------------------------------------------- output paths, before any work


def _bad_paths(tmp_path: Path) -> dict[str, str]:
    (tmp_path / "afile").write_text("x")
    return {"parent is a file": str(tmp_path / "afile" / "x.png"),
            "300-character name": str(tmp_path / ("n" * 300 + ".png"))}


@pytest.mark.parametrize("command", [
    ["branch", "--speed", "0.5", "--to", "8", "--plot"],
    ["runup", "--from", "2.5", "--to", "3.0", "--rate", "0.01", "--plot"],
    ["basin", "--speed", "3", "--x", "phi_x:-2:2:3", "--y", "phi_y:-2:2:3", "--plot"],
    ["basin", "--speed", "3", "--x", "phi_x:-2:2:3", "--y", "phi_y:-2:2:3", "--out"],
])
def test_outputs_are_checked_before_any_work(tmp_path, capsys, command):
    for why, path in _bad_paths(tmp_path).items():
        target = path if command[-1] == "--plot" else path[:-4] + ".zarr"
        t0 = time.perf_counter()
        code, _, err = cli(capsys, *command, target)
        assert code == 2 and err.startswith(f"Error: {command[-1][2:]}: cannot write"), (why, err)
        assert time.perf_counter() - t0 < 5, why


def test_a_continuation_study_checks_its_output_folder_first(tmp_path, capsys):
    study = tmp_path / "b.toml"
    study.write_text('[parameters]\ne = 0.353\n[continuation]\nstart = 0.5\nto = 2.0\n')
    (tmp_path / "afile").write_text("x")
    code, _, err = cli(capsys, "sweep", str(study), "--out", str(tmp_path / "afile" / "b.zarr"))
    assert code == 2 and err.startswith("Error: out: cannot write"), err


# ---------------------------------------------------------------- a failed computation exits 1


@pytest.mark.parametrize("args", [
    ["branch", "--speed", "6.9", "--e", "0.353", "--from", "orbit", "--periods", "1"],
    ["branch", "--speed", "6.9", "--e", "0.353", "--from", "orbit", "--max-steps", "10"],
    ["branch", "--speed", "3.0", "--from", "orbit"],
])
def test_a_failed_branch_exits_1_with_its_report(capsys, args):
    code, out, err = cli(capsys, *args)
    assert code == 1, (out, err)
    assert "status           failed" in out


def test_a_failed_ramp_exits_1_with_its_report(capsys):
    code, out, _ = cli(capsys, "runup", "--from", "2.5", "--to", "3.0", "--rate", "0.01", "--max-steps", "10",
                       "--lead-in", "0")
    assert code == 1 and "status        failed" in out, out


# ---------------------------------------------------------------- Dask: the address first, no store left behind


def test_a_malformed_scheduler_address_is_refused_at_once(tmp_path, capsys):
    t0 = time.perf_counter()
    code, _, err = cli(capsys, "basin", "--speed", "3", "--x", "phi_x:-2:2:3", "--y", "phi_y:-2:2:3",
                       "--scheduler", "x:::y", "--out", str(tmp_path / "a.zarr"))
    assert code == 2 and err.startswith("Error: scheduler: got 'x:::y'; allowed: a Dask scheduler address"), err
    assert time.perf_counter() - t0 < 5 and not (tmp_path / "a.zarr").exists()


def test_an_unreachable_scheduler_leaves_no_store_behind(tmp_path):
    pytest.importorskip("distributed")
    t0 = time.perf_counter()
    out = rotorrub("basin", "--speed", "3", "--x", "phi_x:-2:2:3", "--y", "phi_y:-2:2:3",
                   "--scheduler", "tcp://127.0.0.1:1", "--out", str(tmp_path / "a.zarr"))
    assert out.returncode == 2 and out.stderr.startswith("Error: scheduler: cannot reach 'tcp://127.0.0.1:1'"), out.stderr
    assert "Traceback" not in out.stderr and not (tmp_path / "a.zarr").exists()
    assert time.perf_counter() - t0 < 30
    out = rotorrub("reproduce", "--quick", "--out", str(tmp_path / "rep"), "--scheduler", "tcp://127.0.0.1:1")
    assert out.returncode == 2 and "scheduler" in out.stderr and not (tmp_path / "rep").exists(), out.stderr


def test_a_continuation_study_does_not_ignore_a_scheduler(tmp_path, capsys):
    study = tmp_path / "b.toml"
    study.write_text('[parameters]\ne = 0.353\n[continuation]\nstart = 0.5\nto = 2.0\n')
    code, _, err = cli(capsys, "sweep", str(study), "--out", str(tmp_path / "b.zarr"), "--scheduler", "tcp://h:8786")
    assert code == 2 and err.startswith("Error: scheduler: got 'tcp://h:8786': a [continuation] study"), err


# ---------------------------------------------------------------- study and machine values, at load


def test_a_study_with_a_speed_ramp_is_refused_at_load(tmp_path, capsys):
    study = tmp_path / "s.toml"
    study.write_text("[parameters]\ne = 0.353\nspeed_rate = -0.01\n[grid]\nspeed = [5.0, 6.0]\n")
    code, _, err = cli(capsys, "sweep", str(study), "--out", str(tmp_path / "s.zarr"))
    assert code == 2 and err.startswith("Error: parameters.speed_rate: got -0.01: a speed ramp is a transient"), err
    assert not (tmp_path / "s.zarr").exists()


@pytest.mark.parametrize("key, value, start", [
    ("e", '"1e30 m"', "Error: machine.e: got '1e30 m': e/c* = "),
    ("m", '"__import__(\\"os\\").system(\\"true\\") kg"', "Error: machine.m: got "),
    ("m", '"kg kg ("', "Error: machine.m: got 'kg kg (', not a quantity pint can read"),
])
def test_machine_values_are_refused_naming_the_key(tmp_path, capsys, key, value, start):
    path = machine_file(tmp_path, **{key: value})
    code, _, err = cli(capsys, "run", "--machine", str(path), "--speed", "3000 rpm")
    assert code == 2 and err.startswith(start), err
    assert "Traceback" not in err


def test_a_typed_speed_is_echoed_as_typed(tmp_path, capsys):
    code, _, err = cli(capsys, "run", "--machine", str(machine_file(tmp_path)), "--speed", "-3000 rpm")
    assert code == 2 and err.startswith("Error: speed: got '-3000 rpm'; allowed: a spin speed [rad/s]"), err


def test_an_infinite_quantity_message_reads_right():
    from rotorrub.model.parameters import ParameterError
    from rotorrub.model.units import SPEED, to_si

    with pytest.raises(ParameterError) as err:
        to_si("inf rpm", "speed", SPEED)
    assert str(err.value) == "speed: got 'inf rpm', not finite; allowed: a spin speed [rad/s], e.g. '3000 rpm'"


# ---------------------------------------------------------------- the Python API


@pytest.mark.parametrize("call, field", [
    (lambda cb, P: cb("x"), "params"),
    (lambda cb, P: cb(P, to="abc"), "to"),
    (lambda cb, P: cb(P, settings="x"), "settings"),
    (lambda cb, P: cb(P, simulation={"periods": 3}), "simulation"),
    (lambda cb, P: cb(P, max_points=1e12), "max_points"),
    (lambda cb, P: cb(P, vary=3), "vary"),
])
def test_continue_branch_raises_parameter_errors(call, field):
    from rotorrub.continuation import continue_branch
    from rotorrub.model.parameters import ParameterError, RotorParameters

    with pytest.raises(ParameterError) as err:
        call(continue_branch, RotorParameters(speed=0.5))
    assert err.value.field == field


# ---------------------------------------------------------------- messages


def test_a_garbled_root_is_reported_in_one_readable_line(tmp_path):
    from rotorrub.study.integrity import verify
    from rotorrub.study.sweep import run_study

    text = "[parameters]\ne = 0.353\n[grid]\nspeed = [5.0, 6.0]\n[settings]\nperiods = 20\nkeep = 5\nsamples_per_period = 8\n"
    path = tmp_path / "s.zarr"
    run_study(text, path, workers=0, progress=False)
    (path / "zarr.json").write_text("{garbage")
    assert verify(path).root == [f"{path / 'zarr.json'} is lost or unreadable (its copy rotorrub.root.json is intact)"]


def test_info_escapes_control_characters_of_a_study_name(tmp_path):
    from rotorrub.cli.study import format_info, printable

    assert printable("bell\x07name") == "bell\\x07name"
    info = {"path": "p", "title": "a\x07b", "rotorrub_version": "0", "grid": [], "starts": 1, "strategy": "rest",
            "points": 1, "done": 1, "failed": 0, "complete": True}
    assert "\x07" not in format_info(info) and "a\\x07b" in format_info(info)


def test_samples_that_alias_the_forcing_get_a_warning(capsys):
    code, out, err = cli(capsys, "run", "--speed", "3", "--samples-per-period", "1", "--periods", "50", "--keep", "10")
    assert code == 0 and err.startswith("Warning: samples_per_period = 1: the forcing frequency"), err
    from rotorrub.model.parameters import aliasing_warning

    assert aliasing_warning(64, 3.0, 10.0) is None
    assert "fmax = 10" in aliasing_warning(4, 3.0, 10.0)


# ---------------------------------------------------------------- basin and branch stores at the command line


def test_info_and_plot_on_a_basin_store(tmp_path):
    path = tmp_path / "b.zarr"
    out = rotorrub("basin", "--speed", "3.39", "--e", "0.353", "--x", "phi_x:-2:2:3", "--y", "phi_y:-2:2:2",
                   "--periods", "100", "--keep", "20", "--workers", "0", "--out", str(path), "--quiet")
    assert out.returncode == 0, out.stderr
    shutil.copyfile(path / "r_max" / "c" / "0" / "0", path / "r_max" / "c" / "1" / "0")  # a chunk copied over another
    out = rotorrub("info", str(path))
    assert out.returncode == 0 and "basin map store" in out.stdout and "DAMAGED r_max" in out.stdout, out.stdout
    assert "complete" not in out.stdout.split("rows", 1)[1].splitlines()[0]
    out = rotorrub("plot", str(path), "--kind", "bifurcation", "--out", str(tmp_path / "x.png"))
    assert out.returncode == 2 and "is a basin map store" in out.stderr and "Traceback" not in out.stderr


@pytest.mark.parametrize("call, field", [
    (lambda bm, ramp, P: bm("x", None), "params"),
    (lambda bm, ramp, P: bm(P, "x"), "slice"),
    (lambda bm, ramp, P: ramp("x", 1.0, 2.0, 0.1), "params"),
    (lambda bm, ramp, P: ramp(P, 1.0, 2.0, 0.1, settings="x"), "settings"),
])
def test_basin_map_and_ramp_raise_parameter_errors(call, field):
    from rotorrub.model.parameters import ParameterError, RotorParameters
    from rotorrub.transients.basins import basin_map
    from rotorrub.transients.runup import ramp

    with pytest.raises(ParameterError) as err:
        call(basin_map, ramp, RotorParameters(speed=1.0))
    assert err.value.field == field
