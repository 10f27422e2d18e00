"""The N-DOF rotor as a model (docs/ndof.md): :class:`NDofRotor`, its record, values and linear part.

Built by :func:`rotorrub.model.ndof_build.build` (or a model file,
:func:`rotorrub.model.ndof.from_table`); the kernels are
:mod:`rotorrub.model.ndof_field`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace as _dc_replace
from typing import Any

import numpy as np

from . import ndof_field as nf
from . import ndof_units as _units
from .friction import RAMP, TANH
from .interface import Contact, ContactObservables, Model, Scales
from .modal import ModalBasis, eigen_comparison, state_matrix
from .ndof_specs import ContactValues
from .parameters import ParameterError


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
                model = _dc_replace(model, speed_value=self._value(key, value, _units.SPEED, self.scales.time_s, 0.0))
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


__all__ = ["CONTACT_KEYS", "NDofRotor"]
