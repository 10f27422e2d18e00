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
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace as _dc_replace
from pathlib import Path
from typing import Any

import numpy as np

from . import ndof_field as nf
from . import ndof_units as _units
from .friction import RAMP, TANH
from .interface import Contact, ContactObservables, Model, Scales
from .modal import ModalBasis, coupling, eigen_comparison, modal_basis, one_blas_thread, state_matrix
from .parameters import ParameterError, check_speed

FRICTION_LAWS = ("ramp", "tanh")
CONTACT_LAWS = ("linear", "hertz")
STIFF_RATIO = 200.0  # ω_max/ω1 above which integrating every dof is called stiff


# ---------------------------------------------------------------- what the user gives (SI)


@dataclass(frozen=True)
class ContactSpec:
    """One rub location in SI (docs/ndof.md §1).

    ``dofs``: the indices of its x and y translation (spin positive from x to
    y); ``clearance`` [m]; ``stiffness`` [N/m, or N/m^e for ``law="hertz"``
    with ``exponent`` e ≥ 1]; ``damping`` [N s/m] (linear, on the radial
    speed), ``hunt_crossley`` α [s/m] (``N = N_e(1 + α ṙ) + c ṙ``); ``mu``,
    ``friction`` (ramp/tanh) and ``v_min`` [m/s] (``None``: 0.01 clearance·ω1,
    the overhung rotor's default); ``radius`` [m] of the rotor surface;
    ``offset`` [m] of the stator centre; a stator of its own when
    ``stator_mass`` [kg] and ``stator_stiffness`` [N/m] are given
    (``stator_damping`` [N s/m]).
    """

    dofs: tuple[int, int]
    clearance: float
    stiffness: float
    name: str = ""
    law: str = "linear"
    exponent: float = 1.0
    damping: float = 0.0
    hunt_crossley: float = 0.0
    mu: float = 0.0
    friction: str = "ramp"
    v_min: float | None = None
    radius: float = 0.0
    offset: tuple[float, float] = (0.0, 0.0)
    stator_mass: float | None = None
    stator_stiffness: float | None = None
    stator_damping: float = 0.0


@dataclass(frozen=True)
class UnbalanceSpec:
    """An unbalance ``value`` [kg m] at translation dofs ``dofs`` (x, y), at ``phase`` [rad] from x at θ = 0."""

    dofs: tuple[int, int]
    value: float
    phase: float = 0.0


# ---------------------------------------------------------------- what the kernels read (model units)


@dataclass(frozen=True)
class ContactValues:
    """A contact in model units (length ``L``, time ``T``, force ``m_ref L/T²``)."""

    name: str
    clearance: float
    stiffness: float
    hertz: bool
    exponent: float
    damping: float
    alpha: float
    mu: float
    friction: str
    v_min: float
    radius: float
    offset: tuple[float, float]
    stator: tuple[float, float, float] | None  # (mass, stiffness, damping)


