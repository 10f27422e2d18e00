"""Sweeps: planning of tasks, initial-state strategies, failures, and determinism across workers."""

import numpy as np
import pytest
import xarray as xr

from rotorrub.model.parameters import RotorParameters, SimulationSettings
from rotorrub.solver.simulate import run_point
from rotorrub.study.store import STATUS_FAILED, STATUS_OK, open_results
from rotorrub.study.spec import load_study
from rotorrub.study.sweep import (
    Segment,
    compute_segment,
    execute,
    label_attractors,
    multi_start_states,
    plan,
    resample_spectrum,
    run_study,
)

SHORT = """
[settings]
periods = 200
keep = 40
samples_per_period = 32
"""


def study_text(grid: str, initial: str = "", analysis: str = "", extra: str = "") -> str:
    return f"[parameters]\ne = 0.353\n[grid]\n{grid}\n{SHORT}\n[initial]\n{initial}\n[analysis]\n{analysis}\n{extra}"


# ---------------------------------------------------------------- planning


def _covered(segments, shape):
    count = np.zeros(shape, dtype=int)
    for s in segments:
        count[s.slab] += 1
    return count


def test_independent_segments_cover_the_grid_once_in_chunks():
    study = load_study(study_text("speed = { start = 1.0, stop = 2.0, num = 11 }\nmu = [0.0, 0.1]",
                                  extra="[execution]\nbatch = 4\n"))
    independent, chains = plan(study, np.zeros(study.shape, bool))
    assert chains == [] and study.line_dim == 0
    assert np.all(_covered(independent, study.shape) == 1)
    assert all(s.start % 4 == 0 and s.size <= 4 for s in independent)
    # a resumed plan leaves done points out and keeps chunk boundaries
    done = np.zeros(study.shape, bool)
    done[0:4, 0] = True
    done[5, 1] = True
    independent, _ = plan(study, done)
    assert np.all(_covered(independent, study.shape) == (~done).astype(int))


def test_chains_run_along_speed_in_the_asked_direction():
    down = load_study(study_text("speed = { start = 1.0, stop = 2.0, num = 10 }\nmu = [0.0, 0.1]",
                                 "strategy = 'continue-down'", extra="[execution]\nbatch = 4\n"))
    independent, chains = plan(down, np.zeros(down.shape, bool))
    assert independent == [] and len(chains) == 2
    for chain in chains:
        positions = [p for s in chain for p in s.positions()]
        assert positions == list(range(9, -1, -1))  # highest speed first
        assert chain[0].x0 == (0.0, 0.0, 0.0, 0.0)
    up = load_study(study_text("speed = [3.0, 2.0, 1.0]", "strategy = 'continue-up'"))
    _, chains = plan(up, np.zeros(up.shape, bool))
    assert [p for s in chains[0] for p in s.positions()] == [2, 1, 0]  # lowest speed first


def test_a_resumed_chain_continues_from_the_stored_final_state(tmp_path):
    study = load_study(study_text("speed = [6.0, 6.5, 7.0]", "strategy = 'continue-down'",
                                  "motion = false\nspectrum = false", "[execution]\nbatch = 1\n"))
    execute(study, tmp_path / "full.zarr", workers=0, progress=False)
    full = open_results(tmp_path / "full.zarr").load()
    # the chain's first point (speed 7.0) is done: the plan starts at 6.5 from its final state
    from rotorrub.study.store import ResultStore

    with ResultStore.open(tmp_path / "full.zarr", study, resume=True) as store:
        done = np.array([False, False, True])
        _, chains = plan(study, done, store)
    assert [s.start for s in chains[0]] == [1, 0]
    np.testing.assert_array_equal(chains[0][0].x0, full.final_state.sel(speed=7.0).values)
    np.testing.assert_array_equal(full.initial_state.sel(speed=6.5).values, full.final_state.sel(speed=7.0).values)


# ---------------------------------------------------------------- pieces


def test_resample_spectrum_keeps_peaks_and_interpolates_between_coarse_bins():
    native = np.linspace(-5.0, 5.0, 101)  # bins 0.1 wide
    amp = np.full(native.size, 0.01)
    amp[75] = 2.0  # a line at +2.5
    grid = np.arange(-120, 121) * 0.05  # a finer axis (-6 … 6), wider than the native range
    out = resample_spectrum(native, amp, grid)
    assert out.dtype == np.float32
    assert out[np.argmin(abs(grid - 2.5))] == pytest.approx(2.0)
    # between two native bins: linear interpolation
    k = np.argmin(abs(grid - 2.55))
    assert out[k] == pytest.approx(0.5 * (2.0 + 0.01), rel=1e-6)
    # beyond the native range: unknown
    assert np.isnan(out[0]) and np.isnan(out[-1])
    # a coarser axis keeps the maximum of the native bins in each cell
    coarse = np.arange(-4, 5) * 1.0
    out = resample_spectrum(native, amp, coarse)
    assert out[np.argmin(abs(coarse - 3.0))] == pytest.approx(2.0)  # 2.5 lies in [2.5, 3.5)


