"""Sweeps: planning of tasks, initial-state strategies, failures, and determinism across workers."""

import time

import numpy as np
import pytest
import xarray as xr

from rotorrub.model.parameters import RotorParameters, SimulationSettings
from rotorrub.solver.simulate import run_point
from rotorrub.study.plan import Segment, pending_runs, plan
from rotorrub.study.segment import compute_segment, label_attractors, multi_start_states, resample_spectrum
from rotorrub.study.execute import execute, run_study
from rotorrub.study.spec import load_study
from rotorrub.study.store import open_results
from rotorrub.vocabulary import Motion, PointStatus

STATUS_OK, STATUS_FAILED = PointStatus.OK, PointStatus.FAILED
SPEEDS_11 = {"start": 1.0, "stop": 2.0, "num": 11}
SHORTER = {"periods": 200, "keep": 40, "samples_per_period": 32}


# ---------------------------------------------------------------- planning


def _covered(segments, shape):
    count = np.zeros(shape, dtype=int)
    for s in segments:
        count[s.slab] += 1
    return count


def _reference_runs(done_line, batch):
    """Maximal runs of pending points inside each chunk, by a plain loop (the oracle of pending_runs)."""
    out = []
    for a in range(0, done_line.size, batch):
        i = a
        while i < min(a + batch, done_line.size):
            if done_line[i]:
                i += 1
                continue
            j = i
            while j < min(a + batch, done_line.size) and not done_line[j]:
                j += 1
            out.append((i, j))
            i = j
    return out


@pytest.mark.parametrize("seed", range(20))
def test_pending_runs_are_the_maximal_runs_inside_each_chunk(seed):
    rng = np.random.default_rng(seed)
    n, batch = int(rng.integers(1, 60)), int(rng.integers(1, 9))
    done = rng.random(n) < rng.random()
    starts, stops = pending_runs(done, batch)
    assert list(zip(starts.tolist(), stops.tolist())) == _reference_runs(done, batch)


def test_independent_segments_cover_the_grid_once_in_chunks(study_toml):
    study = load_study(study_toml(grid={"speed": SPEEDS_11, "mu": [0.0, 0.1]}, execution={"batch": 4}))
    work = plan(study, np.zeros(study.shape, bool))
    independent = list(work.independent)
    assert work.chains == [] and study.line_dim == 0 and work.independent_points == study.size
    assert np.all(_covered(independent, study.shape) == 1)
    assert all(s.start % 4 == 0 and s.size <= 4 for s in independent)
    # a resumed plan leaves done points out and keeps chunk boundaries
    done = np.zeros(study.shape, bool)
    done[0:4, 0] = True
    done[5, 1] = True
    work = plan(study, done)
    assert np.all(_covered(work.independent, study.shape) == (~done).astype(int))
    assert work.independent_points == int((~done).sum())
    assert not plan(study, np.ones(study.shape, bool)).pending


def test_a_grid_of_ten_million_points_is_planned_lazily(study_toml):
    study = load_study(study_toml(grid={"speed": {"start": 1.0, "stop": 8.0, "num": 10_000},
                                        "mu": {"start": 0.0, "stop": 0.3, "num": 1_000}},
                                  execution={"batch": 16}))
    assert study.size == 10_000_000
    done = np.zeros(study.shape, bool)
    t0 = time.perf_counter()
    work = plan(study, done)
    first = [next(work.independent) for _ in range(3)]
    elapsed = time.perf_counter() - t0
    assert elapsed < 5.0, elapsed  # no segment list of the whole grid is built
    assert work.independent_points == 10_000_000
    assert [(s.line, s.start, s.stop) for s in first] == [((0, 0), 0, 16), ((0, 0), 16, 32), ((0, 0), 32, 48)]


