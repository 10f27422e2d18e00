"""The solver: Runge–Kutta tableaux, the compiled adaptive integrator, and one trajectory.

* :mod:`.tableau` — the DOP853 and DP5(4) coefficients;
* :mod:`.integrator` — the stepper that lands on sample times and switching surfaces;
* :mod:`.simulate` — :func:`simulate`, one operating point from a start state to its response.
"""
