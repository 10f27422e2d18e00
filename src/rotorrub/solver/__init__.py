"""The solver: Runge–Kutta tableaux, the compiled adaptive integrator, and one trajectory.

* :mod:`.integrator` — the public face (names other code imports) and the overview of the method;
* :mod:`.tableau` — the DOP853 and DP5(4) coefficients, as data;
* :mod:`.kernels` — the stages of each tableau and one evaluation: the only code that calls the field;
* :mod:`.step` — one step attempt (DOPRI5 and/or DOP853), the error norm, the step-size rules;
* :mod:`.events` — switching points of piecewise-smooth fields: dense output, location, the redone step;
* :mod:`.driver` — :func:`~.driver.integrate`, the loop that lands on every sample;
* :mod:`.registry` — which fields are piecewise smooth; fixed identities for the compiled-code cache;
* :mod:`.compat` — Numba's private APIs, in one place (with :mod:`.cache_heal`, the cache that heals);
* :mod:`.cache_heal` — a damaged cache entry is found before it is loaded (in a child), removed, compiled again;
* :mod:`.simulate` — :func:`simulate`, one operating point from a start state to its response.
"""
