"""The branch claims decide from the branch and the sweeps: agreement, disagreement with the paper, with the sweeps."""

import numpy as np
import xarray as xr

from rotorrub.continuation.branch import Branch, BranchPoint, SpecialPoint
from rotorrub.continuation.study import BranchSet
from rotorrub.model.parameters import RotorParameters
from rotorrub.paper.claims_branches import backward_whirl, sweep_speeds, synchronous_full_rub
from rotorrub.vocabulary import Motion

SPEEDS = np.arange(1.0, 8.0 + 1e-9, 0.5)


def _orbit_branch(low: float) -> Branch:
    values = np.linspace(8.0, low - 0.3, 60)
    pts = [BranchPoint(value=float(v), state=(0.0,) * 4, r_min=1.2, r_max=1.5, stable=bool(v >= low), exponents=(0.0,) * 4,
                       period=1.0, motion=Motion.FULL_RUB_BACKWARD if v >= low else Motion.BOUNCING,
                       whirl_speed=-1.0, frequencies=(-1.0,)) for v in values]
    return Branch(parameter="speed", kind="periodic_orbit", params=RotorParameters(speed=8.0, e=0.353, mu=0.1),
                  points=pts, special=[SpecialPoint("grazing", low - 0.01, 1.4, 1.0, (0.0,) * 4)])


def _set(branch, name="backward_whirl") -> BranchSet:
    return BranchSet(path=None, attrs={}, branches=[branch], labels=[{"continuation": name, "e": 0.353, "mu": 0.1}])


def _sweep(backward_from: float, extra=()) -> xr.Dataset:
    labels = list(Motion.labels())
    motion = np.where(SPEEDS >= backward_from - 1e-9, int(Motion.FULL_RUB_BACKWARD), int(Motion.NO_CONTACT))
    for s in extra:
        motion[np.isclose(SPEEDS, s)] = int(Motion.FULL_RUB_BACKWARD)
    return xr.Dataset({"motion": ("speed", motion.astype(np.int8), {"flag_meanings": " ".join(labels)}),
                       "done": ("speed", np.ones(SPEEDS.size, bool)), "status": ("speed", np.ones(SPEEDS.size, np.int8))},
                      coords={"speed": SPEEDS}, attrs={"parameters": {"e": 0.353, "mu": 0.1}})


def test_sweep_speeds_reads_the_motion_and_the_step():
    speeds, step = sweep_speeds(_sweep(3.0), Motion.FULL_RUB_BACKWARD, 0.353, 0.1)
    assert step == 0.5 and speeds[0] == 3.0 and speeds[-1] == 8.0
    assert sweep_speeds(_sweep(3.0), Motion.FULL_RUB_BACKWARD, 0.494, 0.1) is None  # not this sweep's e


def test_a_branch_far_below_the_paper_differs_from_it_but_agrees_with_the_sweeps():
    row = backward_whirl(_set(_orbit_branch(2.0)), {"fig5": _sweep(6.0), "run_down": _sweep(2.0)}, 0.353, "above 6", 6.0)
    assert row["verdict"] == "differs" and row["reason"].startswith("the backward whirl exists and is stable down to")
    assert row["data"]["sweeps"]["continued down"]["speeds_min"] == 2.0


def test_a_sweep_point_off_the_stable_branch_is_a_disagreement():
    row = backward_whirl(_set(_orbit_branch(2.0)), {"fig5": _sweep(6.0, extra=(1.0,)), "run_down": _sweep(2.0)},
                         0.353, "above 6", 6.0)
    assert row["verdict"] == "differs"
    assert "the sweeps and the branch disagree" in row["reason"] and "from rest" in row["reason"]
    # the continued-down sweep leaving backward whirl two steps above the branch's end is one too
    row = backward_whirl(_set(_orbit_branch(2.0)), {"fig5": _sweep(6.0), "run_down": _sweep(3.0)}, 0.353, "above 6", 6.0)
    assert row["verdict"] == "differs" and "more than a step" in row["reason"]


def test_a_branch_that_ends_where_the_paper_says_agrees():
    row = backward_whirl(_set(_orbit_branch(6.0)), {"fig5": _sweep(6.0), "run_down": _sweep(6.0)}, 0.353, "above 6", 6.0)
    assert row["verdict"] == "agrees" and row["reason"] == ""


def test_a_stable_synchronous_rub_with_friction_is_reported():
    pts = [BranchPoint(value=float(v), state=(0.0,) * 4, r_min=1.1, r_max=1.1, stable=True, exponents=(-0.1,) * 4,
                       period=None, motion=Motion.FULL_RUB_FORWARD, whirl_speed=float(v), frequencies=(float(v),))
           for v in np.linspace(0.5, 8.0, 20)]
    branches, labels = [], []
    for e in (0.353, 0.494):
        for mu in (0.0, 0.1):
            branches.append(Branch(parameter="speed", kind="equilibrium", points=pts,
                                   params=RotorParameters(speed=0.5, e=e, mu=mu)))
            labels.append({"continuation": "synchronous", "e": e, "mu": mu})
    row = synchronous_full_rub(BranchSet(path=None, attrs={}, branches=branches, labels=labels), {})
    assert row["verdict"] == "differs" and row["reason"].startswith("a stable synchronous full rub with friction")
