"""Dask: a real cluster gives the local result bit for bit; a bad scheduler fails fast and writes nothing."""

import socket
import time

import pytest
import xarray as xr

distributed = pytest.importorskip("distributed")

from rotorrub.cli import main  # noqa: E402
from rotorrub.model.parameters import ParameterError  # noqa: E402
from rotorrub.study.backends import CONNECT_TIMEOUT_S, check_scheduler_address  # noqa: E402
from rotorrub.study.execute import execute  # noqa: E402
from rotorrub.study.store import open_results  # noqa: E402


def _cli(*args):
    with pytest.raises(SystemExit) as done:
        main(list(args))
    return done.value.code


def test_a_dask_cluster_gives_the_local_result_bit_for_bit(tmp_path, small_study, write_study):
    study = write_study(small_study)
    local, remote = tmp_path / "local.zarr", tmp_path / "dask.zarr"
    assert _cli("sweep", str(study), "--out", str(local), "--workers", "1", "--quiet") == 0
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as cluster:
        assert _cli("sweep", str(study), "--out", str(remote), "--scheduler", cluster.scheduler_address, "--quiet") == 0
    a, b = open_results(local).load(), open_results(remote).load()
    assert bool(b.done.all())
    xr.testing.assert_identical(a, b)


@pytest.mark.parametrize("address", ["not a url", "tcp://host:99999", "http://", "", "tcp://a b:1"])
def test_a_malformed_scheduler_address_is_refused_by_name(tmp_path, small_study, address):
    with pytest.raises(ParameterError, match="scheduler") as err:
        execute(small_study, tmp_path / "s.zarr", scheduler=address, progress=False)
    assert err.value.field == "scheduler" and "tcp://host:8786" in str(err.value)
    assert not (tmp_path / "s.zarr").exists()


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:8786", "localhost:8786", "tls://10.0.0.1:8786", "[::1]:8786",
                                     "inproc://10.0.0.1/1234/1", "tcp://scheduler"])
def test_well_formed_scheduler_addresses_pass_the_check(address):
    assert check_scheduler_address(address) == address


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]  # nothing listens there once the socket is closed


def test_an_unreachable_scheduler_fails_within_seconds_and_leaves_no_store(tmp_path, small_study, write_study, capsys):
    study = write_study(small_study)
    out = tmp_path / "s.zarr"
    t0 = time.perf_counter()
    code = _cli("sweep", str(study), "--out", str(out), "--scheduler", f"tcp://127.0.0.1:{_closed_port()}", "--quiet")
    elapsed = time.perf_counter() - t0
    assert code == 2
    assert elapsed < 3.0, elapsed  # a refused connection fails at once (an unanswered one after CONNECT_TIMEOUT_S)
    assert CONNECT_TIMEOUT_S <= 10.0
    assert "scheduler" in capsys.readouterr().err
    assert not out.exists()  # nothing was created: the same command works once the scheduler is up
