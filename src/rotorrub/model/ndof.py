"""The N-DOF rotor (docs/ndof.md): ``M q̈ + (C + Ω G) q̇ + K q = f_unbalance(θ) + f_gravity + Σ_c Bᵀ F_c``.

:class:`NDofRotor` is a :class:`~rotorrub.model.interface.Model` built from
finite-element (or any) matrices ``M, C, G, K`` in SI, reduced to the lowest
``modes`` undamped non-gyroscopic modes (:mod:`rotorrub.model.modal`; all of
them, an exact change of coordinates, when ``modes`` is omitted), with one
or more rub contacts (:class:`ContactSpec`) and unbalances
(:class:`UnbalanceSpec`). The kernels are :mod:`rotorrub.model.ndof_field`.

**Units.** The model integrates in its own units so that the tolerances mean
what they mean for the overhung rotor: length is the first contact's
clearance ``L``, time ``T = 1/ω1`` (the lowest kept undamped mode), and the
modal coordinates are scaled so that the largest entry of the kept shapes at
the first contact is 1 (mass ``m_ref``, force ``m_ref L/T²``).
:attr:`NDofRotor.scales` gives these to SI.

:func:`from_table` reads a model file's tables (``[model]``, ``[[contact]]``,
``[[unbalance]]``; values as pint strings, docs/ndof.md §3) of kind
``"matrices"`` (an ``.npz`` with ``M, C, G, K``) or ``"ross"`` (a rotor file
written by ROSS's ``Rotor.save``, :mod:`rotorrub.model.ndof_ross`).

:mod:`rotorrub.model.ndof_specs` (what a model is built from),
:mod:`rotorrub.model.ndof_rotor` (the model), :mod:`rotorrub.model.ndof_build`
(building one) and :mod:`rotorrub.model.ndof_files` (model files) hold the
code; this module gathers them for callers.
"""

from __future__ import annotations

from .ndof_build import STIFF_RATIO, build
from .ndof_files import from_table
from .ndof_rotor import CONTACT_KEYS, NDofRotor
from .ndof_specs import CONTACT_LAWS, FRICTION_LAWS, ContactSpec, ContactValues, UnbalanceSpec

__all__ = ["CONTACT_KEYS", "CONTACT_LAWS", "FRICTION_LAWS", "STIFF_RATIO", "ContactSpec", "ContactValues", "NDofRotor",
           "UnbalanceSpec", "build", "from_table"]
