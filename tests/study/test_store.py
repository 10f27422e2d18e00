"""The results store: self-describing layout, one writer at a time, crash-safe resume."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
import zarr

from rotorrub import __version__
from rotorrub.study.store import (
    LOCK_NAME,
    NotAStoreError,
    ResultStore,
    StoreExistsError,
    StoreLockedError,
    StoreMismatchError,
    WriterLock,
    open_results,
    read_lock,
    summary,
)
from rotorrub.study.spec import load_study
from rotorrub.study.sweep import execute, run_study

TEXT = """
[study]
name = "store-test"
[parameters]
e = 0.353
[grid]
speed = [5.0, 6.0, 6.5, 7.0]
mu = [0.0, 0.1]
[settings]
periods = 150
keep = 30
samples_per_period = 32
[initial]
strategy = "continue-down"
[analysis]
peaks = 3
fmax = 8.0
frequency_step = 0.04
[execution]
batch = 2
"""


@pytest.fixture(scope="module")
def complete(tmp_path_factory):
    path = tmp_path_factory.mktemp("store") / "complete.zarr"
    return path, run_study(TEXT, path, workers=0, progress=False).load()


def test_the_dataset_is_labelled_by_the_swept_parameters(complete):
    _, ds = complete
    assert ds.done.dims == ("speed", "mu") and bool(ds.done.all())
    assert ds.speed.values.tolist() == [5.0, 6.0, 6.5, 7.0] and ds.mu.values.tolist() == [0.0, 0.1]
    assert ds.poincare.dims == ("speed", "mu", "section", "state") and ds.sizes["section"] == 30
    assert ds.state.values.tolist() == ["phi_x", "phi_y", "dphi_x", "dphi_y"]
    assert ds.period.values[0] == 121 and ds.period.values[-1] == 150
    for name in ("r_max", "r_min", "contact_fraction", "motion", "periodicity", "status", "reason", "whirl_speed"):
        assert ds[name].dims == ("speed", "mu"), name
    assert ds.spectrum.dims == ("speed", "mu", "frequency") and ds.frequency.values[0] == -8.0
    assert ds.sizes["frequency"] == 401 and ds.frequency.attrs["units"] == "rad per unit tau"
    assert ds.peak_frequency.dims == ("speed", "mu", "peak") and ds.sizes["peak"] == 3
    assert ds.speed.attrs["long_name"].startswith("spin speed") and "units" in ds.r_max.attrs
    assert ds.motion.attrs["flag_meanings"].split()[4] == "full_rub_backward"
    assert "lyapunov" not in ds  # not asked for


def test_attributes_describe_the_study(complete):
    _, ds = complete
    a = ds.attrs
    assert a["title"] == "store-test" and a["rotorrub_version"] == __version__
    assert a["strategy"] == "continue-down" and a["initial"]["along"] == "speed"
    assert a["parameters"]["e"] == 0.353 and a["parameters"]["friction"] == "ramp" and "speed" not in a["parameters"]
    assert a["settings"]["periods"] == 150 and a["rtol"] == 1e-8 and a["atol"] == 1e-10
    assert a["swept"] == ["speed", "mu"] and a["study_toml"] == TEXT
    assert json.loads(a["study"])["grid"]["mu"] == [0.0, 0.1]


def test_the_spectrum_peak_is_the_stored_peak(complete):
    _, ds = complete
    # the strongest stored peak of each point is where its resampled spectrum is largest (within a bin)
    point = ds.sel(speed=7.0, mu=0.1)
    f_peak = float(point.peak_frequency[0])
    f_max = float(point.frequency[int(np.nanargmax(point.spectrum.values))])
    assert abs(f_peak - f_max) <= 0.04 + 7.0 / 30  # the common step plus one native bin (Ω/keep)


def test_a_new_store_has_its_own_study_text_when_another_differs_only_in_it(tmp_path):
    """A new store copies the study's cached empty layout: one that differs only in its description or
    comments is another layout (its attributes are its own), and the store verifies."""
    from rotorrub.study.integrity import verify

    texts = [TEXT.replace('name = "store-test"', f'name = "store-test"\ndescription = "{d}"') + f"# {d}\n"
             for d in ("first", "second")]
    for i, text in enumerate(texts):
        store = ResultStore.open(tmp_path / f"s{i}.zarr", load_study(text))
        store.close()
    for i, d in enumerate(("first", "second")):
        attrs = json.loads((tmp_path / f"s{i}.zarr" / "zarr.json").read_text())["attributes"]
        assert attrs["description"] == d and attrs["study_toml"].endswith(f"# {d}\n")
        copy = json.loads((tmp_path / f"s{i}.zarr" / "rotorrub.root.json").read_text())["attributes"]
        assert copy["description"] == d
        assert verify(tmp_path / f"s{i}.zarr").ok


def test_an_existing_store_needs_resume(complete, tmp_path):
    path, _ = complete
    with pytest.raises(StoreExistsError, match="--resume"):
        ResultStore.open(path, load_study(TEXT))
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("something else")
    for resume in (False, True):  # the advice is the same either way, and it works: remove it or choose another
        with pytest.raises(NotAStoreError, match="remove it or choose another --out"):
            ResultStore.open(other, load_study(TEXT), resume=resume)


@pytest.mark.parametrize("resume", [False, True])
def test_an_empty_directory_becomes_the_store(tmp_path, resume):
    empty = tmp_path / "empty.zarr"
    empty.mkdir()
    with ResultStore.open(empty, load_study(TEXT), resume=resume) as store:
        assert store.done().sum() == 0
    assert summary(empty)["points"] == 8


def test_resuming_with_another_study_is_refused_naming_the_difference(complete):
    path, _ = complete
    with pytest.raises(StoreMismatchError, match=r"settings\.keep"):
        ResultStore.open(path, load_study(TEXT.replace("keep = 30", "keep = 20")), resume=True)
    # the task size and the description may change
    with ResultStore.open(path, load_study(TEXT.replace("batch = 2", "batch = 3")), resume=True) as store:
        assert store.study.batch == 2  # the stored layout wins


def test_a_second_writer_is_refused_while_the_first_lives(tmp_path):
    path = tmp_path / "locked.zarr"
    study = load_study(TEXT)
    with ResultStore.open(path, study) as first:
        holder = read_lock(path)
        assert holder["pid"] == os.getpid()
        with pytest.raises(StoreLockedError, match=f"process {os.getpid()}"):
            ResultStore.open(path, study, resume=True)
        with pytest.raises(StoreLockedError):
            ResultStore.open(path, study)
        assert first.done().sum() == 0
    assert read_lock(path) is None and not (path / LOCK_NAME).exists()


def test_a_lock_left_by_a_dead_writer_is_taken_over_only_with_resume(tmp_path):
    path = tmp_path / "stale.zarr"
    study = load_study(TEXT)
    ResultStore.open(path, study).close()
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    (path / LOCK_NAME).write_text(json.dumps({"pid": int(dead.stdout), "host": "x", "started": "then"}))
    assert read_lock(path) is None  # nobody holds it
    with pytest.raises(StoreExistsError):
        ResultStore.open(path, study)
    with ResultStore.open(path, study, resume=True) as store:
        assert store.lock.previous["pid"] == int(dead.stdout)
        assert read_lock(path)["pid"] == os.getpid()


def test_writer_lock_excludes_a_second_lock_in_the_same_process(tmp_path):
    with WriterLock(tmp_path):
        with pytest.raises(StoreLockedError):
            WriterLock(tmp_path).acquire()
    with WriterLock(tmp_path):
        pass


def test_data_without_done_are_recomputed_on_resume(complete, tmp_path):
    """A writer killed between a task's data and its ``done`` entries: the points are redone, not lost."""
    path, reference = complete
    study = load_study(TEXT)
    partial = tmp_path / "partial.zarr"
    with ResultStore.open(partial, study):
        pass
    # copy the first chain segment (speeds 7.0 and 6.5 at mu = 0.1) into the fresh store, data only,
    # plus a temporary chunk file a killed Zarr write leaves behind
    src = zarr.open_group(str(path), mode="r")
    from rotorrub.store.records import RecordingStore

    dst = zarr.open_group(store=RecordingStore(partial, chunks_only=True), mode="r+")  # recorded, as the writer's
    for name in src.array_keys():
        if src[name].ndim >= 2 and name != "done":
            # as the writer does: every chunk written, even one of fill values (an empty `reason`)
            dst[name].with_config({"write_empty_chunks": True})[2:4, 1] = src[name][2:4, 1]
    dst["done"][3, 1] = True  # 7.0 fully written, 6.5 has data but no done mark
    junk = partial / "r_max" / "c" / "0" / "0.deadbeef.partial"
    junk.parent.mkdir(parents=True, exist_ok=True)
    junk.write_bytes(b"half a chunk")
    stats = execute(study, partial, workers=0, resume=True, progress=False)
    assert stats.points_before == 1 and stats.points_computed == 7
    assert not junk.exists()
    xr.testing.assert_identical(open_results(partial).load(), reference)


