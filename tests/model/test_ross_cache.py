"""A ROSS rotor read once (model/ross_cache.py) and bearings that follow the speed, against ROSS.

* The second load of a ROSS model file imports no ROSS (``'ross' not in sys.modules`` in a fresh process)
  and gives the same model to the bit; a changed rotor file misses the cache (ROSS imported again);
  ``rotorrub info`` of a finished sweep of a ROSS model imports no ROSS; a pickled model (a sweep's task)
  leaves its tables to the cache and reads them back on first use.
* A cache folder that cannot be written falls back to ``.rotorrub-cache`` beside the model (no ROSS needed).
* A small rotor (7 nodes, a bearing whose stiffness, cross-coupling and damping depend on the frequency):
  with every lateral dof kept, the damped natural frequencies at 300, 600 (the file's) and 900 rad/s equal
  ROSS's ``run_modal`` to 1e-6, where ``bearings = "frozen"`` is more than 1 % off; a speed above the
  table reads the rotor once more, says so, and gives ROSS's ``K(Ω)`` there.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest

from rotorrub.model.ross_cache import ElementTable, RossTables, cache_paths, store

ROOT = Path(__file__).resolve().parents[2]
LATERAL = ("x", "y", "alpha", "beta")
MODEL = """[model]
kind = "ross"
rotor = "rotor.toml"
speed = "{speed} rad/s"
{extra}

[[contact]]
node = 3
clearance = "100 um"
stiffness = "1e6 N/m"
"""


@pytest.fixture()
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("ROTORRUB_CACHE_DIR", str(folder))
    return folder


def test_an_unwritable_cache_folder_falls_back_beside_the_model(tmp_path, monkeypatch):
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("a file where the cache folder would be")
    monkeypatch.setenv("ROTORRUB_CACHE_DIR", str(blocker / "cache"))
    model_dir = tmp_path / "model"
    model_dir.mkdir()
    rotor = model_dir / "rotor.toml"
    rotor.write_text("")
    t = RossTables(digest="d" * 64, ross_version="x", speeds=np.array([0.0]), M=np.eye(2), G=np.zeros((2, 2)),
                   K0=np.eye(2), C0=np.zeros((2, 2)),
                   elements=(ElementTable("bearing at node 0", np.array([0, 1]), np.ones((1, 2, 2)),
                                          np.zeros((1, 2, 2)), np.zeros((1, 2, 2))),),
                   number_dof=2, n_nodes=1, axial_torsional=(), radii=np.full((1, 2), 0.01))
    paths = cache_paths(rotor, t.digest)
    assert store(t, paths) == paths[1] == model_dir / ".rotorrub-cache" / f"{'d' * 32}.npz"
    back = RossTables.load(paths[1], t.digest)
    np.testing.assert_array_equal(back.elements[0].K, t.elements[0].K)
    assert RossTables.load(paths[1], "e" * 64) is None  # another digest: not this file's tables
    paths[1].write_bytes(b"garbled")
    assert RossTables.load(paths[1], t.digest) is None  # a damaged file is read again, not trusted


def _small_rotor(ross):
    steel = ross.materials.steel
    shaft = [ross.ShaftElement(L=0.25, idl=0.0, odl=0.05, material=steel, shear_effects=True, rotary_inertia=True,
                               gyroscopic=True) for _ in range(6)]
    disks = [ross.DiskElement.from_geometry(n=2, material=steel, width=0.07, i_d=0.05, o_d=0.28),
             ross.DiskElement.from_geometry(n=4, material=steel, width=0.07, i_d=0.05, o_d=0.35)]
    f = np.array([0.0, 300.0, 600.0, 900.0, 1200.0])
    b0 = ross.BearingElement(n=0, kxx=1e6 * (1 + f / 600), kyy=1.5e6 * (1 + f / 600), kxy=2e5 * (f / 600),
                             kyx=-2e5 * (f / 600), cxx=500 + 0 * f, cyy=600 - 0.2 * f, frequency=f)
    b1 = ross.BearingElement(n=6, kxx=1e6, kyy=1e6, cxx=400, cyy=400)
    return ross.Rotor(shaft, disks, [b0, b1])


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    ross = pytest.importorskip("ross")
    folder = tmp_path_factory.mktemp("small")
    rotor = _small_rotor(ross)
    rotor.save(folder / "rotor.toml")
    return rotor, folder


def _lateral_hz(rotor, speed, count=4):
    modal = rotor.run_modal(speed=speed, sparse=False)
    names = {}
    for elm in rotor.elements:
        for name, index in elm.dof_global_index.items():
            names[int(index)] = str(name).rsplit("_", 1)[0]
    lateral = np.array([names.get(i) in LATERAL for i in range(rotor.ndof)])
    vecs = np.asarray(modal.evectors)[:rotor.ndof]
    share = np.linalg.norm(vecs[lateral], axis=0) / np.linalg.norm(vecs, axis=0)
    return np.array(sorted(float(w) for w, s in zip(modal.wd, share) if s > 0.99 and w > 1e-6)[:count])


def _ours(model, speed, count=4):
    T = model.scales.time_s
    lam = np.linalg.eigvals(model.linear_state_matrix(speed * T)) / T
    return np.array(sorted(float(z.imag) for z in lam if z.imag > 1e-9)[:count])


def _load(folder, speed=600.0, extra=""):
    from rotorrub.model.files import load_model

    path = folder / f"model-{extra.count('frozen')}.toml"
    path.write_text(MODEL.format(speed=speed, extra=extra))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # every lateral dof kept: the stiffness warning
        return load_model(path)


@pytest.mark.ross
def test_bearings_follow_the_speed_as_ross_takes_them(small, cache):
    rotor, folder = small
    follow = _load(folder)
    frozen = _load(folder, extra='bearings = "frozen"')
    assert follow.speed_table is not None and follow.speed_table.labels == ("bearing at node 0",)
    for speed in (300.0, 600.0, 900.0):
        ref = _lateral_hz(rotor, speed)
        np.testing.assert_allclose(_ours(follow, speed), ref, rtol=1e-6)
        if speed != 600.0:
            assert np.max(np.abs(_ours(frozen, speed) / ref - 1)) > 0.01, speed
    np.testing.assert_allclose(_ours(frozen, 600.0), _lateral_hz(rotor, 600.0), rtol=1e-6)


@pytest.mark.ross
def test_a_speed_above_the_table_reads_the_rotor_once_more(small, cache):
    rotor, folder = small
    model = _load(folder)
    top = float(model.speed_table.tables.top)
    T = model.scales.time_s
    with pytest.warns(RuntimeWarning, match="above the bearing and seal table of rotor.toml"):
        high = model.replace(speed=1.5 * top * T)
    assert high.speed_table.tables.top >= 1.5 * top
    np.testing.assert_allclose(_ours(high, 1.5 * top), _lateral_hz(rotor, 1.5 * top), rtol=1e-6)


COUNT = textwrap.dedent("""\
    import hashlib, sys, warnings
    import numpy as np
    warnings.simplefilter("ignore")
    from rotorrub.model.files import load_model
    model = load_model(sys.argv[1])
    h = hashlib.sha256()
    for a in (*model.full, model.basis.shapes, model.pack()):
        h.update(np.ascontiguousarray(a).tobytes())
    print("ROSS", "ross" in sys.modules, h.hexdigest())
