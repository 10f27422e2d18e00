"""The same study on a real Dask cluster (two worker processes) equals the local run to the last bit."""

import pytest
import xarray as xr

distributed = pytest.importorskip("distributed")

from rotorrub.cli import main  # noqa: E402
from rotorrub.study.store import open_results  # noqa: E402

STUDY = """
[study]
name = "dask-test"
[parameters]
e = 0.353
[grid]
speed = { start = 5.5, stop = 7.0, num = 4 }
mu = [0.0, 0.1]
[settings]
periods = 150
keep = 30
samples_per_period = 32
[initial]
strategy = "continue-down"
[analysis]
peaks = 2
[execution]
batch = 2
"""


def _cli(*args):
    with pytest.raises(SystemExit) as done:
        main(list(args))
    return done.value.code


def test_a_dask_cluster_gives_the_local_result_bit_for_bit(tmp_path):
    study = tmp_path / "study.toml"
    study.write_text(STUDY)
    local, remote = tmp_path / "local.zarr", tmp_path / "dask.zarr"
    assert _cli("sweep", str(study), "--out", str(local), "--workers", "1", "--quiet") == 0
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as cluster:
        assert _cli("sweep", str(study), "--out", str(remote), "--scheduler", cluster.scheduler_address, "--quiet") == 0
    a, b = open_results(local).load(), open_results(remote).load()
    assert bool(b.done.all())
    xr.testing.assert_identical(a, b)