@dataclass(frozen=True, eq=False)
class NDofRotor(Model):
    """An N-DOF rotor with rub contacts (module docstring); build it with :func:`build` or :func:`from_table`.

    Fields are in model units; ``K, C, G`` the reduced ``m × m`` matrices,
    ``shapes`` ``(n_contacts, 2, m)`` the scaled mode shapes at the contacts'
    x and y dofs, ``uc, us`` the unbalance forcing of unit ``unbalance``,
    ``grav`` the gravity forcing. ``speed`` is ``None`` until given.
    """

    K: np.ndarray
    C: np.ndarray
    G: np.ndarray
    shapes: np.ndarray
    uc: np.ndarray
    us: np.ndarray
    grav: np.ndarray
    contact_values: tuple[ContactValues, ...]
    basis: ModalBasis
    scales: Scales = None  # type: ignore[assignment]  (always given by build)
    speed_value: float | None = None
    speed_rate_value: float = 0.0
    unbalance: float = 1.0
    name: str = "ndof"
    full: tuple | None = field(default=None, repr=False)  # (M, C, G, K) in SI, for the truncation report
    mass_ref: float = 1.0
    contact_dofs: tuple = ()  # per contact, its (x, y) dofs in the full model

    rhs = staticmethod(nf.ndof_rhs)
    jacobian = staticmethod(nf.ndof_jacobian)
    tangent_rhs = staticmethod(nf.ndof_tangent_rhs)
    # piecewise smooth: the solver registers them before it integrates the model (rotorrub.solver.simulate.prepare)
    piecewise = nf.PIECEWISE_FIELDS

    # ------------------------------------------------ the interface

    @property
    def n_modes(self) -> int:
        return self.K.shape[0]

    @property
    def n_stators(self) -> int:
        return sum(c.stator is not None for c in self.contact_values)

    @property
    def state_names(self) -> tuple[str, ...]:  # type: ignore[override]
        m = self.n_modes
        names = [f"q{i + 1}" for i in range(m)] + [f"q{i + 1}'" for i in range(m)]
        for k, c in enumerate(self.contact_values):
            if c.stator is not None:
                names += [f"s{k}x", f"s{k}y", f"s{k}x'", f"s{k}y'"]
        return tuple(names)

    @property
    def contacts(self) -> tuple[Contact, ...]:  # type: ignore[override]
        return tuple(_contact(c) for c in self.contact_values)

    @property
    def speed(self) -> float:
        if self.speed_value is None:
            raise ParameterError("speed", "required: the model file gives none; allowed: a spin speed, e.g. '1200 rpm'")
        return self.speed_value

    @property
    def speed_rate(self) -> float:
        return self.speed_rate_value

    def pack(self) -> np.ndarray:
        """The record of :mod:`rotorrub.model.ndof_field` (header, ``K, C, G``, forcing, contact blocks)."""
        m = self.n_modes
        nc = len(self.contact_values)
        stride = nf.N_CONTACT + 2 * m
        o_k = nf.N_HEADER
        o_c, o_g = o_k + m * m, o_k + 2 * m * m
        o_uc = o_k + 3 * m * m
        o_us, o_gr, o_con = o_uc + m, o_uc + 2 * m, o_uc + 3 * m
        p = np.zeros(o_con + nc * stride)
        p[nf.H_SPEED] = self.speed
        p[nf.H_RATE] = self.speed_rate_value
        p[nf.H_M], p[nf.H_NC], p[nf.H_NS] = m, nc, self.n_states
        p[nf.H_OFF_K], p[nf.H_OFF_C], p[nf.H_OFF_G] = o_k, o_c, o_g
        p[nf.H_OFF_UC], p[nf.H_OFF_US], p[nf.H_OFF_GRAV], p[nf.H_OFF_CONTACTS] = o_uc, o_us, o_gr, o_con
        p[nf.H_STRIDE] = stride
        p[nf.H_TRACE_C] = float(np.trace(self.C))
        p[nf.H_TRACE_G] = float(np.trace(self.G))
        p[o_k:o_c] = self.K.ravel()
        p[o_c:o_g] = self.C.ravel()
        p[o_g:o_uc] = self.G.ravel()
        p[o_uc:o_us] = self.unbalance * self.uc
        p[o_us:o_gr] = self.unbalance * self.us
        p[o_gr:o_con] = self.grav
        stator_at = 2 * m
        for k, c in enumerate(self.contact_values):
            b = o_con + k * stride
            px, py = self.shapes[k]
            p[b + nf.C_DELTA] = c.clearance
            p[b + nf.C_K] = c.stiffness
            p[b + nf.C_EXPO] = c.exponent
            p[b + nf.C_HERTZ] = 1.0 if c.hertz else 0.0
            p[b + nf.C_DAMP] = c.damping
            p[b + nf.C_ALPHA] = c.alpha
            p[b + nf.C_MU] = c.mu
            p[b + nf.C_LAW] = RAMP if c.friction == "ramp" else TANH
            p[b + nf.C_VMIN] = c.v_min
            p[b + nf.C_R] = c.radius
            p[b + nf.C_OX], p[b + nf.C_OY] = c.offset
            p[b + nf.C_STATOR] = -1.0
            if c.stator is not None:
                p[b + nf.C_STATOR] = stator_at
                p[b + nf.C_MS], p[b + nf.C_KS], p[b + nf.C_CS] = c.stator
                stator_at += 4
            p[b + nf.C_PXX] = float(px @ px)
            p[b + nf.C_PXY] = float(px @ py)
            p[b + nf.C_PYY] = float(py @ py)
            p[b + nf.N_CONTACT:b + nf.N_CONTACT + m] = px
            p[b + nf.N_CONTACT + m:b + stride] = py
        return p

    def parameters(self) -> dict[str, float]:
        """``speed``, ``speed_rate``, ``unbalance`` (a scale, 1 as built) and per contact ``contact[i].<key>``.

        The unindexed ``mu``, ``clearance``, ``stiffness``, ``damping`` and
        ``v_min`` are contact 0's (in :meth:`replace` they set every contact).
        """
        out: dict[str, float] = {}
        if self.speed_value is not None:
            out["speed"] = self.speed_value
        out["speed_rate"] = self.speed_rate_value
        out["unbalance"] = self.unbalance
        for key in CONTACT_KEYS:
            out[key] = getattr(self.contact_values[0], key)
        for i, c in enumerate(self.contact_values):
            for key in CONTACT_KEYS:
                out[f"contact[{i}].{key}"] = getattr(c, key)
        return out

    def replace(self, **changes: Any) -> "NDofRotor":
        """The model with values of :meth:`parameters` changed: numbers (or number strings) in model units, pint
        strings with units (``"1500 rpm"``, ``"50 um"``) converted here from SI."""
        model = self
        contacts = list(self.contact_values)
        for key, value in changes.items():
            if key == "speed":
                model = _dc_replace(model, speed_value=check_speed(self._value(key, value, _units.SPEED, self.scales.time_s,
                                                                               0.0), key, value, self.scales.time_s))
            elif key == "speed_rate":
                model = _dc_replace(model, speed_rate_value=self._value(
                    key, value, _units.SPIN_RATE, self.scales.time_s**2, None))
            elif key == "unbalance":
                model = _dc_replace(model, unbalance=_number(key, value, 0.0))
            else:
                index, name = _contact_key(key, len(contacts), self.parameters())
                for i in range(len(contacts)) if index is None else [index]:
                    contacts[i] = self._contact_change(contacts[i], name, value, key)
        if contacts != list(self.contact_values):
            model = _dc_replace(model, contact_values=tuple(contacts))
        return model

    def x0(self) -> np.ndarray:
        return np.zeros(self.n_states)

    def observe(self, t: np.ndarray, y: np.ndarray) -> list[ContactObservables]:
        t = np.ascontiguousarray(t, dtype=np.float64)
        y = np.ascontiguousarray(y, dtype=np.float64)
        out = np.empty((t.shape[0], len(self.contact_values), 6))
        nf.ndof_observe(t, y, self.pack(), out)
        return [ContactObservables(*(out[:, k, j].copy() for j in range(6))) for k in range(len(self.contact_values))]

    def linear_state_matrix(self, speed: float) -> np.ndarray:
        """``A(Ω)`` in model units: the modes with ``C + Ω G`` and the stators, without contact."""
        m = self.n_modes
        n = self.n_states
        A = np.zeros((n, n))
        A[:m, m:2 * m] = np.eye(m)
        A[m:2 * m, :m] = -self.K
        A[m:2 * m, m:2 * m] = -(self.C + speed * self.G)
        at = 2 * m
        for c in self.contact_values:
            if c.stator is not None:
                ms, ks, cs = c.stator
                for j in range(2):
                    A[at + j, at + 2 + j] = 1.0
                    A[at + 2 + j, at + j] = -ks / ms
                    A[at + 2 + j, at + 2 + j] = -cs / ms
                at += 4
        return A

    def tangent_caveat(self) -> str | None:
        """Linear contact damping jumps at contact onset: no tangent map without its saltation matrix (Hunt–Crossley is continuous)."""
        damped = [self.contacts[k].name for k, c in enumerate(self.contact_values) if c.damping > 0.0]
        if damped:
            return (f"linear contact damping at {', '.join(damped)} needs a saltation matrix at contact onset, not "
                    "applied by the integrator yet; use hunt_crossley damping for Lyapunov spectra and Floquet multipliers")
        return None

    def describe(self) -> dict[str, Any]:
        """The interface's record plus the reduction: dofs, kept modes and their undamped frequencies [Hz], SI scales."""
        out = super().describe()
        out["reduction"] = {"dofs": self.basis.n_dofs, "modes": self.basis.n_kept,
                            "kept_hz": [float(w / (2 * math.pi)) for w in self.basis.omega]}
        if self.basis.dropped:
            out["reduction"]["decoupled_dofs"] = len(self.basis.dropped)
        out["scales"] = {"length_m": self.scales.length_m, "time_s": self.scales.time_s, "force_N": self.scales.force_N}
        return out

    # ------------------------------------------------ beyond the interface

    def displacement(self, y: np.ndarray, dofs) -> np.ndarray:
        """Physical displacement [m] of dofs ``dofs`` (indices of the full model) at states ``y`` (n, n_states)."""
        phi = self.basis.shapes[list(dofs)] * math.sqrt(self.mass_ref) * self.scales.length_m
        return np.asarray(y)[:, :self.n_modes] @ phi.T

    def unbalance_response(self, dofs, speed: float | None = None) -> np.ndarray:
        """Complex amplitudes [m] at full-model ``dofs`` of the linear steady unbalance response (no contact).

        ``x_d(t) = Re(X_d e^{iθ})`` at constant speed (model units; default
        the model's): ``(K − Ω² I + iΩ(C + Ω G)) Q = Ω² (u_c − i u_s)``.
        """
        w = self.speed if speed is None else float(speed)
        m = self.n_modes
        D = self.K - w * w * np.eye(m) + 1j * w * (self.C + w * self.G)
        Q = np.linalg.solve(D, w * w * self.unbalance * (self.uc - 1j * self.us))
        phi = self.basis.shapes[list(dofs)] * math.sqrt(self.mass_ref) * self.scales.length_m
        return phi @ Q

    def modal_report(self) -> dict[str, Any]:
        """What the reduction keeps and truncates (docs/ndof.md §2).

        ``kept``: per kept mode its undamped frequency [Hz]; ``eigenvalues``:
        the reduced model's damped natural frequencies at the speed (0 when
        none is set) beside the full model's nearest, with the relative error;
        ``truncated``: how many modes are dropped and the lowest dropped
        undamped frequency [Hz]; ``decoupled_dofs``: how many dofs are left out
        of the basis (exactly decoupled: a ROSS rotor's axial and torsional
        ones), not counted among the truncated modes.
        """
        b = self.basis
        hz = 1.0 / (2 * math.pi)
        speed_si = (self.speed_value or 0.0) / self.scales.time_s
        report: dict[str, Any] = {
            "dofs": b.n_dofs,
            "modes": b.n_kept,
            "kept_hz": [float(w * hz) for w in b.omega],
            "decoupled_dofs": len(b.dropped),
            "truncated": {"count": b.n_basis_dofs - b.n_kept,
                          "lowest_hz": float(b.omega_all[b.n_kept] * hz) if b.truncated else None},
            "speed_rad_s": speed_si,
        }
        if self.full is not None:
            M, C, G, K = self.full
            full = np.linalg.eigvals(state_matrix(M, C + speed_si * G, K))
            m = self.n_modes
            red = np.linalg.eigvals(self.linear_state_matrix(self.speed_value or 0.0)[:2 * m, :2 * m])
            rows = eigen_comparison(red / self.scales.time_s, full)
            for row in rows:
                row["frequency_hz"] = row.pop("frequency") * hz
                row["full_frequency_hz"] = row.pop("full_frequency") * hz
            report["eigenvalues"] = rows
            report["max_error"] = float(max((abs(r["error"]) for r in rows), default=0.0))
        return report

    # ------------------------------------------------ helpers

    def _value(self, key, value, dimension, per_si, minimum):
        value = _plain(value)
        if isinstance(value, str):
            v = _units.to_si(value, key, dimension) * per_si
        else:
            v = _number(key, value, None)
        if minimum is not None and not v > minimum:
            raise ParameterError(key, f"got {value!r}; allowed: a finite value > {minimum}")
        return v

    def _contact_change(self, c: ContactValues, name: str, value, key: str) -> ContactValues:
        s = self.scales
        if name == "mu":
            return _dc_replace(c, mu=_number(key, value, 0.0))
        if name == "clearance":
            return _dc_replace(c, clearance=self._value(key, value, _units.LENGTH, 1.0 / s.length_m, 0.0))
        if name == "stiffness":
            if c.hertz and isinstance(value, str):
                dim = _hertz_dimension(c.exponent)
                v = _units.to_si(value, key, dim) * s.length_m**c.exponent / s.force_N
            else:
                v = self._value(key, value, _units.STIFFNESS, s.length_m / s.force_N, None)
            if not v > 0.0:
                raise ParameterError(key, f"got {value!r}; allowed: a stiffness > 0")
            return _dc_replace(c, stiffness=v)
        if name == "damping":
            v = self._value(key, value, _units.DAMPING, s.length_m / s.time_s / s.force_N, None)
            if v < 0.0:
                raise ParameterError(key, f"got {value!r}; allowed: a damping >= 0")
            return _dc_replace(c, damping=v)
        if name == "v_min":
            return _dc_replace(c, v_min=self._value(key, value, _units.VELOCITY, s.time_s / s.length_m, 0.0))
        raise ParameterError(key, f"unknown; allowed: {', '.join(self.parameters())}")