""")


@pytest.mark.ross
def test_the_second_command_imports_no_ross_and_a_changed_rotor_misses(small, tmp_path):
    _, folder = small
    work = tmp_path / "model"
    work.mkdir()
    (work / "rotor.toml").write_bytes((folder / "rotor.toml").read_bytes())
    (work / "model.toml").write_text(MODEL.format(speed=600.0, extra="modes = 6"))
    env = {**os.environ, "ROTORRUB_CACHE_DIR": str(tmp_path / "cache"),
           "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}

    def load():
        out = subprocess.run([sys.executable, "-c", COUNT, str(work / "model.toml")], capture_output=True, text=True,
                             env=env, timeout=900, cwd=tmp_path)
        assert out.returncode == 0, out.stderr[-2000:]
        line = [x for x in out.stdout.splitlines() if x.startswith("ROSS ")]
        assert len(line) == 1, out.stdout
        return line[0].split()[1:]

    first = load()
    assert first[0] == "True"  # read by ROSS, then cached
    second = load()
    assert second == ["False", first[1]]  # from the cache: no ROSS, the same bits
    with open(work / "rotor.toml", "a") as fh:
        fh.write("\n# the rotor file changed\n")
    assert load()[0] == "True"  # a changed rotor file misses the cache


INFO = textwrap.dedent("""\
    import atexit, runpy, sys
    sys.argv = ["rotorrub", "info", sys.argv[1]]
    atexit.register(lambda: print("ROSS", "ross" in sys.modules))
    runpy.run_module("rotorrub", run_name="__main__")
""")


@pytest.mark.ross
def test_info_of_a_ross_model_store_imports_no_ross(small, tmp_path):
    _, folder = small
    (tmp_path / "rotor.toml").write_bytes((folder / "rotor.toml").read_bytes())
    (tmp_path / "model.toml").write_text(MODEL.format(speed=600.0, extra="modes = 4"))
    (tmp_path / "study.toml").write_text(textwrap.dedent("""\
        [study]
        name = "small"
        [model]
        file = "model.toml"
        [grid]
        speed = { start = 0.5, stop = 0.6, num = 2 }
        [settings]
        periods = 10
        keep = 5
    """))
    env = {**os.environ, "ROTORRUB_CACHE_DIR": str(tmp_path / "cache"),
           "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}
    sweep = subprocess.run([sys.executable, "-m", "rotorrub", "sweep", "study.toml", "--out", "s.zarr"], cwd=tmp_path,
                           capture_output=True, text=True, env=env, timeout=900)
    assert sweep.returncode == 0, sweep.stderr[-2000:]
    info = subprocess.run([sys.executable, "-c", INFO, "s.zarr"], cwd=tmp_path, capture_output=True, text=True,
                          env=env, timeout=900)
    assert info.returncode == 0, info.stderr[-2000:]
    assert "complete" in info.stdout and info.stdout.strip().splitlines()[-1] == "ROSS False"


@pytest.mark.ross
def test_a_pickled_model_leaves_its_tables_to_the_cache(small, cache):
    import pickle

    _, folder = small
    model = _load(folder)
    tables = model.speed_table.tables
    data = pickle.dumps(model)
    assert model.speed_table.source is tables  # pickling leaves the model itself as it was
    back = pickle.loads(data)
    assert back.speed_table.source is None  # the tables' samples of every element did not travel
    assert back.describe()["bearings"] == model.describe()["bearings"]  # read from the cache on first use
    np.testing.assert_array_equal(back.speed_table.tables.speeds, tables.speeds)
    T = model.scales.time_s
    np.testing.assert_array_equal(back.replace(speed=750.0 * T).K, model.replace(speed=750.0 * T).K)