def test_multi_start_states_are_seeded_by_study_seed_and_point():
    study = load_study(study_text("speed = [5.0, 6.0]", "strategy = 'multi-start'\nstarts = 6\nradius = 1.5\nvelocity = 0.5"))
    a = multi_start_states(study, 1)
    np.testing.assert_array_equal(a, multi_start_states(study, 1))
    assert not np.array_equal(a[1:], multi_start_states(study, 0)[1:])
    np.testing.assert_array_equal(a[0], [0.0, 0.0, 0.0, 0.0])  # include_rest
    assert np.all(np.hypot(a[:, 0], a[:, 1]) <= 1.5) and np.all(np.hypot(a[:, 2], a[:, 3]) <= 0.5)
    other = load_study(study_text("speed = [5.0, 6.0]", "strategy = 'multi-start'\nstarts = 6\nradius = 1.5\nvelocity = 0.5",
                                  extra="[study]\nseed = 7\n"))
    assert not np.array_equal(a[1:], multi_start_states(other, 1)[1:])


def test_label_attractors_groups_equal_motions():
    starts = [
        {"status": STATUS_OK, "motion": 1, "r_max": 0.40, "r_min": 0.39},
        {"status": STATUS_OK, "motion": 4, "r_max": 6.60, "r_min": 5.80},
        {"status": STATUS_FAILED, "motion": 0, "r_max": np.nan, "r_min": np.nan},
        {"status": STATUS_OK, "motion": 1, "r_max": 0.4001, "r_min": 0.3901},
        {"status": STATUS_OK, "motion": 4, "r_max": 6.601, "r_min": 5.80},
    ]
    labels, n = label_attractors(starts, 0.01)
    assert labels.tolist() == [0, 1, -1, 0, 1] and n == 2


def test_a_point_equals_a_direct_run():
    study = load_study(study_text("speed = [3.0, 6.9]", analysis="motion = false\nspectrum = false"))
    res = compute_segment(study, Segment((0,), 0, 0, 2))
    direct = run_point(RotorParameters(speed=6.9, e=0.353), SimulationSettings(periods=200, keep=40, samples_per_period=32))
    np.testing.assert_array_equal(res.data["poincare"][1], direct.poincare)
    assert res.data["r_max"][1] == direct.r_max and res.data["steps"][1] == direct.steps


# ---------------------------------------------------------------- strategies


@pytest.fixture(scope="module")
def strategies(tmp_path_factory):
    """The same speeds from rest, continued up, continued down (e = 0.353, mu = 0.1, MODEL.md §5)."""
    root = tmp_path_factory.mktemp("strategies")
    out = {}
    for strategy in ("rest", "continue-up", "continue-down"):
        text = study_text("speed = [4.5, 5.0, 5.5, 6.5, 7.0]\nmu = [0.1]", f"strategy = '{strategy}'", "spectrum = false")
        out[strategy] = run_study(load_study(text), root / f"{strategy}.zarr", workers=0, progress=False).load()
    return out


def test_backward_whirl_persists_down_a_continue_down_sweep(strategies):
    rest, up, down = strategies["rest"], strategies["continue-up"], strategies["continue-down"]
    full_rub = lambda ds: (ds.r_min > 1.0).squeeze("mu").values  # noqa: E731
    # from rest: no contact at the low speeds, backward whirl at the high ones
    assert full_rub(rest).tolist() == [False, False, False, True, True]
    # run down from 7.0: the backward whirl is followed all the way to 4.5
    assert full_rub(down).all()
    assert (down.motion == 4).all()  # full_rub_backward
    # run up from 4.5: the no-contact branch is followed past the speeds where rest finds whirl
    assert not full_rub(up).any()
    assert (up.motion.squeeze("mu").values == 1).all()  # no_contact
    # and each continued point started where its neighbour ended
    np.testing.assert_array_equal(down.initial_state.isel(speed=slice(0, -1)).values,
                                  down.final_state.isel(speed=slice(1, None)).values)
    np.testing.assert_array_equal(up.initial_state.isel(speed=slice(1, None)).values,
                                  up.final_state.isel(speed=slice(0, -1)).values)
    assert rest.attrs["strategy"] == "rest" and down.attrs["initial"]["along"] == "speed"


