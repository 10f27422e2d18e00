"""The basin store: written row by row, resumed after an interruption without a changed bit."""

import numpy as np
import pytest
import xarray as xr
import zarr

from rotorrub.model.parameters import ParameterError, RotorParameters
from rotorrub.transients.basins import BasinAxis, BasinSlice, basin_map

POINT = RotorParameters(speed=3.39, e=0.353, mu=0.1)
SLICE = BasinSlice(BasinAxis("phi_x", -2.0, 2.0, 6), BasinAxis("dphi_y", -1.0, 1.0, 4), {"phi_y": 0.3})


def test_an_interrupted_map_resumes_to_the_same_bits(tmp_path):
    path = tmp_path / "basin.zarr"
    whole = basin_map(POINT, SLICE, workers=0, out=path)
    # interrupt: rows 2-4 lost (their data scrambled, their done flags cleared), as a kill mid-row leaves them
    group = zarr.open_group(str(path), mode="r+")
    group["done"][2:5] = False
    group["r_max"][2:5] = -1.0
    group["settled"][2:5] = 7
    resumed = basin_map(POINT, SLICE, workers=0, out=path, resume=True)
    for name in ("labels", "r_max", "r_min", "periods", "motion", "early_stopped"):
        np.testing.assert_array_equal(getattr(resumed, name), getattr(whole, name))
    assert resumed.timing["points_per_s"] is not None
    ds = xr.open_zarr(path, consolidated=False)
    assert bool(ds["done"].all()) and ds.attrs["complete"] == 1
    np.testing.assert_array_equal(ds["label"].values, whole.labels)
    assert float(ds["share"].sum()) == pytest.approx(1.0)


def test_a_store_is_not_overwritten_nor_resumed_for_another_map(tmp_path):
    path = tmp_path / "basin.zarr"
    basin_map(POINT, SLICE, workers=0, out=path)
    with pytest.raises(ParameterError) as err:
        basin_map(POINT, SLICE, workers=0, out=path)
    assert err.value.field == "out"
    with pytest.raises(ParameterError) as err:
        basin_map(POINT.replace(mu=0.2), SLICE, workers=0, out=path, resume=True)
    assert err.value.field == "resume"


def test_a_finished_store_loads_back_as_the_map(tmp_path):
    from rotorrub.plots.basin import save_basin_figure
    from rotorrub.transients.basin_store import load_basin

    path = tmp_path / "basin.zarr"
    whole = basin_map(POINT, SLICE, workers=0, out=path)
    back = load_basin(path)
    np.testing.assert_array_equal(back.labels, whole.labels)
    assert back.shares() == whole.shares()
    assert back.slice == whole.slice and back.params == whole.params
    assert save_basin_figure(back, tmp_path / "map.png").read_bytes()[:4] == b"\x89PNG"
    group = zarr.open_group(str(path), mode="r+")
    group.attrs["complete"] = 0
    with pytest.raises(ParameterError) as err:
        load_basin(path)
    assert err.value.field == "store"