def test_summary_counts_points_done_and_failed(complete):
    path, _ = complete
    info = summary(path)
    assert info["points"] == 8 and info["done"] == 8 and info["failed"] == 0 and info["complete"]
    assert info["strategy"] == "continue-down" and info["grid"][0] == {"name": "speed", "size": 4, "first": 5.0, "last": 7.0}
    assert info["writer"] is None


def test_open_results_refuses_something_else(tmp_path):
    with pytest.raises(NotAStoreError):
        open_results(tmp_path)


def test_figures_come_from_the_stored_results_alone(complete):
    import matplotlib

    before = dict(matplotlib.rcParams)
    from matplotlib.figure import Figure

    from rotorrub.model.parameters import ParameterError
    from rotorrub.plots.study import plot_study

    path, _ = complete
    ds = open_results(path)
    for kind in ("bifurcation", "bifurcation3d", "waterfall", "motion-map"):
        assert isinstance(plot_study(ds, kind), Figure), kind
    fig = plot_study(ds, "bifurcation", select={"mu": 0.1})
    assert fig.axes[0].get_xlabel().endswith("(speed)")
    with pytest.raises(ParameterError, match="lyapunov = true"):
        plot_study(ds, "lyapunov")
    with pytest.raises(ParameterError) as err:
        plot_study(ds, "bifurcation", select={"zeta": 0.1})
    assert err.value.field == "select"
    with pytest.raises(ParameterError) as err:
        plot_study(ds, "spaghetti")
    assert err.value.field == "kind"
    assert dict(matplotlib.rcParams) == before
