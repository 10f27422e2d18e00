"""The Branch result: JSON, xarray Dataset and plot agree with its points."""

import json

import numpy as np
from matplotlib.figure import Figure

from rotorrub.continuation import Branch, continue_branch
from rotorrub.continuation.branch import BranchPoint, SpecialPoint
from rotorrub.model.parameters import RotorParameters
from rotorrub.plots.branch import plot
from rotorrub.vocabulary import Motion


def _branch() -> Branch:
    return continue_branch(RotorParameters(speed=0.5, e=0.494, mu=0.1), vary="speed", to=3.0, max_points=300)


def test_to_dict_is_json_and_mirrors_the_points():
    b = _branch()
    d = json.loads(json.dumps(b.to_dict(), allow_nan=False))
    assert len(d["points"]) == len(b.points)
    for p, q in zip(b.points, d["points"]):
        assert q["speed"] == p.value and q["r_max"] == p.r_max and q["stable"] == p.stable
        assert q["motion"] == p.motion.label
    assert [s["type"] for s in d["special"]] == [s.type for s in b.special]


def test_to_dataset_has_labelled_variables():
    b = _branch()
    ds = b.to_dataset()
    assert ds.sizes["point"] == len(b.points) and ds.sizes["special"] == len(b.special)
    np.testing.assert_array_equal(ds["point"].values, np.arange(len(b.points)))  # a point coordinate (issue 25)
    np.testing.assert_array_equal(ds["speed"].values, b.values)
    np.testing.assert_array_equal(ds["stable"].values, b.stable)
    assert ds["r_max"].attrs["units"] == "1" and "long_name" in ds["exponents"].attrs
    assert ds["motion"].attrs["flag_meanings"].split() == list(Motion.labels())
    assert ds.attrs["kind"] == "equilibrium" and ds.attrs["param_e"] == 0.494
    meanings = ds["special_type"].attrs["flag_meanings"].split()
    assert [meanings[k] for k in ds["special_type"].values] == [s.type for s in b.special]


def test_stable_intervals_and_plot():
    b = _branch()
    intervals = b.stable_intervals()
    assert len(intervals) == 2 and intervals[0][0] == 0.5 and intervals[-1][1] == 3.0
    fig = Figure()
    ax = fig.subplots()
    out = plot(b, ax=ax)
    assert out is ax
    styles = {line.get_linestyle() for line in ax.get_lines()}
    assert "-" in styles and "--" in styles  # stable solid, unstable dashed
    labels = [t.get_text() for t in ax.texts]
    table = next(t for t in labels if t.startswith("special points"))
    assert "fold at" in table and "contact at" in table  # listed beside the plot, numbered on it
    assert sorted(t for t in labels if t.isdigit()) == [str(k) for k in range(1, len(b.special) + 1)]
    assert "ê = 0.494" in ax.get_title() and "μ = 0.1" in ax.get_title() and "Ω̂" in ax.get_xlabel()


def test_the_dataset_round_trips_through_zarr(tmp_path):
    import xarray as xr

    ds = _branch().to_dataset()
    ds.to_zarr(tmp_path / "branch.zarr", consolidated=False)
    xr.testing.assert_identical(ds, xr.open_zarr(tmp_path / "branch.zarr", consolidated=False).load())


def test_intervals_by_motion_and_stability():
    from rotorrub.continuation.summary import intervals

    b = _branch()  # ê = 0.494, μ0 = 0.1: contact at 0.8720, unstable full rub, back to no contact at 1.5841
    assert intervals(b, Motion.FULL_RUB_FORWARD, True) == []
    no_contact = intervals(b, Motion.NO_CONTACT, True)
    assert no_contact[0][0] == 0.5 and no_contact[-1][1] == 3.0
    unstable = intervals(b, Motion.FULL_RUB_FORWARD, False)
    assert len(unstable) == 1
    assert abs(unstable[0][0] - b.special_of("contact")[0].value) < 1e-12
    assert abs(unstable[0][1] - max(s.value for s in b.special_of("fold"))) < 0.05


def _point(value, motion, stable, whirl=-1.0):
    return BranchPoint(value=value, state=(0.0, 0.0, 0.0, 0.0), r_min=1.0, r_max=1.0, stable=stable,
                       exponents=(0.0, -1.0, -1.0, -1.0), period=1.0, motion=motion, whirl_speed=whirl,
                       frequencies=())


def _special(kind, value):
    return SpecialPoint(type=kind, value=value, r_max=1.0, r_min=1.0, state=(0.0, 0.0, 0.0, 0.0))


def test_intervals_split_by_motion_class_and_end_at_the_located_special_points():
    """A backward-whirl branch from 8 down: full rub stable to grazing at 1.4453, then bouncing stable to 1.0."""
    fr, bo = Motion.FULL_RUB_BACKWARD, Motion.BOUNCING
    pts = [_point(v, fr, True) for v in (8.0, 5.0, 2.0, 1.5)] + [_point(v, bo, True) for v in (1.4, 1.2, 1.0)]
    b = Branch("speed", "periodic_orbit", RotorParameters(speed=8.0), points=pts,
               special=[_special("grazing", 1.4453)])
    got = [(iv.low, iv.high, iv.motion, iv.name) for iv in b.stable_intervals()]
    assert got == [(1.4453, 8.0, fr, "full-annular backward whirl"), (1.0, 1.4453, bo, "bouncing backward whirl")]
    assert b.to_dict()["stable_intervals"] == [
        {"from": 1.4453, "to": 8.0, "motion": "full_rub_backward", "stable": True, "solution": "full-annular backward whirl"},
        {"from": 1.0, "to": 1.4453, "motion": "bouncing", "stable": True, "solution": "bouncing backward whirl"}]
    # a change with no located special point between: cut at the middle of the step (no gap, issue 23)
    b.special = []
    assert [(iv.low, iv.high) for iv in b.stable_intervals()] == [(1.45, 8.0), (1.0, 1.45)]


def test_a_synchronous_interval_ends_at_the_located_contact_not_at_the_last_point():
    nc, fw = Motion.NO_CONTACT, Motion.FULL_RUB_FORWARD
    pts = [_point(v, nc, True, 1.0) for v in (0.5, 0.7, 0.8589)] + [_point(v, fw, False, 1.0) for v in (0.9, 1.2)]
    b = Branch("speed", "equilibrium", RotorParameters(speed=0.5), points=pts, special=[_special("contact", 0.8720)])
    (stable,) = b.stable_intervals()
    assert (stable.low, stable.high, stable.name) == (0.5, 0.8720, "synchronous whirl without contact")
    (unstable,) = [iv for iv in b.intervals() if not iv.stable]
    assert (unstable.low, unstable.high, unstable.name) == (0.8720, 1.2, "full-annular synchronous whirl")
