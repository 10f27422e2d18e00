"""Points taken from another study's store (rotorrub.study.reuse): the same bits as running them."""

import numpy as np
import pytest
import xarray as xr

from rotorrub.analysis.motion import poincare_periodicity
from rotorrub.study.execute import execute
from rotorrub.study.reuse import _record, reuse_refusal
from rotorrub.study.spec import load_study
from rotorrub.study.store import open_results
from rotorrub.vocabulary import Periodicity

SETTINGS = {"periods": 160, "keep": 40, "samples_per_period": 32}
SPEEDS = [3.0, 3.8, 6.9]


def _text(study_toml, name, mu, **analysis):
    return study_toml(study={"name": name}, grid={"mu": mu, "speed": SPEEDS}, settings=SETTINGS,
                      analysis={"peaks": 3, **analysis})


def _study(text):
    return load_study(text)


@pytest.fixture(scope="module")
def donor(tmp_path_factory, study_toml):
    """A finished Fig. 5-like study: μ = 0 and 0.1 with the Lyapunov spectrum and the full spectrum."""
    path = tmp_path_factory.mktemp("donor") / "donor.zarr"
    execute(_text(study_toml, "donor", [0.0, 0.1], spectrum=True, lyapunov=True), path, workers=0, progress=False)
    return path


def test_reused_points_are_the_bits_a_run_stores(tmp_path, donor, study_toml):
    """A Fig. 4a-like study over μ = 0, 0.05, 0.1: two rows copied from the donor, one computed, same store."""
    text = _text(study_toml, "receiver", [0.0, 0.05, 0.1], spectrum=False)
    ran = execute(text, tmp_path / "ran.zarr", workers=0, progress=False)
    reused = execute(text, tmp_path / "reused.zarr", workers=0, progress=False, reuse=[donor])
    assert (ran.points_computed, ran.points_reused) == (9, 0)
    assert (reused.points_computed, reused.points_reused) == (3, 6)
    # the donor as the Dataset open_results gave (the reproduction's way): the same again
    given = execute(text, tmp_path / "given.zarr", workers=0, progress=False,
                    reuse=[open_results(donor, dask=False).load()])
    assert given.points_reused == 6
    a = open_results(tmp_path / "ran.zarr").load()
    for other in ("reused.zarr", "given.zarr"):
        b = open_results(tmp_path / other).load()
        xr.testing.assert_identical(a, b)
        for name in a.data_vars:  # bit for bit, NaNs included
            assert np.array_equal(np.asarray(a[name].values), np.asarray(b[name].values),
                                  equal_nan=a[name].dtype.kind == "f"), name


def test_a_resumed_study_reuses_only_its_pending_points(tmp_path, donor, study_toml):
    text = _text(study_toml, "receiver", [0.0, 0.05, 0.1], spectrum=False)
    execute(text, tmp_path / "r.zarr", workers=0, progress=False, reuse=[donor])
    again = execute(text, tmp_path / "r.zarr", workers=0, progress=False, resume=True, reuse=[donor])
    assert (again.points_computed, again.points_reused, again.points_before) == (0, 0, 9)


@pytest.mark.parametrize("change, reason", [
    ({"settings": {**SETTINGS, "rtol": 1e-7}}, "settings differ"),
    ({"initial": {"strategy": "continue-up"}}, "depend on others"),
    ({"analysis": {"peaks": 2}}, "motion analyses differ"),
    ({"analysis": {"peaks": 3, "lyapunov": True, "spectrum": False}}, "no Lyapunov"),
    ({"analysis": {"peaks": 3, "spectrum": True, "fmax": 5.0}}, "same axis"),
])
def test_a_study_that_is_not_the_same_run_is_refused_with_its_reason(study_toml, change, reason):
    donor = _study(_text(study_toml, "donor", [0.1], spectrum=True))
    base = {"study": {"name": "other"}, "grid": {"mu": [0.1], "speed": SPEEDS}, "settings": SETTINGS,
            "analysis": {"peaks": 3, "spectrum": False}}
    assert reason in reuse_refusal(_study(study_toml(**{**base, **change})), donor)
    assert reuse_refusal(_study(study_toml(**base)), donor) is None


def test_a_store_another_version_wrote_is_not_used(study_toml):
    text = _text(study_toml, "receiver", [0.1], spectrum=False)
    study, donor = _study(text), _study(_text(study_toml, "donor", [0.1], spectrum=True))
    assert "rotorrub 0.0.1" in reuse_refusal(study, donor, "0.0.1")
    from rotorrub import __version__

    assert reuse_refusal(study, donor, __version__) is None


def test_a_chaotic_label_is_made_again_without_the_lyapunov_spectrum(study_toml):
    """The donor called a non-repeating sequence chaotic from its exponents; without them it is quasi-periodic."""
    k = np.arange(40)
    ring = np.column_stack([np.cos(2.0 * k), np.sin(2.0 * k), -np.sin(2.0 * k), np.cos(2.0 * k)])  # an irrational rotation
    chaotic = {"exponents": [0.05, 0.0, -0.1, -0.2], "error": [0.0] * 4}
    assert poincare_periodicity(ring, 1e-8, chaotic)["periodicity"] == Periodicity.CHAOTIC.label()
    receiver = _study(_text(study_toml, "receiver", [0.1], spectrum=False))
    values = {"poincare": ring[None], "periodicity": np.array([Periodicity.CHAOTIC.label()], dtype=object)}
    assert _record(receiver, values, (0,), relabel=True)["periodicity"] == Periodicity.QUASI_PERIODIC.label()
    assert _record(receiver, values, (0,), relabel=False)["periodicity"] == Periodicity.CHAOTIC.label()