CONTACT_KEYS = ("mu", "clearance", "stiffness", "damping", "v_min")


def _contact(c: ContactValues) -> Contact:
    fields_ = getattr(Contact, "__dataclass_fields__", {})
    extra = {"v_min": c.v_min} if "v_min" in fields_ else {}
    return Contact(c.name, c.clearance, **extra)


def _contact_key(key: str, n: int, known) -> tuple[int | None, str]:
    """``("mu")`` → (None, "mu"); ``"contact[1].mu"`` → (1, "mu"); unknown keys refused."""
    if key in CONTACT_KEYS:
        return None, key
    if key.startswith("contact[") and "]." in key:
        idx, name = key[len("contact["):].split("].", 1)
        if idx.isdigit() and int(idx) < n and name in CONTACT_KEYS:
            return int(idx), name
    raise ParameterError(key, f"unknown parameter; allowed: {', '.join(known)}")


def _plain(value):
    """A string that is a plain number (``"0.3"``, from the command line) as that float; anything else as it is."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def _number(key, value, minimum) -> float:
    value = _plain(value)
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ParameterError(key, f"got {value!r}; allowed: a finite number")
    v = float(value)
    if not math.isfinite(v) or (minimum is not None and v < minimum):
        raise ParameterError(key, f"got {value!r}; allowed: a finite number" + (f" >= {minimum}" if minimum is not None else ""))
    return v


def _hertz_dimension(exponent: float):
    return _units.Dimension(f"a Hertz contact stiffness (exponent {exponent:g})", f"N/m**{exponent:g}",
                            f"1e9 N/m^{exponent:g}")


# ---------------------------------------------------------------- building one


def build(M, C, G, K, contacts: list[ContactSpec], unbalances: list[UnbalanceSpec] = (), modes: int | None = None,
          speed: float | None = None, speed_rate: float = 0.0, gravity_force=None, K_basis=None,
          name: str = "ndof", warn_stiff: bool = True, drop_dofs=()) -> NDofRotor:
    """An :class:`NDofRotor` from SI matrices (``n × n``; ``G`` multiplied by the speed in rad/s).

    ``speed`` [rad/s] and ``speed_rate`` [rad/s²] are optional; ``gravity_force``
    [N] an ``n`` vector; ``K_basis`` the stiffness whose modes make the basis
    (default ``K``; ROSS's reduction drops the bearings' cross-coupling).
    ``drop_dofs``: dofs left out of the modal basis (docs/ndof.md §2), which
    must be exactly decoupled from the others in ``M, C, G, K`` and
    ``K_basis`` and carry no contact, unbalance or gravity; ``modes`` then
    counts the modes of the remaining dofs.
    Refused (``ParameterError``): matrices of the wrong shape or not finite,
    a singular ``M``, ``modes`` outside ``1 … n``, a contact or unbalance dof
    out of range or dropped, no contact, dropped dofs that are coupled.
    """
    M, C, G, K = (_matrix(a, f"model.{k}") for a, k in zip((M, C, G, K), "MCGK"))
    n = M.shape[0]
    for a, k in zip((C, G, K), "CGK"):
        if a.shape != (n, n):
            raise ParameterError(f"model.{k}", f"shape {a.shape}; allowed: ({n}, {n}) like M")
    if not contacts:
        raise ParameterError("contact", "none given; allowed: one or more [[contact]] tables")
    for i, c in enumerate(contacts):
        _check_dofs(c.dofs, n, f"contact[{i}].dofs")
    for i, u in enumerate(unbalances):
        _check_dofs(u.dofs, n, f"unbalance[{i}].dofs")
    K_basis = K if K_basis is None else _matrix(K_basis, "model.K")
    drop = _check_drop(drop_dofs, n, {"M": M, "C": C, "G": G, "K": K, "K_basis": K_basis}, contacts, unbalances,
                       gravity_force)
    basis = modal_basis(M, K_basis, modes, drop=drop)
    if modes is None and warn_stiff and basis.omega_all[-1] > STIFF_RATIO * max(basis.omega_all[0], 1e-300):
        warnings.warn(f"model.modes: not given, so all {n} dofs are integrated; the highest mode is "
                      f"{basis.omega_all[-1] / max(basis.omega_all[0], 1e-300):.3g} times the lowest, which makes "
                      "the explicit integrator take tiny steps (stiff); give modes = N to keep the lowest N",
                      RuntimeWarning, stacklevel=2)
    L = float(contacts[0].clearance)
    ix, iy = contacts[0].dofs
    at_contact = np.max(np.abs(basis.shapes[[ix, iy]]), axis=0)
    peak = float(at_contact.max())
    # the time unit: the lowest kept mode that moves the first contact, by at least 1e-6 of its
    # largest entry (rigid axial or torsional modes of a finite-element rotor neither move it nor
    # set a time scale)
    moving = (at_contact > 1e-6 * np.max(np.abs(basis.shapes), axis=0)) & (basis.omega > 1e-9 * basis.omega_all[-1])
    if peak == 0.0 or not moving.any():
        raise ParameterError("contact[0].dofs", "no kept mode (with a frequency > 0) moves this contact; allowed: "
                             "dofs the kept modes reach (keep more modes)")
    T = 1.0 / float(basis.omega[moving][0])
    m_ref = 1.0 / peak**2
    F = m_ref * L / T**2
    scales = Scales(length_m=L, time_s=T, force_N=F)
    phi = basis.shapes
    phat = phi * math.sqrt(m_ref)
    with one_blas_thread():  # the same bits on any BLAS thread count (modal.one_blas_thread)
        Kr = T**2 * (phi.T @ K @ phi)
        Cr = T * (phi.T @ C @ phi)
        Gr = phi.T @ G @ phi
    shapes = np.array([[phat[c.dofs[0]], phat[c.dofs[1]]] for c in contacts])
    uc = np.zeros(n)
    us = np.zeros(n)
    for u in unbalances:
        ux, uy = u.dofs
        me = u.value / (m_ref * L)
        uc[ux] += me * math.cos(u.phase)
        uc[uy] += me * math.sin(u.phase)
        us[ux] -= me * math.sin(u.phase)
        us[uy] += me * math.cos(u.phase)
    grav = np.zeros(n) if gravity_force is None else np.asarray(gravity_force, dtype=float) / F
    if grav.shape != (n,) or not np.all(np.isfinite(grav)):
        raise ParameterError("model.gravity", f"shape {grav.shape}; allowed: a finite vector of {n} forces")
    values = tuple(_contact_values(c, i, scales, m_ref) for i, c in enumerate(contacts))
    model = NDofRotor(K=Kr, C=Cr, G=Gr, shapes=shapes, uc=phat.T @ uc, us=phat.T @ us, grav=phat.T @ grav,
                      contact_values=values, scales=scales, basis=basis, name=name, full=(M, C, G, K),
                      mass_ref=m_ref, contact_dofs=tuple(tuple(int(d) for d in c.dofs) for c in contacts))
    if speed is not None:
        model = _dc_replace(model, speed_value=check_speed(float(speed) * T, "model.speed", f"{speed:g} rad/s", T))
    if speed_rate:
        model = _dc_replace(model, speed_rate_value=float(speed_rate) * T * T)
    return model


def _check_drop(drop_dofs, n, matrices, contacts, unbalances, gravity_force) -> tuple[int, ...]:
    """``drop_dofs`` as sorted indices, refused where a dof is out of range, coupled, or carries a contact or force."""
    drop = tuple(sorted({int(d) for d in drop_dofs}))
    if not drop:
        return drop
    if not all(0 <= d < n for d in drop) or len(drop) >= n:
        raise ParameterError("drop_dofs", f"got {list(drop)!r}; allowed: fewer than {n} dof indices in 0 … {n - 1}")
    coupled = {k: v for k, v in coupling(matrices, drop).items() if v != 0.0}
    if coupled:
        raise ParameterError("drop_dofs", "coupled to the other dofs (largest entry " + ", ".join(
            f"{k} {v:.3g}" for k, v in coupled.items()) + "); allowed: dofs exactly decoupled in M, C, G, K")
    where = set(drop)
    for key, items in (("contact", contacts), ("unbalance", unbalances)):
        for i, c in enumerate(items):
            if where.intersection(c.dofs):
                raise ParameterError(f"{key}[{i}].dofs", f"got {list(c.dofs)!r}: a dof left out of the basis "
                                     f"(decoupled: {list(drop)!r}); allowed: a lateral dof")
    if gravity_force is not None and np.any(np.asarray(gravity_force, dtype=float)[list(drop)] != 0.0):
        raise ParameterError("model.gravity", "acts on a dof left out of the basis; allowed: forces on the "
                             "basis's dofs")
    return drop


def _matrix(a, key) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
        raise ParameterError(key, f"shape {a.shape}; allowed: a square n × n matrix")
    if not np.all(np.isfinite(a)):
        raise ParameterError(key, "has entries that are not finite")
    return a


def _check_dofs(dofs, n, key) -> None:
    ok = isinstance(dofs, (tuple, list)) and len(dofs) == 2 and all(
        isinstance(d, (int, np.integer)) and not isinstance(d, bool) for d in dofs)
    if not ok:
        raise ParameterError(key, f"got {dofs!r}; allowed: two dof indices [ix, iy]")
    if not all(0 <= d < n for d in dofs) or dofs[0] == dofs[1]:
        raise ParameterError(key, f"got {list(dofs)!r}; allowed: two different indices in 0 … {n - 1} "
                             f"(the model has {n} dofs)")


def _contact_values(c: ContactSpec, i: int, s: Scales, m_ref: float) -> ContactValues:
    key = f"contact[{i}]"
    if c.law not in CONTACT_LAWS:
        raise ParameterError(f"{key}.law", f"got {c.law!r}; allowed: {', '.join(CONTACT_LAWS)}")
    if c.friction not in FRICTION_LAWS:
        raise ParameterError(f"{key}.friction", f"got {c.friction!r}; allowed: {', '.join(FRICTION_LAWS)}")
    hertz = c.law == "hertz"
    if hertz and not (math.isfinite(c.exponent) and c.exponent >= 1.0):
        raise ParameterError(f"{key}.exponent", f"got {c.exponent!r}; allowed: a number >= 1 (1.5: Hertz)")
    checks = {"clearance": (c.clearance, True), "stiffness": (c.stiffness, True), "damping": (c.damping, False),
              "hunt_crossley": (c.hunt_crossley, False), "mu": (c.mu, False), "radius": (c.radius, False)}
    for name, (v, strict) in checks.items():
        if not (math.isfinite(v) and (v > 0 if strict else v >= 0)):
            raise ParameterError(f"{key}.{name}", f"got {v!r}; allowed: a finite value {'>' if strict else '>='} 0")
    if c.v_min is not None and not (math.isfinite(c.v_min) and c.v_min > 0):
        raise ParameterError(f"{key}.v_min", f"got {c.v_min!r}; allowed: a speed > 0")
    stator = None
    if (c.stator_mass is None) != (c.stator_stiffness is None):
        raise ParameterError(f"{key}.stator_mass", "stator_mass and stator_stiffness come together (a stator of its "
                             "own); give both or neither")
    if c.stator_mass is not None:
        if not (c.stator_mass > 0 and c.stator_stiffness >= 0 and c.stator_damping >= 0):
            raise ParameterError(f"{key}.stator_mass", "allowed: stator_mass > 0, stator_stiffness >= 0, "
                                 "stator_damping >= 0")
        stator = (c.stator_mass / m_ref, c.stator_stiffness * s.time_s**2 / m_ref, c.stator_damping * s.time_s / m_ref)
    L, T, F = s.length_m, s.time_s, s.force_N
    return ContactValues(
        name=c.name or f"dofs {list(c.dofs)}",
        clearance=c.clearance / L,
        stiffness=c.stiffness * (L**c.exponent if hertz else L) / F,
        hertz=hertz,
        exponent=c.exponent if hertz else 1.0,
        damping=c.damping * L / T / F,
        alpha=c.hunt_crossley * L / T,
        mu=c.mu,
        friction=c.friction,
        v_min=0.01 if c.v_min is None else c.v_min * T / L,
        radius=c.radius / L,
        offset=(c.offset[0] / L, c.offset[1] / L),
        stator=stator,
    )


def from_table(table: dict, base_dir: Path) -> NDofRotor:
    """The model of a model file's parsed tables (``model``, ``contact``, ``unbalance``); docs/ndof.md §3.

    Every key is checked before any work; a ``ParameterError`` names the
    dotted key (``contact[0].clearance: …``).
    """
    from .ndof_files import from_table as _from_table

    return _from_table(table, Path(base_dir))


__all__ = ["ContactSpec", "ContactValues", "NDofRotor", "UnbalanceSpec", "build", "from_table"]
