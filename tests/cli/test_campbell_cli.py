"""`rotorrub campbell`: output shape, speed grammar, usage errors (exit code 2)."""

import json
import subprocess
import sys

import pytest

from rotorrub.cli import main
from rotorrub.cli.campbell import parse_speeds


def run_main(capsys, *args):
    with pytest.raises(SystemExit) as exc:
        main(list(args))
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_json_comma_list(capsys):
    code, out, err = run_main(capsys, "campbell", "--speeds", "4,6.9", "--json")
    assert code == 0, err
    d = json.loads(out)
    assert set(d) == {"speeds", "linear", "stiffened"}
    assert d["speeds"] == [4.0, 6.9]
    assert d["linear"]["forward"][1] == pytest.approx(1.6084, abs=1e-4)
    assert d["linear"]["backward"][1] == pytest.approx(0.6217, abs=1e-4)
    assert d["stiffened"]["forward"][1] == pytest.approx(2.0944, abs=1e-4)
    assert d["stiffened"]["backward"] == pytest.approx([1.2638, 1.1077], abs=1e-4)
    assert all(v > 0 for group in ("linear", "stiffened") for key in ("forward", "backward") for v in d[group][key])


def test_range_includes_the_end_on_the_grid(capsys):
    code, out, _ = run_main(capsys, "campbell", "--speeds", "0:8:0.05", "--json")
    assert code == 0
    speeds = json.loads(out)["speeds"]
    assert len(speeds) == 161 and speeds[0] == 0.0 and speeds[-1] == 8.0
    assert speeds[3] == 0.15  # printed as the grid value, not 0.15000000000000002
    assert parse_speeds("0:1:0.3") == [0.0, 0.3, 0.6, 0.9]
    assert parse_speeds("2:2:1") == [2.0]
    assert parse_speeds(" 4 , 6.9 ") == [4.0, 6.9]


def test_options_and_table(capsys, tmp_path):
    png = tmp_path / "c.png"
    code, out, err = run_main(capsys, "campbell", "--speeds", "6.9", "--beta", "2", "--radius", "6",
                              "--rolling", "--plot", str(png))
    assert code == 0, err
    assert "stiff BW" in out and "roll BW" in out
    first = out.splitlines()[1].split()
    assert float(first[0]) == 6.9
    assert float(first[4]) == pytest.approx((-0.143 * 6.9 + (0.143**2 * 6.9**2 + 12) ** 0.5) / 2, abs=1e-4)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "args, field",
    [
        (["--speeds", "0:1:0"], "speeds"),
        (["--speeds", "1:0:0.1"], "speeds"),
        (["--speeds", "1:2"], "speeds"),
        (["--speeds", "a,b"], "speeds"),
        (["--speeds", "-1,2"], "speeds"),
        (["--speeds", "nan"], "speeds"),
        (["--speeds", ""], "speeds"),
        (["--beta", "-1"], "beta"),
        (["--Jp", "x"], "Jp"),
        (["--radius", "0.5"], "radius"),
    ],
)
def test_bad_input_is_a_usage_error(capsys, args, field):
    code, out, err = run_main(capsys, "campbell", *args)
    assert code == 2
    assert field in err and "allowed" in err and "Traceback" not in err
    assert out == ""


def test_console_entry_point():
    out = subprocess.run([sys.executable, "-m", "rotorrub", "campbell", "--speeds", "6.9", "--json"],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["stiffened"]["backward"][0] == pytest.approx(1.1077, abs=1e-4)


@pytest.mark.parametrize("speeds", ["1e300", "0:2000:500", "1001", "4,1e3,1e4"])
def test_speeds_out_of_range_are_refused_never_printed_as_infinity(capsys, speeds):
    code, out, err = run_main(capsys, "campbell", "--speeds", speeds, "--json")
    assert code == 2 and err.startswith("Error: speeds:") and "1000" in err
    assert out == "" and "Infinity" not in out


def test_json_is_strict_at_the_largest_speed(capsys):
    code, out, err = run_main(capsys, "campbell", "--speeds", "0,1000", "--radius", "1e6", "--rolling", "--json")
    assert code == 0, err
    d = json.loads(out, parse_constant=lambda name: pytest.fail(f"{name} in the JSON output"))
    # the closed forms of docs/model.md §4 at Ω = 1000, k = 1: ω = (±JpΩ + sqrt(Jp²Ω² + 4))/2
    jp, om = 0.143, 1000.0
    assert d["linear"]["forward"][1] == pytest.approx((jp * om + (jp**2 * om**2 + 4) ** 0.5) / 2, rel=1e-12)


@pytest.mark.parametrize("name", ["c.txt", "cfile", "c.png.txt"])
def test_plot_suffix_is_checked_before_any_work(capsys, tmp_path, name):
    code, out, err = run_main(capsys, "campbell", "--speeds", "1,2", "--plot", str(tmp_path / name))
    assert code == 2 and err.startswith("Error: plot:") and ".png, .svg, .pdf" in err
    assert out == "" and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("suffix, magic", [(".svg", b"<?xml"), (".pdf", b"%PDF")])
def test_plot_writes_exactly_the_name_given(capsys, tmp_path, suffix, magic):
    path = tmp_path / f"c{suffix}"
    code, out, _ = run_main(capsys, "campbell", "--speeds", "1,2", "--plot", str(path))
    assert code == 0 and out.rstrip().endswith(f"wrote {path}")
    assert path.read_bytes()[: len(magic)] == magic and [p.name for p in tmp_path.iterdir()] == [path.name]


def test_a_figure_that_cannot_be_written_after_the_work_keeps_the_numbers(capsys, tmp_path, monkeypatch):
    import errno

    import rotorrub.plots.campbell as plots

    def full(*args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(plots, "save_campbell", full)
    code, out, err = run_main(capsys, "campbell", "--speeds", "6.9", "--json", "--plot", str(tmp_path / "c.png"))
    assert code == 1 and "No space left on device" in err and "printed above" in err and "Traceback" not in err
    assert json.loads(out)["stiffened"]["backward"][0] == pytest.approx(1.1077, abs=1e-4)
