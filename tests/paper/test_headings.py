"""A figure's heading says what its plot shows (issue 25: "Fig. 3a (no contact)" stood over a plot with contact)."""

from __future__ import annotations

import numpy as np
import xarray as xr

from rotorrub.paper.reproduce import _contact_heading


def _ds(r_max, done):
    return xr.Dataset({"r_max": (("mu",), np.asarray(r_max, float)), "done": (("mu",), np.asarray(done, bool))})


def test_the_contact_heading_follows_the_plotted_points():
    assert _contact_heading(_ds([0.4, 0.8], [True, True]), paper_contact=False) == "(no contact)"
    assert _contact_heading(_ds([0.4, 1.3], [True, True]), paper_contact=True) == "(contact)"
    # the paper says no contact, the points show some: the heading says both, never only the paper's word
    assert _contact_heading(_ds([0.4, 1.3], [True, True]), paper_contact=False) == "(here contact; the paper: no contact)"
    # a point that is not done is not plotted: it does not count
    assert _contact_heading(_ds([0.4, 1.3], [True, False]), paper_contact=False) == "(no contact)"