def test_chains_run_along_speed_in_the_asked_direction(study_toml):
    down = load_study(study_toml(grid={"speed": {"start": 1.0, "stop": 2.0, "num": 10}, "mu": [0.0, 0.1]},
                                 initial={"strategy": "continue-down"}, execution={"batch": 4}))
    work = plan(down, np.zeros(down.shape, bool))
    assert list(work.independent) == [] and len(work.chains) == 2
    for chain in work.chains:
        chain = list(chain)
        positions = [p for s in chain for p in s.positions()]
        assert positions == list(range(9, -1, -1))  # highest speed first
        assert chain[0].x0 == (0.0, 0.0, 0.0, 0.0) and all(s.x0 is None for s in chain[1:])
        assert [(s.start, s.stop) for s in chain] == [(8, 10), (4, 8), (0, 4)]  # one chunk each
    up = load_study(study_toml(grid={"speed": [3.0, 2.0, 1.0]}, initial={"strategy": "continue-up"}))
    chains = plan(up, np.zeros(up.shape, bool)).chains
    assert [p for s in chains[0] for p in s.positions()] == [2, 1, 0]  # lowest speed first


def test_a_resumed_chain_continues_from_the_stored_final_state(tmp_path, study_toml):
    study = load_study(study_toml(grid={"speed": [6.0, 6.5, 7.0]}, initial={"strategy": "continue-down"},
                                  analysis={"motion": False, "spectrum": False}, execution={"batch": 1}))
    execute(study, tmp_path / "full.zarr", workers=0, progress=False)
    full = open_results(tmp_path / "full.zarr").load()
    # the chain's first point (speed 7.0) is done: the plan starts at 6.5 from its final state
    from rotorrub.study.store import ResultStore

    with ResultStore.open(tmp_path / "full.zarr", study, resume=True) as store:
        done = np.array([False, False, True])
        chain = list(plan(study, done, store).chains[0])
    assert [s.start for s in chain] == [1, 0]
    np.testing.assert_array_equal(chain[0].x0, full.final_state.sel(speed=7.0).values)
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


MULTI = {"strategy": "multi-start", "starts": 6, "radius": 1.5, "velocity": 0.5}


def test_multi_start_states_are_seeded_by_study_seed_and_point(study_toml):
    study = load_study(study_toml(grid={"speed": [5.0, 6.0]}, initial=MULTI))
    a = multi_start_states(study, 1)
    np.testing.assert_array_equal(a, multi_start_states(study, 1))
    assert not np.array_equal(a[1:], multi_start_states(study, 0)[1:])
    np.testing.assert_array_equal(a[0], [0.0, 0.0, 0.0, 0.0])  # include_rest
    assert np.all(np.hypot(a[:, 0], a[:, 1]) <= 1.5) and np.all(np.hypot(a[:, 2], a[:, 3]) <= 0.5)
    other = load_study(study_toml(study={"seed": 7}, grid={"speed": [5.0, 6.0]}, initial=MULTI))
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


def test_a_point_equals_a_direct_run(study_toml):
    study = load_study(study_toml(grid={"speed": [3.0, 6.9]}, analysis={"motion": False, "spectrum": False}))
    res = compute_segment(study, Segment((0,), 0, 0, 2))
    direct = run_point(RotorParameters(speed=6.9, e=0.353), SimulationSettings(periods=200, keep=40, samples_per_period=32))
    np.testing.assert_array_equal(res.data["poincare"][1], direct.poincare)
    assert res.data["r_max"][1] == direct.r_max and res.data["steps"][1] == direct.steps


# ---------------------------------------------------------------- strategies


@pytest.fixture(scope="module")
def strategies(tmp_path_factory, study_toml):
    """The same speeds from rest, continued up, continued down (e = 0.353, mu = 0.1, MODEL.md §5)."""
    root = tmp_path_factory.mktemp("strategies")
    out = {}
    for strategy in ("rest", "continue-up", "continue-down"):
        text = study_toml(grid={"speed": [4.5, 5.0, 5.5, 6.5, 7.0], "mu": [0.1]}, initial={"strategy": strategy},
                          analysis={"spectrum": False})
        out[strategy] = run_study(load_study(text), root / f"{strategy}.zarr", workers=0, progress=False).load()
    return out


