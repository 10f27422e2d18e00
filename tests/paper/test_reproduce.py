"""`rotorrub reproduce --quick` end to end: figures on disk, claims.json, report.html in a real browser."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rotorrub.paper.claims import verdict_counts, verdict_text
from rotorrub.vocabulary import Verdict

ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts"

# Every figure of MODEL.md §5 (and the schematic), by the file stem the report uses.
FIGURES = ["fig1", "fig2", "fig3a", "fig3b", "fig4a", "fig4b",
           "fig5_bifurcation", "fig5_lyapunov", "fig5_waterfall",
           "fig8_bifurcation", "fig8_lyapunov", "fig8_waterfall",
           "fig6a", "fig6c", "fig9a", "fig9c", "fig7", "fig5_branches", "fig8_branches"]

# Every quantitative statement of MODEL.md §4–5 the reproduction must check.
CLAIMS = ["campbell-linear-6.9", "campbell-stiffened-6.9", "campbell-stiffened-4", "no-contact-3.0", "contact-3.8",
          "fft-6.9", "fft-4.0", "fig6-6.9", "bouncing-3.39-0.353", "bouncing-3.39-0.494", "bw-onset-0.353",
          "bw-onset-0.494", "no-positive-lyapunov", "bw-region-grows", "no-bw-without-friction",
          # issue 10: answered by continuation (paper/claims_branches.py)
          "branch-sync-full-rub", "branch-bw-0.353", "branch-bw-0.494", "branch-no-bw-without-friction"]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    proc = subprocess.run([sys.executable, "-m", "rotorrub", "reproduce", "--out", str(out), "--quick", "--quiet"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out


def test_every_figure_is_a_valid_image(quick_run):
    import matplotlib.image as mpimg

    for stem in FIGURES:
        png = quick_run / f"{stem}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", stem
        pixels = mpimg.imread(png)
        assert pixels.shape[0] > 200 and pixels.shape[1] > 200, stem
        assert pixels.std() > 0.01, f"{stem} is blank"
        assert not (quick_run / f"{stem}.svg").exists(), stem  # --quick: PNG only (the full run adds SVGs)


def test_claims_json_covers_every_claim(quick_run):
    data = json.loads((quick_run / "claims.json").read_text())
    assert data["quick"] is True
    rows = {c["id"]: c for c in data["claims"]}
    assert sorted(rows) == sorted(CLAIMS)
    for c in rows.values():
        assert c["statement"] and c["paper"] and c["ours"]
        # a verdict of the vocabulary, its reason apart: given where the claim does not simply agree
        verdict = Verdict(c["verdict"])
        assert isinstance(c["reason"], str), c
        assert bool(c["reason"]) or verdict in (Verdict.AGREES, Verdict.AGREES_FFT), c
        assert not c["reason"].startswith(("differs", "agrees")) or verdict is Verdict.AGREES_IN_PART, c
        assert verdict_text(c).startswith(verdict.value)
    # the closed forms do not depend on the grids
    for cid in ("campbell-linear-6.9", "campbell-stiffened-6.9", "campbell-stiffened-4"):
        assert rows[cid]["verdict"] == "agrees", rows[cid]
    counts = verdict_counts(data["claims"])
    assert sum(counts.values()) == len(CLAIMS) and set(counts) <= {v.value for v in Verdict}
    # a claim resting on an unstated choice says so
    assert "initial state" in rows["bw-onset-0.494"]["depends_on"]


def test_shipped_studies_are_runnable_study_files(quick_run):
    from rotorrub.paper.reproduce import PAPER_STUDIES, study_path
    from rotorrub.study.spec import load_study

    for name, _ in PAPER_STUDIES:
        study = load_study(study_path(name))
        assert study.size > 0
        assert (quick_run / "data" / f"{name}-quick.zarr").is_dir()


def _chromium():
    return shutil.which("chromium") or shutil.which("chromium-browser")


def test_report_opens_in_headless_chromium(quick_run):
    exe = _chromium()
    if exe is None:
        if os.environ.get("CI"):
            pytest.fail("Debian's chromium is required in CI (.ci/run installs it)")
        pytest.skip("chromium not installed")
    sync_playwright = pytest.importorskip("playwright.sync_api").sync_playwright
    report = quick_run / "report.html"
    assert report.stat().st_size > 100_000
    ARTIFACTS.mkdir(exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=[
            "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
            "--disable-sync", "--no-first-run", "--disable-quic"])
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        console_errors, page_errors, requests = [], [], []
        page.on("console", lambda m: console_errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: page_errors.append(str(e)))
        page.on("request", lambda r: requests.append(r.url))
        page.goto(report.as_uri(), wait_until="load", timeout=120_000)
        page.wait_for_function("document.getElementById('render-status').hasAttribute('data-errors')", timeout=60_000)
        status = page.eval_on_selector("#render-status", "s => Object.assign({}, s.dataset)")
        page.set_viewport_size({"width": 1400, "height": 900})
        layout = page.evaluate("""() => ({
            width: [document.documentElement.scrollWidth, document.documentElement.clientWidth],
            verdicts: Array.from(document.querySelectorAll('table.claims td.verdict'))
                .map(td => [td.className.split(' ')[0], getComputedStyle(td).backgroundColor]),
            legend: Object.fromEntries(Array.from(document.querySelectorAll('.legend span')).slice(0, 3)
                .map(s => [s.className, getComputedStyle(s).backgroundColor])),
            listed: Array.from(document.querySelectorAll('ul.conclusions li')).map(l => l.dataset.claim)})""")
        page.screenshot(path=str(ARTIFACTS / "report.png"), full_page=False)
        page.screenshot(path=str(ARTIFACTS / "report-full.png"), full_page=True)
        browser.close()
    assert console_errors == [] and page_errors == [], (console_errors, page_errors)
    assert json.loads(status["errors"]) == []
    assert int(status["images"]) >= len(FIGURES)
    assert status["imagesOk"] == status["images"]
    assert int(status["graphs"]) >= 5 and status["graphsOk"] == status["graphs"]
    # conclusions list every claim; verdict cells in the legend's three colours; no horizontal overflow at 1400 px
    claims = json.loads((quick_run / "claims.json").read_text())["claims"]
    assert layout["listed"] == [c["id"] for c in claims]
    assert len(set(layout["legend"].values())) == 3
    assert all(colour == layout["legend"][cls] for cls, colour in layout["verdicts"])
    assert {cls for cls, _ in layout["verdicts"]} >= {"v-agrees", "v-differs"}
    assert layout["width"][0] <= layout["width"][1] <= 1400
    # self-contained: nothing fetched beyond the file itself
    assert all(u.startswith(("file:", "data:", "about:")) for u in requests), requests


def test_quick_paper_studies_parse_with_the_study_files_toml_reader():
    from rotorrub.paper import reproduce
    from rotorrub.study import spec

    assert reproduce.paper_study.__module__ == "rotorrub.paper.reproduce"
    for name, _ in reproduce.PAPER_STUDIES:
        study = reproduce.paper_study(name, quick=True)
        assert study.name == f"{name}-quick" and study.settings.periods == 300
    assert "import tomllib" not in Path(reproduce.__file__).read_text()  # one reader: spec's (tomli before 3.11)
    assert spec.tomllib.loads("a = 1") == {"a": 1}


def test_branch_claims_and_store(quick_run):
    """Issue 10: the continued branches are stored, drawn, and their claims compare branch, paper and sweeps."""
    from rotorrub.continuation.study import open_branches

    rows = {c["id"]: c for c in json.loads((quick_run / "claims.json").read_text())["claims"]}
    bs = open_branches(quick_run / "data" / "branches.zarr")
    assert len(bs.branches) == 8
    for e in (0.353, 0.494):
        row = rows[f"branch-bw-{e}"]
        data = row["data"]
        # the stable backward whirl ends just above where it grazes, and the continued-down sweep leaves
        # backward whirl within one of its speed steps of that end (the consistency check)
        assert data["grazing"] and data["grazing"][0] <= data["lower_end"] <= data["grazing"][0] + 0.05
        down = data["sweeps"]["continued down"]
        assert abs(down["speeds_min"] - data["lower_end"]) <= down["step"] + 1e-9
        assert all(not s["outside_stable"] for s in data["sweeps"].values())
        # the paper's onset is far above the end of the stable branch: an honest "differs" with the reason
        assert row["verdict"] == "differs" and "exists and is stable" in row["reason"]
    sync = rows["branch-sync-full-rub"]["data"]
    assert sync["e=0.353,mu=0.1"]["stable"] == [] and sync["e=0.494,mu=0.1"]["stable"] == []
    assert rows["branch-no-bw-without-friction"]["verdict"] == "agrees"


def test_no_stored_point_is_called_periodic_or_quasi_periodic_while_drifting(quick_run):
    """Without contact the model is linear: its steady state is the period-1 unbalance response.

    So a no-contact point is period-1 or, if its free vibration has not decayed yet, unsettled;
    and no point of any store labelled period-N (N > 1) or quasi-periodic has a drifting window.
    """
    import numpy as np
    import xarray as xr

    from rotorrub.analysis.motion import drift_details, periodicity_tolerance
    from rotorrub.vocabulary import Motion

    stores = [p for p in sorted((quick_run / "data").glob("*.zarr")) if p.name != "branches.zarr"]
    assert stores
    for path in stores:
        ds = xr.open_zarr(path, consolidated=False)
        assert ds.attrs["settings"]["settle"] == "extend"
        per = np.asarray(ds["periodicity"].values, dtype=object).ravel()
        motion = Motion.decode(ds["motion"].values).ravel()
        pts = np.asarray(ds["poincare"].values).reshape(per.size, ds.sizes["section"], 4)
        tol = periodicity_tolerance(ds.attrs["settings"]["rtol"])
        for m, p, window in zip(motion, per, pts):
            if m == "no_contact":
                assert p in ("period-1", "unsettled"), (path.name, m, p)
            if p == "quasi-periodic" or (p.startswith("period-") and p != "period-1"):
                assert not drift_details(window, tol)["unsettled"], (path.name, m, p)


@pytest.mark.parametrize("quick", [False, True])
def test_the_studies_that_reuse_points_take_them_all_from_a_study_started_before(quick):
    """Fig. 4a's μ = 0, 0.1 rows are Fig. 5's runs (4b's are Fig. 8's), in the full and the quick grids.

    The donor must be started first (its thread is waited on), and every one of
    those rows must be a point the donor has (rotorrub.study.reuse's match).
    """
    from rotorrub.paper import reproduce
    from rotorrub.study.reuse import reuse_refusal

    assert sorted(reproduce.STUDY_ORDER) == sorted(name for name, _ in reproduce.PAPER_STUDIES)
    for name, donor_name in reproduce.REUSE.items():
        assert reproduce.STUDY_ORDER.index(donor_name) < reproduce.STUDY_ORDER.index(name)
        study, donor = reproduce.paper_study(name, quick), reproduce.paper_study(donor_name, quick)
        assert reuse_refusal(study, donor) is None
        have = {tuple(sorted(donor.point_parameters(i).to_dict().items())) for i in np.ndindex(*donor.shape)}
        shared = [i for i in np.ndindex(*study.shape)
                  if tuple(sorted(study.point_parameters(i).to_dict().items())) in have]
        assert len(shared) == donor.size  # all of the donor's points: the mu = 0 and 0.1 rows
