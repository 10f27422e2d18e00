"""A [model] study (docs/models.md): the Python model of examples/jeffcott.py on a Dask cluster, bit for bit.

The model travels to the cluster's worker processes as (file, factory, values)
and is made again there from the same file, so the store equals the local one
to the last bit.
"""

from pathlib import Path

import pytest
import xarray as xr

distributed = pytest.importorskip("distributed")

from rotorrub.cli import main  # noqa: E402
from rotorrub.study.spec import load_study  # noqa: E402
from rotorrub.study.store import open_results  # noqa: E402

MODEL_FILE = Path(__file__).resolve().parents[2] / "examples" / "jeffcott.toml"


def _cli(*args):
    with pytest.raises(SystemExit) as done:
        main(list(args))
    return done.value.code


def _study(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(f'[model]\nfile = "{MODEL_FILE.as_posix()}"\n[parameters]\ne = 0.3\n'
                    "[grid]\nspeed = [1.0, 1.4, 1.8]\nmu = [0.0, 0.2]\n[settings]\nperiods = 150\nkeep = 30\n"
                    '[initial]\nstrategy = "multi-start"\nstarts = 2\n[analysis]\nlyapunov = true\n'
                    "[execution]\nbatch = 1\n")
    return path


def test_a_model_study_on_dask_is_the_local_result_bit_for_bit(tmp_path):
    study = _study(tmp_path)
    local, remote = tmp_path / "local.zarr", tmp_path / "dask.zarr"
    assert _cli("sweep", str(study), "--out", str(local), "--workers", "0", "--quiet") == 0
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as cluster:
        assert _cli("sweep", str(study), "--out", str(remote), "--scheduler", cluster.scheduler_address,
                    "--quiet") == 0
    a, b = open_results(local).load(), open_results(remote).load()
    assert bool(b.done.all())
    xr.testing.assert_identical(a, b)
    assert a.lyapunov.sizes["exponent"] == 8 and a.contact_r_max.dims == ("speed", "mu", "start", "contact")


def test_a_model_study_names_its_values_and_states(tmp_path):
    study = load_study(_study(tmp_path))
    assert study.n_states == 8 and study.dims == ("speed", "mu")
    assert study.point_parameters((2, 1)).parameters()["mu"] == 0.2
    assert study.to_dict()["model"] == {"file": str(MODEL_FILE.resolve())}


def test_the_model_table_may_be_inline_and_bad_ones_are_refused_by_key(tmp_path):
    from rotorrub.model.parameters import ParameterError

    py = MODEL_FILE.with_suffix(".py").as_posix()
    study = load_study(f'[model]\nkind = "python"\nfile = "{py}"\nspeed = 1.4\n[grid]\ne = [0.1, 0.2]\n')
    assert study.model.parameters()["speed"] == 1.4 and study.dims == ("e",)
    again = load_study(f'[model]\nkind = "python"\nfile = "{py}"\nspeed = 1.4\n[grid]\ne = [0.1, 0.2]\n')
    assert again.fingerprint() == study.fingerprint()
    for text, key in [('[model]\nfile = "nowhere.toml"\n', "model.file"),
                      ('[model]\nfile = 3\n', "model.file"),
                      ('[model]\npath = "m.toml"\n', "model.path"),
                      (f'[model]\nkind = "python"\nfile = "{py}"\n[parameters]\nbeta = 1\n', "parameters.beta"),
                      (f'[model]\nkind = "python"\nfile = "{py}"\n[initial]\nx0 = [0, 0, 0, 0]\n', "initial.x0")]:
        with pytest.raises(ParameterError) as info:
            load_study(text)
        assert info.value.field == key, text


def test_a_sweep_of_the_overhung_rotor_as_matrices_is_the_built_in_sweep(tmp_path):
    """examples/overhung-as-matrices.toml is the built-in rotor term by term: the same r range per speed."""
    matrices = Path(__file__).resolve().parents[2] / "examples" / "overhung-as-matrices.toml"
    grid = "[grid]\nspeed = [2.0, 3.0, 6.9]\n[settings]\nperiods = 300\nkeep = 50\n[execution]\nbatch = 1\n"
    (tmp_path / "m.toml").write_text(f'[model]\nfile = "{matrices.as_posix()}"\n' + grid)
    (tmp_path / "b.toml").write_text("[parameters]\ne = 0.353\nmu = 0.1\n" + grid)
    for name in ("m", "b"):
        assert _cli("sweep", str(tmp_path / f"{name}.toml"), "--out", str(tmp_path / f"{name}.zarr"),
                    "--workers", "0", "--quiet") == 0
    m, b = open_results(tmp_path / "m.zarr").load(), open_results(tmp_path / "b.zarr").load()
    assert list(m.contact.values) == ["dofs [0, 1]"] or m.sizes["contact"] == 1
    for key, ref in (("contact_r_max", "r_max"), ("contact_r_min", "r_min")):
        assert abs(m[key].values[:, 0] - b[ref].values).max() <= 1e-5 * b[ref].values.max()
    assert list(m.contact_motion.values[:, 0]) == list(b.motion.values)
