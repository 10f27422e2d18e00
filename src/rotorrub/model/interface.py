"""The model interface: what a rotor model declares so that every analysis runs on it.

A *model* is an object that carries its parameter values and its compiled
kernels. The solver, the analyses, the studies, continuation, basins and
run-ups read a model only through the members below, so any rotor — the
overhung rotor of docs/model.md, an N-DOF finite-element rotor with rub at
any node, or a model a user writes in a page of Python — gets all of them.

State and time
--------------
``y`` has ``n_states`` entries (``state_names``), integrated in the model's
own time unit (``scales.time_s`` seconds per unit; the overhung rotor's is
``1/ωn``). The spin angle is ``θ = Ω t + Ω̇ t²/2`` with ``Ω = speed`` and
``Ω̇ = speed_rate`` in that unit; the forcing period is ``2π/Ω`` and every
analysis samples on it (the stroboscopic Poincaré section).

Kernels (Numba ``@njit`` functions; they write into caller buffers and
allocate nothing, see :mod:`rotorrub.solver.kernels`)
--------------------------------------------------------------------
* ``rhs(t, y, p, dydt)`` — the vector field, ``p = pack()``;
* ``jacobian(t, y, p, J)`` — ``J = ∂f/∂y`` (``n_states × n_states``);
* ``tangent_rhs(t, z, p, dzdt)`` — the variational system on
  ``z = (y, W column by column, ∫ tr J dt)`` (``n_states + n_states² + 1``
  entries), for Lyapunov spectra and Floquet multipliers;
* piecewise smooth fields also declare their smooth branches and switching
  function (:class:`rotorrub.model.field.PiecewiseField`), one contact and
  friction set per contact location, in :attr:`Model.piecewise`; the solver
  registers them (:func:`rotorrub.solver.simulate.prepare`) so that no step
  straddles a contact onset or a friction kink.

Observables
-----------
:meth:`Model.observe` gives, per contact location, what the analyses read:
the displacement relative to the stator centre, its velocity, the normal
force and the slip speed of the rotor surface (:class:`ContactObservables`).
The overhung rotor has one contact, the disc, with clearance 1.
:meth:`Model.probe` gives the displacement at the model's probes (N-DOF
rotors' ``[[probe]]`` tables; none by default).

Values
------
``parameters()`` names the values a study may vary (``speed``, ``e``, ``mu`` …),
``replace(**changes)`` returns the model with some changed (validated there,
once), ``x0()`` the default initial state, ``linear_state_matrix(speed)`` the
state matrix of the linear part (no contact), whose eigenvalues are the
Campbell diagram, and ``scales`` the unit scales to SI (``None``: a
nondimensional model without a machine).

Models are immutable and picklable (the sweep workers and Dask receive them):
hold arrays and module-level kernels, not closures, or rebuild closures in
``__setstate__``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Scales:
    """SI per model unit: length [m], time [s], force [N] (a model in SI has all three equal to 1)."""

    length_m: float
    time_s: float
    force_N: float


@dataclass(frozen=True)
class Contact:
    """One rub location: a name for people (``"node 12"``, ``"dofs [0, 1]"``, ``"disc"``) and its clearance (model units).

    ``v_min``: the half width of the friction law's regularisation band in
    slip speed (model units; 0: none). A backward whirl whose slip stays in
    the band for most samples in contact is *rolling*, else *sliding*
    (:func:`rotorrub.analysis.motion.classify_contact`).
    """

    name: str
    clearance: float
    v_min: float = 0.0
    #: the largest penetration ``r − clearance`` (model length) the contact model vouches for; ``None``: one
    #: clearance (docs/models.md, "Validity"); beyond it a result is *outside the contact model's validity*
    max_penetration: float | None = None

    @property
    def penetration_limit(self) -> float:
        """``max_penetration``, or one clearance where none is given (model length)."""
        return self.clearance if self.max_penetration is None else float(self.max_penetration)


@dataclass(frozen=True)
class ContactObservables:
    """Samples at one contact, each of shape ``(n_samples,)``, in model units.

    ``x, y``: displacement of the rotor relative to the stator centre, in the
    contact's plane (spin positive from x to y); ``vx, vy`` their rates;
    ``normal_force`` (0 out of contact, ``>= 0``); ``slip_speed``: the
    surface speed of the rotor relative to the stator at the contact point
    (``R θ' + (x vy − y vx)/r``; docs/model.md §2).
    """

    x: np.ndarray
    y: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    normal_force: np.ndarray
    slip_speed: np.ndarray

    @property
    def r(self) -> np.ndarray:
        return np.hypot(self.x, self.y)


@dataclass(frozen=True)
class ProbeObservables:
    """Samples at one probe (a node's x, y translation), each of shape ``(n_samples,)``, in model length."""

    name: str
    x: np.ndarray
    y: np.ndarray

    @property
    def r(self) -> np.ndarray:
        return np.hypot(self.x, self.y)


class Model:
    """Base class of a rotor model (module docstring). Subclasses set the kernels and implement the methods."""

    #: a short name shown in summaries and stored in datasets
    name: str = "model"
    #: names of the state entries (their number is ``n_states``)
    state_names: tuple[str, ...] = ()
    #: the rub locations
    contacts: tuple[Contact, ...] = ()
    #: SI scales, or ``None``
    scales: Scales | None = None

    # the kernels (Numba dispatchers), set by the subclass
    rhs: Any = None
    jacobian: Any = None
    tangent_rhs: Any = None
    #: the piecewise-smooth fields among them, as ``(rhs, branch_rhs, switching)`` triples
    #: (:class:`rotorrub.model.field.PiecewiseField`); the solver registers them before it
    #: integrates the model (:func:`rotorrub.solver.simulate.prepare`), a model does not import the solver
    piecewise: tuple = ()

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def speed(self) -> float:
        """Ω in the model's time unit."""
        raise NotImplementedError

    @property
    def speed_rate(self) -> float:
        """Ω̇ in the model's time unit (0: constant speed)."""
        return 0.0

    @property
    def forcing_period(self) -> float:
        return 2.0 * np.pi / self.speed

    def pack(self) -> np.ndarray:
        """The ``float64`` parameter record ``p`` that the kernels read."""
        raise NotImplementedError

    def tangent_pack(self) -> np.ndarray:
        """The record ``tangent_rhs`` reads (default :meth:`pack`; a tangent system made by
        :func:`tangent_system` needs ``n_states²`` work entries after it: :func:`with_workspace`)."""
        return self.pack()

    def parameters(self) -> dict[str, float]:
        """The values a study may vary, by name."""
        raise NotImplementedError

    def replace(self, **changes: Any) -> "Model":
        """The model with some values of :meth:`parameters` changed (validated; ``ParameterError`` names the field)."""
        raise NotImplementedError

    def x0(self) -> np.ndarray:
        """The default initial state (at rest unless the model says otherwise)."""
        return np.zeros(self.n_states)

    def observe(self, t: np.ndarray, y: np.ndarray) -> list[ContactObservables]:
        """Per contact, the observables at samples ``t`` (n,), ``y`` (n, n_states)."""
        raise NotImplementedError

    def probe(self, t: np.ndarray, y: np.ndarray) -> list[ProbeObservables]:
        """Per ``[[probe]]`` of the model, the displacement at samples ``t``, ``y`` (none by default)."""
        return []

    def linear_state_matrix(self, speed: float) -> np.ndarray:
        """``A(Ω)`` of the linear part ``y' = A y`` (no contact, no forcing); its eigenvalues give the Campbell diagram."""
        raise NotImplementedError

    def parse_state(self, value: Any, name: str = "x0") -> np.ndarray:
        """An initial state from a sequence or ``"a,b,..."`` of ``n_states`` finite numbers (``ParameterError`` names ``name``)."""
        from .parameters import ParameterError

        items = [s.strip() for s in value.split(",")] if isinstance(value, str) else list(np.ravel(value))
        allowed = f"{self.n_states} finite numbers {','.join(self.state_names)}"
        try:
            state = np.array([float(v) for v in items], dtype=np.float64)
        except (TypeError, ValueError):
            raise ParameterError(name, f"got {value!r}; allowed: {allowed}") from None
        if state.shape != (self.n_states,) or not np.all(np.isfinite(state)):
            raise ParameterError(name, f"got {value!r}; allowed: {allowed}")
        return state

    def tangent_caveat(self) -> str | None:
        """Why the tangent system does not give this model's tangent map, or ``None`` when it does.

        A field that *jumps* on a switching surface (linear contact damping at
        contact onset) needs a saltation matrix there, which the integrator
        does not apply: Lyapunov spectra and Floquet multipliers are then
        refused with this reason rather than computed wrong (docs/model.md §4).
        """
        return None

    def describe(self) -> dict[str, Any]:
        """What a report or a dataset records about the model: name, states, contacts and values."""
        return {
            "name": self.name,
            "states": list(self.state_names),
            "contacts": [c.name for c in self.contacts],
            "values": {k: v for k, v in self.parameters().items()},
        }


# ---------------------------------------------------------------- the tangent system, built from rhs and jacobian


def with_workspace(p: np.ndarray, n_states: int) -> np.ndarray:
    """``p`` followed by the ``n_states²`` work entries that a :func:`tangent_system` kernel writes ``J`` into."""
    return np.concatenate([np.asarray(p, dtype=np.float64), np.zeros(n_states * n_states)])


def tangent_system(rhs, jacobian, n_states: int):
    """The tangent kernel ``tangent_rhs(t, z, p, dzdt)`` of a model, from its ``rhs`` and ``jacobian``.

    ``z = (y, W column by column, D)`` has ``n + n² + 1`` entries: ``y' = f(t, y)``,
    ``W' = J(t, y) W`` and ``D' = tr J`` (the divergence integral, for Liouville's
    check of a Lyapunov spectrum; docs/model.md §4). The kernel allocates
    nothing: it writes ``J`` into the last ``n²`` entries of its record, so it
    reads ``with_workspace(model.pack(), n)`` (what :meth:`Model.tangent_pack`
    returns for a model that uses it); ``rhs`` and ``jacobian`` see the record
    with those entries after their own, which they do not read.
    """
    from numba import njit

    n = int(n_states)
    nn = n * n

    @njit(error_model="numpy")
    def tangent_rhs(t, z, p, dzdt):
        off = p.shape[0] - nn
        jac = p[off:].reshape((n, n))
        rhs(t, z[:n], p, dzdt[:n])
        jacobian(t, z[:n], p, jac)
        trace = 0.0
        for i in range(n):
            trace += jac[i, i]
        for c in range(n):
            b = n + c * n
            for i in range(n):
                acc = 0.0
                for k in range(n):
                    acc += jac[i, k] * z[b + k]
                dzdt[b + i] = acc
        dzdt[n + nn] = trace
        return None

    # what the kernel is made of: the solver gives it a fixed identity from these (rotorrub.solver.simulate.prepare)
    tangent_rhs.rotorrub_parts = (rhs, jacobian, n)
    return tangent_rhs


__all__ = ["Contact", "ContactObservables", "Model", "ProbeObservables", "Scales", "tangent_system", "with_workspace"]
