"""Plot titles name the selection they show (issue 25): a swept μ fixed by --select is named, not the default."""

from __future__ import annotations

import numpy as np
import xarray as xr

from rotorrub.plots.study import _select, _title


def _ds():
    done = np.ones((3, 2), dtype=bool)
    return xr.Dataset({"done": (("mu", "speed"), done)}, coords={"mu": [0.0, 0.1, 0.2], "speed": [2.0, 3.0]},
                      attrs={"title": "sweep", "swept": ["mu", "speed"], "strategy": "rest",
                             "parameters": {"e": 0.353, "mu": 0.0, "speed": 1.0}})


def test_the_title_names_the_selection_and_the_fixed_values_only():
    title = _title(_select(_ds(), {"mu": 0.1}))
    assert "μ = 0.1" in title and "ê = 0.353" in title
    assert "μ = 0," not in title and "μ = 0 " not in title and "Ω = 1" not in title  # swept: not the default
    whole = _title(_ds())
    assert "μ" not in whole and "Ω" not in whole and "ê = 0.353" in whole
    assert "start: rest" in whole
