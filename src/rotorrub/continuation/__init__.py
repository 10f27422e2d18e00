"""Steady states of the rub rotor and their stability, by continuation (docs/continuation.md).

* :mod:`.frame` — the model in the frame turning with the spin (autonomous; Numba kernels);
* :mod:`.newton` — Newton's method with a result;
* :mod:`.palc` — pseudo-arclength continuation of a problem given as data, with event location;
* :mod:`.equilibria` — synchronous whirl: equilibria, stability, Hopf/fold/contact;
* :mod:`.orbits` — backward whirl: periodic orbits by shooting, Floquet multipliers;
* :mod:`.branch` — the :class:`Branch` result (points, special points, ``to_dict``/``to_dataset``/``plot``);
* :mod:`.stroboscopic` — period-N points of the fixed-frame stroboscopic map (gravity: no rotating frame);
* :mod:`.summary` — existence and stability intervals for claims (:func:`paper_branches`, :func:`intervals`);
* :mod:`.study` — continuation studies: ``[continuation]`` study files, branches stored in Zarr, read back;
* :func:`continue_branch` — the one entry point.
"""

from .api import STARTS, branch_from_options, continue_branch
from .branch import Branch, BranchPoint, SpecialPoint
from .palc import ContinuationSettings

__all__ = ["Branch", "BranchPoint", "SpecialPoint", "ContinuationSettings", "continue_branch", "branch_from_options", "STARTS"]
