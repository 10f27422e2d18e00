"""A ramp on disk (rotorrub.transients.ramp_store): runup --out, load_ramp, plot --kind spectrogram."""

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest

from rotorrub.model.parameters import ParameterError, RotorParameters, SimulationSettings
from rotorrub.transients.ramp_store import load_ramp, save_ramp
from rotorrub.transients.runup import ramp


def test_a_ramp_round_trips_through_its_store(tmp_path):
    up = ramp(RotorParameters(speed=3.0, e=0.353, mu=0.1), 3.0, 3.6, 1e-2, SimulationSettings(samples_per_period=16),
              lead_in=20)
    back = load_ramp(save_ramp(up, tmp_path / "r.zarr"))
    for name in ("t", "y", "speed", "r_max", "r_min", "motion"):
        np.testing.assert_array_equal(getattr(back, name), getattr(up, name))
    assert (back.params, back.rate, back.status, back.lead_in) == (up.params, up.rate, up.status, up.lead_in)
    with pytest.raises(ParameterError, match="^store: .*not a ramp store"):
        load_ramp(_basin_like(tmp_path))


def _basin_like(tmp_path):
    import xarray as xr

    xr.Dataset(attrs={"kind": "basin"}).to_zarr(tmp_path / "other.zarr", consolidated=False)
    return tmp_path / "other.zarr"


def test_plot_kind_spectrogram_draws_a_stored_ramp_with_a_colour_bar(tmp_path):
    store, png = tmp_path / "up.zarr", tmp_path / "up.png"
    run = subprocess.run([sys.executable, "-m", "rotorrub", "runup", "--from", "3", "--to", "3.6", "--rate", "1e-2",
                          "--e", "0.353", "--mu", "0.1", "--out", str(store)], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    again = subprocess.run([sys.executable, "-m", "rotorrub", "runup", "--from", "3", "--to", "3.6", "--rate", "1e-2",
                            "--out", str(store)], capture_output=True, text=True, timeout=300)
    assert again.returncode == 2 and "out" in again.stderr  # refused before any work: the store exists
    out = subprocess.run([sys.executable, "-m", "rotorrub", "plot", str(store), "--kind", "spectrogram", "--out", str(png)],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    from rotorrub.plots.runup import ramp_figure

    fig = ramp_figure(load_ramp(store))
    assert len(fig.axes) == 3 and "log10" in fig.axes[2].get_ylabel()  # trace, spectrogram, its colour bar


# ---------------------------------------------------------------- checksums, verify, repair (issue 24: like every store)


def _stored_ramp(tmp_path):
    up = ramp(RotorParameters(speed=3.0, e=0.353, mu=0.1), 3.0, 3.6, 1e-2, SimulationSettings(samples_per_period=16),
              lead_in=20)
    return up, save_ramp(up, tmp_path / "r.zarr")


def test_a_ramp_store_is_checksummed_and_records_every_file(tmp_path):
    from rotorrub.store import records
    from rotorrub.transients.ramp_store import verify_ramp

    _, path = _stored_ramp(tmp_path)
    meta = json.loads((path / "y" / "zarr.json").read_text())
    assert [c["name"] for c in meta["codecs"]][-1] == "crc32c"  # a changed chunk fails to decode
    recorded = records.read(path)
    assert {"y/c/0/0", "t/c/0", "r_max/c/0", "zarr.json"} <= set(recorded)
    assert (path / "rotorrub.root.json").is_file()
    assert verify_ramp(path).ok


@pytest.mark.parametrize("fault", ["garble", "copy", "delete", "root"])
def test_a_damaged_ramp_store_is_refused_and_repaired_bit_for_bit(tmp_path, fault):
    from rotorrub.transients.ramp_store import repair_ramp, verify_ramp

    up, path = _stored_ramp(tmp_path)
    chunk = path / "r_max" / "c" / "0"
    if fault == "garble":
        data = bytearray(chunk.read_bytes())
        data[len(data) // 2] ^= 0xFF
        chunk.write_bytes(bytes(data))
    elif fault == "copy":  # a valid chunk of another array at this position: decodes, but was not written here
        shutil.copyfile(path / "r_min" / "c" / "0", chunk)
    elif fault == "delete":
        chunk.unlink()
    else:
        (path / "zarr.json").write_text("{garbage")
    report = verify_ramp(path)
    assert not report.ok
    if fault == "root":
        assert report.root_lost
    else:
        assert any(key == "r_max/c/0" for key, _ in report.problems), report.problems
        with pytest.raises(ParameterError, match="^store: .*damaged.*r_max/c/0"):
            load_ramp(path)
    repair_ramp(path)
    assert verify_ramp(path).ok
    back = load_ramp(path)
    for name in ("t", "y", "speed", "r_max", "r_min", "motion"):
        np.testing.assert_array_equal(getattr(back, name), getattr(up, name))  # the same numbers, recomputed


def test_a_ramp_store_of_another_start_is_not_repaired_into_another_ramp(tmp_path):
    from rotorrub.transients.ramp_store import repair_ramp

    up = ramp(RotorParameters(speed=3.0, e=0.353, mu=0.1), 3.0, 3.6, 1e-2, SimulationSettings(samples_per_period=16),
              lead_in=20, x0=(0.1, 0.0, 0.0, 0.0))
    path = save_ramp(up, tmp_path / "r.zarr")
    (path / "r_max" / "c" / "0").unlink()
    with pytest.raises(ParameterError, match="differs from its intact array"):
        repair_ramp(path)
    assert (path / "y" / "c" / "0" / "0").is_file()  # nothing of the store was replaced


def test_a_ramp_store_written_before_records_still_loads(tmp_path):
    from rotorrub.transients.ramp_store import verify_ramp

    up, path = _stored_ramp(tmp_path)
    (path / "rotorrub.chunks").unlink()
    for file in (path / "zarr.json", path / "rotorrub.root.json"):  # as rotorrub 0.3 wrote it: no chunk_records
        root = json.loads(file.read_text())
        root["attributes"].pop("chunk_records")
        file.write_text(json.dumps(root))
    report = verify_ramp(path)
    assert report.ok and report.legacy and "before chunk records" in report.notes[0]
    np.testing.assert_array_equal(load_ramp(path).r_max, up.r_max)
