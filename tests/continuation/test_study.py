"""Continuation studies: study file → branch store → figure, resume, and bad [continuation] keys (exit 2, key named)."""

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from matplotlib.figure import Figure

from rotorrub.continuation import continue_branch
from rotorrub.continuation.study import (
    BranchStoreError,
    branch_from_dataset,
    is_branch_store,
    load_continuation_study,
    open_branches,
    run_continuation_study,
)
from rotorrub.model.parameters import ParameterError, RotorParameters

STUDY = """
[study]
name = "tiny-branches"
[parameters]
e = 0.353
[grid]
mu = [0.0, 0.1]
[settings]
periods = 50
keep = 10
[[continuation]]
name = "synchronous"
from = "synchronous"
start = 0.5
to = 2.0
max_points = 300
[[continuation]]
name = "orbit-at-rest"
from = "orbit"
start = 3.0
to = 2.0
max_points = 20
"""

SWEEP = """
[study]
name = "tiny-sweep"
[parameters]
e = 0.353
[grid]
speed = { start = 0.5, stop = 2.0, step = 0.5 }
mu = [0.0, 0.1]
[settings]
periods = 40
keep = 8
samples_per_period = 8
[initial]
strategy = "rest"
[analysis]
motion = true
spectrum = false
"""


def rotorrub(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "rotorrub", *args], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    root = tmp_path_factory.mktemp("branches")
    (root / "branches.toml").write_text(STUDY)
    (root / "sweep.toml").write_text(SWEEP)
    proc = rotorrub("sweep", str(root / "branches.toml"), "--out", str(root / "b.zarr"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    return root, proc.stdout


def test_a_continuation_study_stores_one_group_per_branch(stored):
    root, stdout = stored
    assert is_branch_store(root / "b.zarr")
    bs = open_branches(root / "b.zarr")
    assert [lab["continuation"] for lab in bs.labels] == ["synchronous", "orbit-at-rest"] * 2
    assert [lab["mu"] for lab in bs.labels] == [0.0, 0.0, 0.1, 0.1]
    assert "4/4 branches stored" in stdout
    assert bs.attrs["study"] == STUDY and bs.attrs["rotorrub_version"]
    # each stored branch is the branch a direct call computes, to the last bit
    for mu in (0.0, 0.1):
        (b,) = bs.select(continuation="synchronous", mu=mu)
        direct = continue_branch(RotorParameters(speed=0.5, e=0.353, mu=mu), vary="speed", to=2.0, max_points=300)
        assert b.kind == direct.kind and b.status == direct.status and b.reason == direct.reason
        np.testing.assert_array_equal(b.values, direct.values)
        np.testing.assert_array_equal(b.r_max, direct.r_max)
        np.testing.assert_array_equal(b.stable, direct.stable)
        assert [p.motion for p in b.points] == [p.motion for p in direct.points]
        assert [p.exponents for p in b.points] == [p.exponents for p in direct.points]
        assert [(s.type, s.value, s.r_max) for s in b.special] == [(s.type, s.value, s.r_max) for s in direct.special]
        # the invariant of a contact point: it lies on the clearance circle
        contacts = b.special_of("contact")
        assert contacts and all(abs(s.r_max - 1.0) < 1e-8 for s in contacts)
        assert b.params.mu == mu and b.params.e == 0.353


def test_info_describes_a_branch_store(stored):
    import json

    root, _ = stored
    proc = rotorrub("info", str(root / "b.zarr"), "--json")
    assert proc.returncode == 0, proc.stderr[-2000:]
    info = json.loads(proc.stdout)
    assert info["kind"] == "branches" and info["branches_total"] == 4 and len(info["branches"]) == 4
    assert "speed" not in info["parameters"] and info["parameters"]["e"] == 0.353
    text = rotorrub("info", str(root / "b.zarr")).stdout
    assert "4/4 branches stored" in text and "failed" in text


def test_a_failed_start_is_stored_with_its_reason(stored):
    root, _ = stored
    bs = open_branches(root / "b.zarr")
    for b in bs.select(continuation="orbit-at-rest"):
        # Ω = 3, ê = 0.353 from rest: no contact, a synchronous whirl, so no orbit to continue
        assert b.status == "failed" and b.points == [] and "synchronous" in b.reason


def test_the_dataset_round_trip_keeps_every_point():
    b = continue_branch(RotorParameters(speed=0.5, e=0.494, mu=0.1), vary="speed", to=3.0, max_points=300)
    back = branch_from_dataset(b.to_dataset())
    for p, q in zip(b.points, back.points, strict=True):
        assert (p.value, p.state, p.r_min, p.r_max, p.stable, p.exponents, p.motion, p.whirl_speed) == \
               (q.value, q.state, q.r_min, q.r_max, q.stable, q.exponents, q.motion, q.whirl_speed)
        assert p.period == q.period and p.frequencies == q.frequencies


def test_resume_keeps_the_store_and_another_study_is_refused(stored, tmp_path):
    root, _ = stored
    again = rotorrub("sweep", str(root / "branches.toml"), "--out", str(root / "b.zarr"))
    assert again.returncode == 2 and "exists" in again.stderr and "Traceback" not in again.stderr
    resumed = rotorrub("sweep", str(root / "branches.toml"), "--out", str(root / "b.zarr"), "--resume")
    assert resumed.returncode == 0 and "4/4 branches stored" in resumed.stdout
    assert "b000" not in resumed.stdout  # nothing recomputed
    other = load_continuation_study(STUDY.replace("max_points = 20", "max_points = 21"))
    with pytest.raises(BranchStoreError, match="another study"):
        run_continuation_study(other, root / "b.zarr", resume=True)


def test_plot_overlays_the_branches_on_the_bifurcation_diagram(stored):
    root, _ = stored
    proc = rotorrub("sweep", str(root / "sweep.toml"), "--out", str(root / "s.zarr"), "--workers", "0", "-q")
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = root / "overlay.png"
    proc = rotorrub("plot", str(root / "s.zarr"), "--kind", "bifurcation", "--branches", str(root / "b.zarr"),
                    "--out", str(out))
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the figure itself: one panel per mu, each with its own branch (stable solid, unstable dashed), labelled points
    from rotorrub.plots.branch import overlay_panels
    from rotorrub.study.store import open_results

    fig = overlay_panels(open_results(root / "s.zarr"), open_branches(root / "b.zarr"))
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    styles = [{line.get_linestyle() for line in ax.get_lines()} for ax in fig.axes]
    assert "-" in styles[0] and "--" in styles[1]  # μ0 = 0: stable to the fold; μ0 = 0.1: unstable after contact
    texts = [t.get_text() for t in fig.axes[1].texts]
    table = next(t for t in texts if t.startswith("special points"))  # numbered on the plot, listed beside it
    assert "contact at" in table and "fold at" in table
    wrong = rotorrub("plot", str(root / "s.zarr"), "--kind", "waterfall", "--branches", str(root / "b.zarr"),
                     "--out", str(root / "w.png"))
    assert wrong.returncode == 2 and "branches" in wrong.stderr and "Traceback" not in wrong.stderr
    si = rotorrub("plot", str(root / "s.zarr"), "--kind", "bifurcation", "--branches", str(root / "b.zarr"),
                  "--units", "si", "--out", str(root / "si.png"))
    assert si.returncode == 2 and "branches: not with --units si" in si.stderr and "Traceback" not in si.stderr


def test_branches_of_other_parameters_are_not_drawn(stored):
    from rotorrub.plots.branch import overlay_panels
    from rotorrub.study.store import open_results

    root, _ = stored
    ds = open_results(root / "s.zarr")
    ds.attrs["parameters"] = {**ds.attrs["parameters"], "e": 0.494}
    with pytest.raises(ParameterError, match="branches"):
        overlay_panels(ds, open_branches(root / "b.zarr"))


BAD = [
    ("max_pointz = 3", "max_points = 300", "continuation[0].max_pointz"),
    ('from = "hopf"', 'from = "synchronous"', "continuation[0].from"),
    ('vary = "friction"\nfrom = "orbit"', 'from = "orbit"', "continuation[1].vary"),
    ("max_points = 1", "max_points = 20", "continuation[1].max_points"),
    ("to = -1.0", "to = 2.0", "continuation[0].to"),
    ("start = -1.0", "start = 0.5", "continuation[0].start"),
    ("x0 = [1, 2]", 'name = "synchronous"', "continuation[0].x0"),
    ("periods = 0", "periods = 50", "settings.periods"),
    ("mu = [0.0, -0.1]", "mu = [0.0, 0.1]", "grid.mu"),
    ("speed = [1.0, 2.0]", "mu = [0.0, 0.1]", "grid.speed"),
    ("[initial]\nstrategy = 'rest'\n[grid]", "[grid]", "initial"),
]


@pytest.mark.parametrize("new, old, key", BAD, ids=[b[2] for b in BAD])
def test_bad_continuation_keys_name_the_dotted_key(new, old, key):
    text = STUDY.replace(old, new, 1)
    assert text != STUDY
    with pytest.raises(ParameterError) as info:
        load_continuation_study(text)
    assert info.value.field == key, str(info.value)


def test_bad_keys_exit_2_on_the_command_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(STUDY.replace("max_points = 300", "max_pointz = 3"))
    proc = rotorrub("sweep", str(bad), "--out", str(tmp_path / "x.zarr"), timeout=120)
    assert proc.returncode == 2
    assert "continuation[0].max_pointz" in proc.stderr and "allowed" in proc.stderr
    assert "Traceback" not in proc.stderr and not (tmp_path / "x.zarr").exists()
    single = tmp_path / "single.toml"
    single.write_text(textwrap.dedent("""
        [parameters]
        e = 0.3
        [continuation]
        vary = "speed"
        to = 2.0
    """))
    proc = rotorrub("sweep", str(single), "--out", str(tmp_path / "y.zarr"), timeout=120)
    assert proc.returncode == 2 and "continuation.start" in proc.stderr


def test_the_shipped_study_parses():
    from rotorrub.paper.branches import branch_study_path

    study = load_continuation_study(branch_study_path())
    assert study.size == 8 and {c.start_kind for c in study.continuations} == {"synchronous", "orbit"}
    assert all(math.isclose(j.params.speed, j.continuation.start) for j in study.jobs)
