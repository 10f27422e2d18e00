"""Butcher tableaux: the Dormand–Prince 8(5,3) pair (DOP853) and 5(4) pair (DOPRI5).

Hairer, Nørsett & Wanner, *Solving Ordinary Differential Equations I*, 2nd ed.,
§II.10: twelve stages, order 8, with a 5th- and a 3rd-order embedded estimate
combined into one error measure (the FSAL stage ``f(t+h, y_new)`` is the
thirteenth, with zero weight in both). Three more stages and the matrix ``D``
give the continuous extension of order 7 (HNW I, §II.6; Hairer's ``dop853.f``
``CONTD8``), used only to locate switching points inside a step.

The coefficients are taken from SciPy's implementation of the same method (the
well-kept source of these 200-odd rationals) and frozen here as contiguous
arrays for the Numba stepper; the identities that pin them down are checked in
``tests/test_tableau.py``.

``A`` is ``16 × 16``: rows 0–11 the method, row 12 the FSAL stage (the weights
``B``), rows 13–15 the dense-output stages. ``C`` has the 16 nodes.

The integrator also uses the Dormand–Prince 5(4) pair (HNW I, §II.5, Table 5.2;
the method of MATLAB's ode45 and SciPy's RK45) for steps whose length is
forced far below what DOP853 would take — landing on closely spaced samples,
or redoing a step to end on a switching point — where its 6 evaluations a
step, under its own error control, cost half of DOP853's 12. ``DP5_*`` are
its coefficients (from SciPy's ``RK45``): 7 stages, the last at the new
solution (FSAL), ``DP5_E`` the difference of the 5th- and 4th-order weights,
``DP5_P`` the free 4th-order continuous extension (Shampine 1986).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate._ivp import dop853_coefficients as _dop853
from scipy.integrate._ivp.rk import RK45 as _RK45

N_STAGES = 12  # stages of one step (the FSAL evaluation is extra)
N_DENSE_STAGES = 16  # with the FSAL stage and the three dense-output stages
ORDER = 8
ERROR_ORDER = 7  # exponent of the step-size controller is -1/(ERROR_ORDER + 1)
DENSE_ORDER = 7

A = np.ascontiguousarray(_dop853.A, dtype=np.float64)  # (16, 16)
A[12, :12] = _dop853.B  # the FSAL stage sits at the new solution
B = np.ascontiguousarray(_dop853.B, dtype=np.float64)  # (12,)
C = np.ascontiguousarray(_dop853.C, dtype=np.float64)  # (16,)
E5 = np.ascontiguousarray(_dop853.E5, dtype=np.float64)  # 13 entries: stages 0..11 and FSAL
E3 = np.ascontiguousarray(_dop853.E3, dtype=np.float64)
D = np.ascontiguousarray(_dop853.D, dtype=np.float64)  # (4, 16) dense-output coefficients

DP5_N_STAGES = 6  # stages of one step; the 7th is the FSAL evaluation at the new solution
DP5_ORDER = 5
DP5_ERROR_ORDER = 4
DP5_A = np.zeros((7, 7))
DP5_A[:6, :5] = _RK45.A
DP5_A[6, :6] = _RK45.B  # the FSAL stage sits at the new solution
DP5_B = np.ascontiguousarray(_RK45.B, dtype=np.float64)  # (6,)
DP5_C = np.append(_RK45.C, 1.0)  # (7,)
DP5_E = np.ascontiguousarray(_RK45.E, dtype=np.float64)  # (7,) b − b̂, FSAL stage included
DP5_P = np.ascontiguousarray(_RK45.P, dtype=np.float64)  # (7, 4) dense output: Σ_k x^(k+1) P[:, k]

__all__ = [
    "A", "B", "C", "D", "E3", "E5", "N_STAGES", "N_DENSE_STAGES", "ORDER", "ERROR_ORDER", "DENSE_ORDER",
    "DP5_A", "DP5_B", "DP5_C", "DP5_E", "DP5_P", "DP5_N_STAGES", "DP5_ORDER", "DP5_ERROR_ORDER",
]
