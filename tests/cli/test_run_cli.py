"""`rotorrub run` as a user calls it: a real subprocess, its exit code and output."""

import json
import subprocess
import sys

import pytest


def rotorrub(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


def test_run_json_has_the_documented_keys(tmp_path):
    png = tmp_path / "point.png"
    out = rotorrub("run", "--speed", "6.9", "--e", "0.353", "--mu", "0.1", "--json", "--plot", str(png))
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    for key in ("params", "speed", "r_max", "r_min", "contact_fraction", "poincare", "status", "stats",
                "motion", "periodicity", "peaks", "lyapunov"):
        assert key in report, key
    for key in ("m", "Jp", "beta", "e", "mu", "zeta", "g", "R", "friction", "v_min", "speed"):
        assert key in report["params"], key
    assert report["status"] == "ok"
    assert len(report["poincare"]) == 200 and len(report["poincare"][0]) == 4
    assert set(report["stats"]) >= {"steps", "rejected", "elapsed_s"}
    assert report["r_min"] > 1.0
    assert report["lyapunov"] is None
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_run_summary_is_human_readable():
    out = rotorrub("run", "--speed", "3.0", "--e", "0.494", "--keep", "50")
    assert out.returncode == 0, out.stderr
    assert "status        ok" in out.stdout and "r_max 0.6149" in out.stdout


@pytest.mark.parametrize(
    "args, field",
    [
        (["--speed", "abc"], "speed"),
        (["--speed", "nan"], "speed"),
        (["--speed", "0"], "speed"),
        (["--speed", "-2"], "speed"),
        (["--speed", "3", "--keep", "300", "--periods", "200"], "keep"),
        (["--speed", "3", "--rtol", "-1e-8"], "rtol"),
        (["--speed", "3", "--atol", "-1"], "atol"),
        (["--speed", "3", "--friction", "viscous"], "friction"),
        (["--speed", "3", "--x0", "1,2"], "x0"),
        (["--speed", "3", "--x0", "1,2,x,4"], "x0"),
        (["--e", "0.3"], "speed"),
    ],
)
def test_bad_input_exit_code_2_names_the_field(args, field):
    out = rotorrub("run", *args)
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert field in out.stderr and "allowed" in out.stderr
    assert "Traceback" not in out.stderr and out.stdout == ""


@pytest.mark.parametrize(
    "args, field, words",
    [
        (["--periods", "2", "--keep", "1", "--samples-per-period", "1"], "keep", "keep × samples_per_period >= 4"),
        (["--samples-per-period", "10000000"], "samples_per_period", "<= 1e+06"),
        (["--max-steps", "1e20"], "max_steps", "<= 1e+12"),
        (["--periods", "1" + "0" * 400], "periods", "<= 1e+08"),
        (["--periods", "1.5"], "periods", "not an integer"),
        (["--periods", "inf"], "periods", "allowed"),
        (["--x0", "1e307,0,0,0"], "x0", "magnitude <= 1e+06"),
        (["--periods", "10000000", "--keep", "10000000", "--samples-per-period", "4096"], "samples_per_period", "GiB"),
    ],
)
def test_settings_out_of_range_are_refused_before_any_work(args, field, words):
    out = rotorrub("run", "--speed", "3", *args)
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert out.stderr.startswith(f"Error: {field}:") and words in out.stderr
    assert "Traceback" not in out.stderr and out.stdout == ""


def test_integral_floats_are_integers():
    a = rotorrub("run", "--speed", "3", "--periods", "1e2", "--keep", "2e1", "--json")
    b = rotorrub("run", "--speed", "3", "--periods", "100", "--keep", "20", "--json")
    assert a.returncode == 0 and b.returncode == 0, a.stderr
    ja, jb = json.loads(a.stdout), json.loads(b.stdout)
    assert ja["settings"]["periods"] == 100 and ja["settings"]["keep"] == 20
    assert ja["poincare"] == jb["poincare"]  # the same run, to the last bit


def test_a_short_run_keeps_at_most_its_periods():
    out = rotorrub("run", "--speed", "6.9", "--periods", "10", "--json")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["settings"]["keep"] == 10 and len(report["poincare"]) == 10


def test_a_failed_integration_exits_1_and_still_prints_its_report():
    out = rotorrub("run", "--speed", "3", "--periods", "20", "--max-steps", "100", "--json")
    assert out.returncode == 1, out.stderr
    report = json.loads(out.stdout)
    assert report["status"].startswith("failed: step budget exceeded") and report["poincare"] == []
    summary = rotorrub("run", "--speed", "3", "--periods", "20", "--max-steps", "100")
    assert summary.returncode == 1 and "status        failed: step budget exceeded" in summary.stdout
    assert "Traceback" not in summary.stderr


def test_run_reports_loading_the_kernels_apart_from_the_integration():
    done = rotorrub("run", "--speed", "3", "--periods", "40", "--keep", "10", "--json", timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads(done.stdout)
    kernels = report["kernels"]
    assert list(kernels["families"]) == ["trajectory"]  # no Lyapunov kernels without --lyapunov
    # a new process loads (or compiles) the integrator: far more than 40 periods of integration take
    assert kernels["load_s"] > report["stats"]["elapsed_s"]
    assert kernels["families"]["trajectory"]["from_cache"] == (kernels["families"]["trajectory"]["compiled"] == [])


def test_run_summary_has_the_kernels_on_their_own_line():
    out = rotorrub("run", "--speed", "3.0", "--periods", "40", "--keep", "10", timeout=900)
    assert out.returncode == 0, out.stderr
    lines = {line.split()[0]: line for line in out.stdout.splitlines() if line.strip()}
    assert lines["integration"].endswith(" ms") and "kernels" in lines
    assert lines["kernels"].split()[1] == "trajectory"
    assert ("loaded from the cache in" in lines["kernels"]) or ("compiled in" in lines["kernels"])


def test_a_decaying_free_vibration_is_reported_unsettled_not_period_7():
    """Ω = 5, ê = 0.353, μ = 0 from rest once printed `no_contact, period-7`: the window still drifts."""
    out = rotorrub("run", "--speed", "5.0", "--e", "0.353", "--mu", "0")
    assert out.returncode == 0, out.stderr
    assert "no_contact, unsettled (still drifting" in out.stdout and "period-7" not in out.stdout
    out = rotorrub("run", "--speed", "5.0", "--e", "0.353", "--mu", "0", "--settle", "extend", "--json")
    report = json.loads(out.stdout)
    assert report["periodicity"] == "period-1" and report["periods_run"] > 1000
    assert report["settings"]["settle"] == "extend" and report["settings"]["periods"] == report["periods_run"]
    bad = rotorrub("run", "--speed", "5.0", "--max-periods", "3000")
    assert bad.returncode == 2 and "max_periods" in bad.stderr and "Traceback" not in bad.stderr