def test_backward_whirl_persists_down_a_continue_down_sweep(strategies):
    rest, up, down = strategies["rest"], strategies["continue-up"], strategies["continue-down"]
    full_rub = lambda ds: (ds.r_min > 1.0).squeeze("mu").values  # noqa: E731
    # from rest: no contact at the low speeds, backward whirl at the high ones
    assert full_rub(rest).tolist() == [False, False, False, True, True]
    # run down from 7.0: the backward whirl is followed all the way to 4.5
    assert full_rub(down).all()
    assert (down.motion == Motion.FULL_RUB_BACKWARD).all()
    # run up from 4.5: the no-contact branch is followed past the speeds where rest finds whirl
    assert not full_rub(up).any()
    assert (up.motion.squeeze("mu").values == Motion.NO_CONTACT).all()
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


def test_a_failing_point_is_recorded_and_the_study_goes_on(tmp_path, study_toml):
    # a step budget that the lowest speed's longer periods exhaust (about 4200 steps from rest; 3.0 and 4.0 need
    # about 2800): that point alone fails (a speed ramp, which made it fail before, is now refused at load)
    text = study_toml(parameters={"e": 0.353}, grid={"speed": [0.5, 3.0, 4.0]}, settings={"periods": 200, "keep": 40, "samples_per_period": 32, "max_steps": 3500},
                      initial={"strategy": "continue-up"}, analysis={"spectrum": False}, execution={"batch": 2})
    stats = execute(text, tmp_path / "f.zarr", workers=0, progress=False)
    ds = open_results(tmp_path / "f.zarr").load()
    assert stats.failed == 1 and bool(ds.done.all())
    assert ds.status.values.tolist() == [STATUS_FAILED, STATUS_OK, STATUS_OK]
    assert "max_steps" in str(ds.reason.values[0]) and ds.reason.values[1] == ""
    assert np.isnan(ds.r_max.values[0]) and np.isfinite(ds.r_max.values[1:]).all()
    # the chain went on from the initial state after the failure
    np.testing.assert_array_equal(ds.initial_state.values[1], [0.0, 0.0, 0.0, 0.0])


def test_an_integration_failure_keeps_its_reason(tmp_path, study_toml):
    text = study_toml(grid={"speed": [3.0]}, settings={**SHORTER, "max_steps": 10},
                      analysis={"motion": False, "spectrum": False})
    ds = run_study(text, tmp_path / "m.zarr", workers=0, progress=False).load()
    assert ds.status.values.tolist() == [STATUS_FAILED]
    assert "max_steps" in str(ds.reason.values[0])


def test_multi_start_keeps_every_start_and_labels_attractors(tmp_path, study_toml):
    text = study_toml(grid={"speed": [5.0, 6.5]},
                      initial={"strategy": "multi-start", "starts": 4, "radius": 4.0, "velocity": 4.0},
                      analysis={"spectrum": False, "peaks": 2})
    ds = run_study(text, tmp_path / "ms.zarr", workers=0, progress=False).load()
    assert ds.poincare.dims == ("speed", "start", "section", "state")
    assert ds.sizes["start"] == 4 and ds.n_attractors.dims == ("speed",)
    assert (ds.n_attractors >= 1).all() and (ds.attractor >= 0).all()
    assert ds.attractor.max("start").values.tolist() == (ds.n_attractors - 1).values.tolist()
    # start 0 is the run from rest
    direct = run_point(RotorParameters(speed=6.5, e=0.353), SimulationSettings(periods=200, keep=40, samples_per_period=32))
    np.testing.assert_array_equal(ds.poincare.sel(speed=6.5, start=0).values, direct.poincare)


# ---------------------------------------------------------------- determinism


def test_results_do_not_depend_on_the_number_of_workers(tmp_path, small_study):
    text = small_study
    inline = run_study(text, tmp_path / "w0.zarr", workers=0, progress=False).load()
    two = run_study(text, tmp_path / "w2.zarr", workers=2, progress=False).load()
    xr.testing.assert_identical(inline, two)