def test_the_first_point_of_a_chain_is_the_rest_run(strategies):
    rest, down = strategies["rest"], strategies["continue-down"]
    xr.testing.assert_identical(rest.poincare.sel(speed=7.0), down.poincare.sel(speed=7.0))


# ---------------------------------------------------------------- failures and multi-start


def test_a_failing_point_is_recorded_and_the_study_goes_on(tmp_path):
    # speed_rate < 0 makes the spin stop before the end of the run at the lowest speed only
    text = study_text("speed = [0.5, 3.0, 4.0]", "strategy = 'continue-up'", "spectrum = false",
                      "[execution]\nbatch = 2\n").replace("e = 0.353", "e = 0.353\nspeed_rate = -0.0005")
    stats = execute(text, tmp_path / "f.zarr", workers=0, progress=False)
    ds = open_results(tmp_path / "f.zarr").load()
    assert stats.failed == 1 and bool(ds.done.all())
    assert ds.status.values.tolist() == [STATUS_FAILED, STATUS_OK, STATUS_OK]
    assert "speed_rate" in str(ds.reason.values[0]) and ds.reason.values[1] == ""
    assert np.isnan(ds.r_max.values[0]) and np.isfinite(ds.r_max.values[1:]).all()
    # the chain went on from the initial state after the failure
    np.testing.assert_array_equal(ds.initial_state.values[1], [0.0, 0.0, 0.0, 0.0])


def test_an_integration_failure_keeps_its_reason(tmp_path):
    text = study_text("speed = [3.0]", analysis="motion = false\nspectrum = false").replace("periods = 200", "periods = 200\nmax_steps = 10")
    ds = run_study(text, tmp_path / "m.zarr", workers=0, progress=False).load()
    assert ds.status.values.tolist() == [STATUS_FAILED]
    assert "max_steps" in str(ds.reason.values[0])


def test_multi_start_keeps_every_start_and_labels_attractors(tmp_path):
    text = study_text("speed = [5.0, 6.5]", "strategy = 'multi-start'\nstarts = 4\nradius = 4.0\nvelocity = 4.0",
                      "spectrum = false\npeaks = 2")
    ds = run_study(text, tmp_path / "ms.zarr", workers=0, progress=False).load()
    assert ds.poincare.dims == ("speed", "start", "section", "state")
    assert ds.sizes["start"] == 4 and ds.n_attractors.dims == ("speed",)
    assert (ds.n_attractors >= 1).all() and (ds.attractor >= 0).all()
    assert ds.attractor.max("start").values.tolist() == (ds.n_attractors - 1).values.tolist()
    # start 0 is the run from rest
    direct = run_point(RotorParameters(speed=6.5, e=0.353), SimulationSettings(periods=200, keep=40, samples_per_period=32))
    np.testing.assert_array_equal(ds.poincare.sel(speed=6.5, start=0).values, direct.poincare)


# ---------------------------------------------------------------- determinism


def test_results_do_not_depend_on_the_number_of_workers(tmp_path):
    text = study_text("speed = { start = 5.5, stop = 7.0, num = 4 }\nmu = [0.0, 0.1]", "strategy = 'continue-down'",
                      "peaks = 2", "[execution]\nbatch = 2\n")
    inline = run_study(text, tmp_path / "w0.zarr", workers=0, progress=False).load()
    two = run_study(text, tmp_path / "w2.zarr", workers=2, progress=False).load()
    xr.testing.assert_identical(inline, two)


# ---------------------------------------------------------------- progress


def test_progress_draws_on_a_terminal_only_and_counts_failures():
    import io

    from rotorrub.study.progress import Progress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    pipe = io.StringIO()
    with Progress(10, stream=pipe) as bar:
        bar.update(3, 1)
    assert pipe.getvalue() == "" and bar.done == 3 and bar.failed == 1
    quiet = Terminal()
    with Progress(10, enabled=False, stream=quiet) as bar:
        bar.update(3)
    assert quiet.getvalue() == ""
    term = Terminal()
    with Progress(10, initial=2, stream=term, desc="demo") as bar:
        bar.update(3, 1)
    text = term.getvalue()
    assert "demo" in text and "5/10 points" in text and "failed=1" in text
