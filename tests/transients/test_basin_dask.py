"""A basin map on a real Dask cluster (two worker processes) equals the in-process map to the last bit."""

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from rotorrub.model.parameters import RotorParameters  # noqa: E402
from rotorrub.transients.basins import BasinAxis, BasinSlice, basin_map  # noqa: E402


def test_a_dask_cluster_gives_the_inline_map_bit_for_bit():
    point = RotorParameters(speed=3.39, e=0.353, mu=0.1)
    sl = BasinSlice(BasinAxis("phi_x", -2.0, 2.0, 4), BasinAxis("phi_y", -2.0, 2.0, 3))
    local = basin_map(point, sl, workers=0, chunk=5)
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as cluster:
        remote = basin_map(point, sl, scheduler=cluster.scheduler_address, chunk=2)
    assert remote.timing["backend"] == "dask" and remote.timing["workers"] == 2
    for name in ("labels", "r_max", "r_min", "periods", "early_stopped"):
        np.testing.assert_array_equal(getattr(remote, name), getattr(local, name))
