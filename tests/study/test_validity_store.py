"""A [model] sweep stores, per contact, the largest penetration and whether it is outside the contact model's
validity, and per [[probe]] its r range; the bifurcation figure shades the speeds outside (issue 23).

The disc of tests/analysis/test_validity.py: 1.03 clearances deep at 5200 rpm (outside one clearance), 0.26 at
4500 rpm (inside), 12.6 µm out of contact at 2000 rpm (the linear unbalance response).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorrub.cli import main
from rotorrub.study.store import open_results

T = 1.0 / math.sqrt(4.0e6 / 12.0)  # the model's time unit, 1/ω1 [s]


def _cli(*args):
    with pytest.raises(SystemExit) as done:
        main(list(args))
    return done.value.code


def test_a_model_sweep_stores_penetration_validity_and_probes(tmp_path):
    np.savez(tmp_path / "disc.npz", M=12.0 * np.eye(2), C=2 * 0.02 * math.sqrt(4e6 * 12) * np.eye(2),
             G=np.zeros((2, 2)), K=4e6 * np.eye(2))
    (tmp_path / "disc.toml").write_text(
        '[model]\nkind = "matrices"\nfile = "disc.npz"\nspeed = "3000 rpm"\n'
        '[[contact]]\ndofs = [0, 1]\nclearance = "100 um"\nstiffness = "2e6 N/m"\n'
        '[[unbalance]]\ndofs = [0, 1]\nvalue = "1e-3 kg*m"\n[[probe]]\ndofs = [0, 1]\nname = "disc"\n')
    speeds = [rpm * 2 * math.pi / 60 * T for rpm in (2000.0, 4500.0, 5200.0)]
    (tmp_path / "study.toml").write_text(f'[model]\nfile = "disc.toml"\n[grid]\nspeed = {speeds!r}\n'
                                         "[settings]\nperiods = 200\nkeep = 50\n[execution]\nbatch = 1\n")
    store = tmp_path / "s.zarr"
    assert _cli("sweep", str(tmp_path / "study.toml"), "--out", str(store), "--workers", "0", "--quiet") == 0
    ds = open_results(store).load()
    pen = ds["contact_penetration_max"].values[:, 0]  # model length: clearances of the first contact
    r_max = ds["contact_r_max"].values[:, 0]
    assert pen[0] == 0.0
    assert pen[1:] == pytest.approx(r_max[1:] - 1.0, rel=1e-12)
    assert pen[1] == pytest.approx(0.2636, abs=1e-3) and pen[2] == pytest.approx(1.027, abs=1e-3)
    assert list(ds["contact_outside_validity"].values[:, 0]) == [0, 0, 1]
    from rotorrub.vocabulary import Motion

    assert [Motion(int(v)).label for v in ds["contact_motion"].values[:, 0]] == [
        "no_contact", "full_rub_forward", "full_rub_forward"]
    assert list(ds["probe"].values) == ["disc"]
    omega = 2000.0 * 2 * math.pi / 60
    linear = 1e-3 * omega**2 / abs(4e6 - 12.0 * omega**2 + 2j * 0.02 * math.sqrt(4e6 * 12) * omega)  # 12.6 µm
    assert ds["probe_r_max"].values[0, 0] * 100e-6 == pytest.approx(linear, rel=1e-4)  # 100 µm per model unit

    from rotorrub.study.store import summary

    assert summary(store)["outside_validity"] == 1
    from rotorrub.cli.study import format_info

    assert "validity 1 runs outside the contact model's validity" in format_info(summary(store))
    from rotorrub.analysis.validity import OUTSIDE
    from rotorrub.plots.study import model_physical_dataset, plot_bifurcation

    fig = plot_bifurcation(model_physical_dataset(ds))
    ax = fig.axes[0]
    shaded = [p for p in ax.patches if p.get_label() == OUTSIDE]
    assert len(shaded) == 1  # one speed outside
    x0, x1 = shaded[0].get_x(), shaded[0].get_x() + shaded[0].get_width()
    assert x0 < 5200.0 < x1 and not (x0 < 4500.0 < x1)
    assert OUTSIDE in [t.get_text() for t in ax.get_legend().get_texts()]


def test_the_built_in_bifurcation_shades_r_above_5(tmp_path):
    """The built-in backward whirl at Ω = 6.8, 6.9 (ê = 0.353, μ = 0.1, r 5.7–6.6) lies in the shaded band r > 5."""
    (tmp_path / "b.toml").write_text("[parameters]\ne = 0.353\nmu = 0.1\n[grid]\nspeed = [6.8, 6.9]\n"
                                     "[initial]\nx0 = [6.6, 0, 0, -40]\n[settings]\nperiods = 200\nkeep = 50\n")
    assert _cli("sweep", str(tmp_path / "b.toml"), "--out", str(tmp_path / "b.zarr"), "--workers", "0", "--quiet") == 0
    from rotorrub.analysis.validity import OUTSIDE
    from rotorrub.plots.study import plot_bifurcation

    ds = open_results(tmp_path / "b.zarr").load()
    assert (ds["r_max"].values > 5.0).all()
    ax = plot_bifurcation(ds).axes[0]
    (band,) = [p for p in ax.patches if OUTSIDE in p.get_label()]
    assert band.get_y() == pytest.approx(5.0) and band.get_y() + band.get_height() >= ds["r_max"].values.max()
    assert any(OUTSIDE in t.get_text() for t in ax.get_legend().get_texts())