def test_studies_in_a_shared_workers_block_use_one_pool_and_give_the_same_bits(tmp_path, small_study, study_toml):
    """The reproduction's studies share worker processes: same results as separate sweeps, pool kept then closed."""
    from rotorrub.study import backends

    other = study_toml(study={"name": "other"}, grid={"speed": [4.0, 6.9]}, analysis={"lyapunov": True})
    alone = [run_study(t, tmp_path / f"alone{i}.zarr", workers=2, progress=False).load()
             for i, t in enumerate((small_study, other))]
    with backends.shared_workers():
        first = run_study(small_study, tmp_path / "s0.zarr", workers=2, progress=False).load()
        pool = backends._SHARED[2]
        pids = set(pool._processes)
        second = run_study(other, tmp_path / "s1.zarr", workers=2, progress=False).load()
        assert backends._SHARED[2] is pool and set(pool._processes) == pids  # the same processes ran both
    assert not backends._SHARED  # shut down at the end of the block
    xr.testing.assert_identical(first, alone[0])
    xr.testing.assert_identical(second, alone[1])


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


def test_each_pending_run_of_a_chain_line_is_a_chain_and_done_points_are_kept(study_toml):
    study = load_study(study_toml(grid={"speed": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]},
                                  initial={"strategy": "continue-down"}, execution={"batch": 3}))
    done = np.array([False, False, True, True, False, True, True])  # computed from 7.0 down; 5.0 and 1–2 lost
    chains = [list(c) for c in plan(study, done).chains]
    assert [[(s.start, s.stop) for s in c] for c in chains] == [[(4, 5)], [(0, 2)]]
    assert [[p for s in c for p in s.positions()] for c in chains] == [[4], [1, 0]]
    assert all(c[0].x0 == (0.0, 0.0, 0.0, 0.0) for c in chains)  # no store: from x0
    assert np.all(_covered([s for c in chains for s in c], study.shape) == (~done).astype(int))


@pytest.mark.parametrize("strategy", ["rest", "continue-up", "continue-down"])
@pytest.mark.parametrize("seed", range(5))
def test_any_done_mask_is_planned_exactly_once_within_chunks(study_toml, strategy, seed):
    rng = np.random.default_rng(seed)
    n, batch = int(rng.integers(2, 30)), int(rng.integers(1, 7))
    study = load_study(study_toml(grid={"speed": {"start": 1.0, "stop": 8.0, "num": n}, "mu": [0.0, 0.1, 0.2]},
                                  initial={"strategy": strategy}, execution={"batch": batch}))
    done = rng.random(study.shape) < 0.5
    work = plan(study, done)
    chains = [list(c) for c in work.chains]  # iterators: read once
    segments = list(work.independent) + [s for c in chains for s in c]
    assert np.all(_covered(segments, study.shape) == (~done).astype(int))
    assert all(s.start // batch == (s.stop - 1) // batch for s in segments)  # never across a stored chunk
    for chain in chains:  # computed in order: each segment continues where the previous one ended
        positions = [p for s in chain for p in s.positions()]
        step = 1 if strategy == "continue-up" else -1
        assert positions == list(range(positions[0], positions[-1] + step, step))


def test_a_settling_study_extends_drifting_points_and_stores_periods_run(tmp_path, study_toml):
    """settle = "extend" in [settings]: the drifting no-contact points at μ = 0 are continued until period-1."""
    text = study_toml(parameters={"e": 0.353, "mu": 0.0}, grid={"speed": [5.0, 6.9]},
                      settings={"periods": 1000, "keep": 200, "samples_per_period": 32, "settle": "extend",
                                "max_periods": 3000})
    path = tmp_path / "settle.toml"
    path.write_text(text)
    study = load_study(path)
    assert study.settings.settle == "extend" and study.to_dict()["settings"]["max_periods"] == 3000
    run_study(study, tmp_path / "settle.zarr", workers=1)
    ds = open_results(tmp_path / "settle.zarr")
    assert list(ds["periodicity"].values) == ["period-1", "period-1"]
    run = ds["periods_run"].values
    assert run[0] > 1000 and run[1] >= 1000 and np.all(ds["drift"].values <= 1e-4)
    with pytest.raises(Exception, match="settings.settle: .*allowed: off, extend"):
        load_study(study_toml(grid={"speed": [5.0]}, settings={"periods": 100, "settle": "sometimes"}))
