"""Output paths are checked before any work, and every file-system failure is a one-line message.

The checks of :mod:`rotorrub.cli._output` directly (missing folders are created,
unwritable folders, names too long, a full disk, a path that is a folder), then
each writing command as a user calls it: the same policy everywhere (missing
parent folders are created), exit code 2 and the path named when the output
cannot be written, no traceback, and no work done first.
"""

import errno
import os
import subprocess
import sys
from pathlib import Path

import pytest

from rotorrub.cli import _output
from rotorrub.cli._output import writable_file, writable_folder
from rotorrub.model.parameters import ParameterError

LONG = "x" * 300  # longer than NAME_MAX (255) on every Linux file system

# A folder nobody can write to, whoever runs the tests (root ignores permission bits, not /sys)
UNWRITABLE = Path("/sys/rotorrub-test")


def _unwritable() -> bool:
    try:
        os.close(os.open(UNWRITABLE.with_suffix(".probe"), os.O_WRONLY | os.O_CREAT | os.O_EXCL))
    except OSError:
        return True
    os.unlink(UNWRITABLE.with_suffix(".probe"))
    return False


needs_sys = pytest.mark.skipif(not _unwritable(), reason="needs a place no one can create files in (Linux /sys)")


def rotorrub(*args, timeout=240):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


def _refused(call, option):
    with pytest.raises(ParameterError) as info:
        call()
    assert info.value.field == option
    assert "allowed" in str(info.value)
    return str(info.value)


def test_missing_parent_folders_are_created_and_nothing_is_left_behind(tmp_path):
    target = tmp_path / "a" / "b" / "fig.png"
    assert writable_file(target, "plot") == target
    assert target.parent.is_dir() and list(target.parent.iterdir()) == []  # the probe is gone
    store = tmp_path / "c" / "s.zarr"
    writable_folder(store, "out", create=False)
    assert store.parent.is_dir() and not store.exists()  # its writer creates the store
    folder = tmp_path / "d" / "paper"
    writable_folder(folder, "out", create=True)
    assert folder.is_dir() and list(folder.iterdir()) == []


def test_an_existing_file_is_kept_untouched(tmp_path):
    target = tmp_path / "fig.svg"
    target.write_text("old")
    writable_file(target, "plot")
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["fig.svg"]


@pytest.mark.parametrize("name", ["c.txt", "cfile", "fig.png.bak"])
def test_figure_suffixes(tmp_path, name):
    text = _refused(lambda: writable_file(tmp_path / name, "plot"), "plot")
    assert ".png, .svg, .pdf" in text
    assert not (tmp_path / name).exists()


def test_a_name_too_long_is_refused(tmp_path):
    text = _refused(lambda: writable_file(tmp_path / f"{LONG}.png", "plot"), "plot")
    assert "ENAMETOOLONG" in text
    _refused(lambda: writable_folder(tmp_path / f"{LONG}.zarr", "out", create=False), "out")
    _refused(lambda: writable_folder(tmp_path / LONG, "out", create=True), "out")


def test_a_folder_where_a_file_should_be_and_the_reverse(tmp_path):
    (tmp_path / "fig.png").mkdir()
    assert "not a file" in _refused(lambda: writable_file(tmp_path / "fig.png", "plot"), "plot")
    (tmp_path / "data").write_text("")
    assert "not a folder" in _refused(lambda: writable_folder(tmp_path / "data", "out", create=True), "out")
    assert "not a folder" in _refused(lambda: writable_file(tmp_path / "data" / "fig.png", "plot"), "plot")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes to read-only folders; /sys covers it below")
def test_a_read_only_folder_is_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        assert "EACCES" in _refused(lambda: writable_file(ro / "fig.png", "plot"), "plot")
        _refused(lambda: writable_folder(ro / "s.zarr", "out", create=False), "out")
    finally:
        ro.chmod(0o755)


@needs_sys
def test_an_unwritable_place_is_refused():
    _refused(lambda: writable_file(UNWRITABLE / "fig.png", "plot"), "plot")
    _refused(lambda: writable_folder(UNWRITABLE, "out", create=True), "out")


def test_a_full_disk_is_refused(tmp_path, monkeypatch):
    def full(fd, data):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(_output.os, "write", full)
    assert "ENOSPC" in _refused(lambda: writable_file(tmp_path / "fig.png", "plot"), "plot")
    assert "ENOSPC" in _refused(lambda: writable_folder(tmp_path / "s.zarr", "out", create=False), "out")
    assert list(tmp_path.iterdir()) == []  # no probe left behind


# ---------------------------------------------------------------- the commands agree


def test_every_command_creates_missing_parent_folders(tmp_path):
    run_png = tmp_path / "run" / "deep" / "point.png"
    proc = rotorrub("run", "--speed", "3", "--periods", "20", "--keep", "5", "--plot", str(run_png))
    assert proc.returncode == 0, proc.stderr
    assert run_png.read_bytes()[:4] == b"\x89PNG"
    camp = tmp_path / "campbell" / "deep" / "c.png"
    proc = rotorrub("campbell", "--speeds", "1,2", "--plot", str(camp))
    assert proc.returncode == 0, proc.stderr
    assert camp.read_bytes()[:4] == b"\x89PNG" and f"wrote {camp}" in proc.stdout


@needs_sys
@pytest.mark.parametrize("args, option", [
    (["run", "--speed", "3", "--periods", "20", "--keep", "5", "--plot", str(UNWRITABLE / "p.png")], "plot"),
    (["campbell", "--speeds", "1,2", "--plot", str(UNWRITABLE / "c.png")], "plot"),
    (["reproduce", "--quick", "--out", str(UNWRITABLE)], "out"),
])
def test_an_unwritable_output_is_refused_before_any_work(args, option):
    proc = rotorrub(*args)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith(f"Error: {option}: cannot write '{UNWRITABLE}") and "Traceback" not in proc.stderr
    assert proc.stdout == ""  # nothing was computed, nothing printed


def test_a_long_name_is_refused_by_every_command(tmp_path):
    study = tmp_path / "s.toml"
    study.write_text("[grid]\nspeed = [3.0]\n[settings]\nperiods = 20\nkeep = 5\n")
    for args, option in [
        (["run", "--speed", "3", "--periods", "20", "--keep", "5", "--plot", str(tmp_path / f"{LONG}.png")], "plot"),
        (["campbell", "--speeds", "1", "--plot", str(tmp_path / f"{LONG}.svg")], "plot"),
        (["sweep", str(study), "--out", str(tmp_path / f"{LONG}.zarr"), "--workers", "0"], "out"),
        (["reproduce", "--quick", "--out", str(tmp_path / LONG)], "out"),
    ]:
        proc = rotorrub(*args)
        assert proc.returncode == 2, (args[0], proc.stderr)
        assert proc.stderr.startswith(f"Error: {option}: cannot write") and "File name too long" in proc.stderr
        assert "Traceback" not in proc.stderr and proc.stdout == ""
