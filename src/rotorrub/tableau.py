"""Butcher tableau of the Dormand–Prince 8(5,3) pair (DOP853).

Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.,
§II.10: twelve stages, order 8, with a 5th- and a 3rd-order embedded estimate
combined into one error measure. The coefficients are taken from SciPy's
implementation of the same method (the well-kept source of these 200-odd
rationals) and frozen here as contiguous arrays for the Numba stepper; the
identities that pin them down are checked in ``tests/test_tableau.py``.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop853

N_STAGES = 12
ORDER = 8
ERROR_ORDER = 7  # exponent of the step-size controller is -1/(ERROR_ORDER + 1)

A = np.ascontiguousarray(_dop853.A[:N_STAGES, :N_STAGES], dtype=np.float64)
B = np.ascontiguousarray(_dop853.B, dtype=np.float64)
C = np.ascontiguousarray(_dop853.C[:N_STAGES], dtype=np.float64)
E5 = np.ascontiguousarray(_dop853.E5, dtype=np.float64)  # 13 entries: stages 0..11 and FSAL
E3 = np.ascontiguousarray(_dop853.E3, dtype=np.float64)
