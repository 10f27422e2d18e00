"""Branch figures a reader can trust (issue 25): one special-point table per panel, point numbers unique per
figure, the r > 5 band once per panel."""

from __future__ import annotations

import math

from matplotlib.figure import Figure

from rotorrub.continuation.branch import Branch, BranchPoint, SpecialPoint
from rotorrub.model.parameters import RotorParameters
from rotorrub.plots.branch import plot_branch
from rotorrub.vocabulary import Motion


def _branch(kind: str, r: list[float], special: list[tuple[str, float]]) -> Branch:
    points = [BranchPoint(value=1.0 + i, state=(0.0,) * 4, r_min=v * 0.9, r_max=v, stable=i % 2 == 0,
                          exponents=(0.0,) * 4, period=None, motion=Motion.NO_CONTACT, whirl_speed=1.0, frequencies=())
              for i, v in enumerate(r)]
    return Branch(parameter="speed", kind=kind, params=RotorParameters(speed=1.0), points=points,
                  special=[SpecialPoint(type=t, value=v, r_max=2.0, r_min=1.0, state=(math.nan,) * 4) for t, v in special],
                  status="ok", reason="")


def _tables(ax):
    return [t for t in ax.texts if t.get_text().startswith("special points")]


def _bands(ax):
    return [p for p in ax.patches if p.get_label().startswith("r > ")]


def test_two_branches_on_one_panel_share_one_table_and_one_band():
    sync = _branch("equilibrium", [1.0, 6.0, 7.0], [("contact", 1.5), ("fold", 2.5)])
    orbit = _branch("periodic_orbit", [2.0, 8.0, 9.0], [("grazing", 2.2)])
    ax = Figure().subplots()
    plot_branch(sync, ax=ax)
    plot_branch(orbit, ax=ax)
    tables = _tables(ax)
    assert len(tables) == 1  # not two tables printed over each other
    rows = tables[0].get_text().splitlines()[1:]
    assert [row.split()[0] for row in rows] == ["1", "2", "3"] and "grazing" in rows[2]
    assert len(_bands(ax)) == 1  # the r > 5 band once, up to the largest radius drawn
    assert abs(_bands(ax)[0].get_extents().height) > 0
    numbers = sorted(int(a.get_text()) for a in ax.texts if a not in tables)
    assert numbers == [1, 2, 3]


def test_point_numbers_are_unique_over_the_panels_of_a_figure():
    fig = Figure()
    left, right = fig.subplots(1, 2)
    plot_branch(_branch("equilibrium", [1.0, 2.0], [("contact", 1.5)]), ax=left)
    plot_branch(_branch("equilibrium", [1.0, 2.0], [("contact", 1.5), ("fold", 1.8)]), ax=right)
    assert [r.split()[0] for r in _tables(left)[0].get_text().splitlines()[1:]] == ["1"]
    assert [r.split()[0] for r in _tables(right)[0].get_text().splitlines()[1:]] == ["2", "3"]
    assert not _bands(left) and not _bands(right)  # nothing beyond r = 5: no band
