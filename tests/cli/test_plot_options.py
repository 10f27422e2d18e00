"""`rotorrub plot` options against a real store: --dpi, --select (exact stored values only), failed stores.

A 3 × 2 multi-start study (speed × beta, two starts) and a study whose every
run fails (a step budget of 10) are computed once, in this process.
"""

import pytest

from rotorrub.cli import main
from rotorrub.study.sweep import run_study

GRID = """
[study]
name = "{name}"
[grid]
speed = [4.0, 5.0, 6.0]
beta = [1.32, 2.0]
[settings]
periods = 30
keep = 8
samples_per_period = 16
max_steps = {max_steps}
[initial]
strategy = "multi-start"
starts = 2
"""


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("plot-options")
    out = {}
    for name, max_steps in (("ok", 1_000_000), ("failed", 10)):
        study = tmp / f"{name}.toml"
        study.write_text(GRID.format(name=name, max_steps=max_steps))
        out[name] = tmp / f"{name}.zarr"
        run_study(study, out[name], workers=0, progress=False)
    return out


def plot(capsys, store, *args, out=None):
    with pytest.raises(SystemExit) as exc:
        main(["plot", str(store), "--kind", "bifurcation", "--out", str(out), *args])
    cap = capsys.readouterr()
    return exc.value.code, cap.out, cap.err


@pytest.mark.parametrize(
    "args, words",
    [
        (["--select", "beta=nan"], "not a finite number; allowed: 1.32, 2"),
        (["--select", "beta=inf"], "not a finite number"),
        (["--select", "beta=77"], "beta=77 is not a stored value (no nearest value is substituted); allowed: 1.32, 2"),
        (["--select", "beta=1.3"], "not a stored value"),
        (["--select", "speed=3"], "'speed' is the x-axis"),
        (["--select", "speed=4"], "'speed' is the x-axis"),
        (["--x", "beta", "--select", "beta=2"], "'beta' is the x-axis"),
        (["--select", "start=5"], "start='5'; allowed: an integer from 0 to 1"),
        (["--select", "start=abc"], "an integer from 0 to 1"),
        (["--select", "start=-1"], "an integer from 0 to 1"),
        (["--select", "start=0.7"], "an integer from 0 to 1"),
        (["--select", "mu=0.1"], "got 'mu'; allowed: speed, beta, start"),
        (["--select", "beta"], "NAME=VALUE"),
        (["--select", "beta=2", "--select", "beta=2"], "given twice"),
        (["--select", "beta=2", "--dpi", "0"], "dpi: got '0'; allowed: an integer from 10 to 2000"),
        (["--select", "beta=2", "--dpi", "100000"], "from 10 to 2000"),
        (["--select", "beta=2", "--dpi", "7.5"], "from 10 to 2000"),
    ],
)
def test_bad_options_are_usage_errors(capsys, stores, tmp_path, args, words):
    code, out, err = plot(capsys, stores["ok"], *args, out=tmp_path / "f.png")
    assert code == 2, err
    assert words in err and "Traceback" not in err and out == ""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args", [["--select", "beta=2"], ["--select", "beta=2.0000000000001"],
                                  ["--select", "beta=1.32", "--select", "start=1"],
                                  ["--x", "beta", "--select", "speed=5", "--dpi", "10"]])
def test_stored_values_are_selected(capsys, stores, tmp_path, args):
    png = tmp_path / "f.png"
    code, out, err = plot(capsys, stores["ok"], *args, out=png)
    assert code == 0, err
    assert out.strip() == str(png) and png.read_bytes()[:4] == b"\x89PNG"


def test_the_selection_is_exact_not_nearest(stores):
    from rotorrub.cli._select import resolve_select
    from rotorrub.study.store import open_results

    ds = open_results(stores["ok"])
    assert resolve_select(ds, ("beta=2.0000000000001",), ["speed", "beta"], None) == {"beta": 2.0}
    assert resolve_select(ds, ("beta=1.32", "start=1"), ["speed", "beta"], None) == {"beta": 1.32, "start": 1}


def test_a_store_where_every_point_failed_is_an_error_not_an_empty_figure(capsys, stores, tmp_path):
    png = tmp_path / "f.png"
    code, out, err = plot(capsys, stores["failed"], "--select", "beta=2", out=png)
    assert code == 1
    assert "no successful run to draw for beta=2.0" in err and "rotorrub info" in err and "Traceback" not in err
    assert not png.exists()


def test_the_output_suffix_is_checked_first(capsys, stores, tmp_path):
    code, _, err = plot(capsys, stores["ok"], "--select", "beta=2", out=tmp_path / "figure")
    assert code == 2 and err.startswith("Error: out:") and ".png, .svg, .pdf" in err
