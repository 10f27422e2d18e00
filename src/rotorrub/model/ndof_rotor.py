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
from .interface import Contact, ContactObservables, Model, ProbeObservables, Scales
from .modal import ModalBasis, band_misses, eigen_comparison, full_eigenvalues, modal_basis, modes_needed
from .ndof_specs import ContactValues
from .parameters import ParameterError, check_speed


#: the band of interest of the truncation check: up to this many times the top speed (docs/ndof.md §2)
BAND_FACTOR = 3.0
#: the largest relative error of a mode in the band that the truncation check lets pass
BAND_TOL = 0.01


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
    speed_table: Any = field(default=None, repr=False)  # SpeedTable: bearings and seals that depend on the speed
    basis_stiffness: np.ndarray | None = field(default=None, repr=False)  # K_basis [SI]: the basis's modes, all of them
    probe_shapes: np.ndarray | None = field(default=None, repr=False)  # (n_probes, 2, m): scaled shapes at the probes
    probe_names: tuple[str, ...] = ()
    # a ROSS rotor's bearings and seals (ross_cache.ElementTable, SI, full-model dofs) at the table's speeds [rad/s]
    bearing_elements: tuple = field(default=(), repr=False)
    bearing_speeds: np.ndarray | None = field(default=None, repr=False)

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
        o_tab = o_con + nc * stride
        table = self._ramp_table()
        p = np.zeros(o_tab + (0 if table is None else table.size))
        p[nf.H_SPEED] = self.speed
        p[nf.H_RATE] = self.speed_rate_value
        p[nf.H_M], p[nf.H_NC], p[nf.H_NS] = m, nc, self.n_states
        p[nf.H_OFF_K], p[nf.H_OFF_C], p[nf.H_OFF_G] = o_k, o_c, o_g
        p[nf.H_OFF_UC], p[nf.H_OFF_US], p[nf.H_OFF_GRAV], p[nf.H_OFF_CONTACTS] = o_uc, o_us, o_gr, o_con
        p[nf.H_STRIDE] = stride
        if table is not None:  # a run-up whose bearings follow the speed: the kernels interpolate the table
            p[nf.H_NTAB], p[nf.H_OFF_TAB] = self.speed_table.speeds.size, o_tab
            p[o_tab:] = table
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

    def _ramp_table(self) -> np.ndarray | None:
        """The record's speed table (speeds, then per speed ``K_j``, ``C_j``, ``tr C_j``) for a run-up whose
        bearings follow the speed; ``None`` at a constant speed (``K, C`` are then those of the speed)."""
        t = self.speed_table
        if t is None or not t.follows or self.speed_rate_value == 0.0:
            return None
        ns, m = t.speeds.size, self.n_modes
        rows = np.concatenate([t.K.reshape(ns, m * m), t.C.reshape(ns, m * m),
                               np.trace(t.C, axis1=1, axis2=2)[:, None]], axis=1)
        return np.concatenate([t.speeds, rows.ravel()])

    def stiffness_damping(self, speed: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The reduced ``K, C`` (model units) at ``speed`` (model units; default the model's): those of the
        speed where the bearings follow it (:mod:`rotorrub.model.ndof_speed`), else the model's own."""
        t = self.speed_table
        if speed is None or t is None or not t.follows:
            return self.K, self.C
        return t.at(float(speed))

    def _at_speed(self, speed: float) -> "NDofRotor":
        """The model at ``speed`` (model units): ``K, C`` re-projected where the bearings follow the speed, the
        table read again by ROSS, once, when the speed is above it."""
        t = self.speed_table
        model = _dc_replace(self, speed_value=speed)
        if t is None or not t.follows:
            return model
        if not t.covers(speed):
            t = t.extended(speed, self.basis.shapes)
            model = _dc_replace(model, speed_table=t)
        K, C = t.at(speed)
        return _dc_replace(model, K=K, C=C)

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
                model = model._at_speed(check_speed(self._value(key, value, _units.SPEED, self.scales.time_s, 0.0),
                                                    key, value, self.scales.time_s))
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

    def probe(self, t: np.ndarray, y: np.ndarray) -> list[ProbeObservables]:
        """Per ``[[probe]]``, its displacement ``x = φ̂_x · q``, ``y = φ̂_y · q`` (model length, from the rotor's
        axis at rest) at the samples ``y`` (n, n_states)."""
        if self.probe_shapes is None or not self.probe_names:
            return []
        q = np.asarray(y, dtype=np.float64)[:, :self.n_modes]
        return [ProbeObservables(name, q @ self.probe_shapes[k, 0], q @ self.probe_shapes[k, 1])
                for k, name in enumerate(self.probe_names)]

    def bearing_loads(self, t: np.ndarray, y: np.ndarray) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """Per bearing or seal of a ROSS rotor, ``(label, Fx, Fy)`` [N] at the samples: the force the element
        carries, ``F = K_b u + C_b u̇`` at its dofs, ``u = L φ̂ q`` [m], ``u̇ = (L/T) φ̂ q̇`` [m/s], with ``K_b, C_b``
        at the spin speed (at the file's speed where the bearings are frozen); the elements' mass terms are left
        out. Empty for a matrices model (its bearings are not known apart from ``K``)."""
        if not self.bearing_elements:
            return []
        from .ross_cache import bracket

        s, m = self.scales, self.n_modes
        t_ = self.speed_table
        omega = t_.file_speed if (t_ is not None and not t_.follows and t_.file_speed) else self.speed / s.time_s
        i, j, w = bracket(self.bearing_speeds, float(omega))
        phat = self.basis.shapes * math.sqrt(self.mass_ref)
        y = np.asarray(y, dtype=np.float64)
        out = []
        for e in self.bearing_elements:
            Kb = (1.0 - w) * e.K[i] + w * e.K[j]
            Cb = (1.0 - w) * e.C[i] + w * e.C[j]
            rows = phat[np.asarray(e.dofs)]
            u = s.length_m * (y[:, :m] @ rows.T)
            du = s.length_m / s.time_s * (y[:, m:2 * m] @ rows.T)
            f = u @ Kb.T + du @ Cb.T
            out.append((e.label, f[:, 0].copy(), f[:, 1].copy()))
        return out

    def linear_state_matrix(self, speed: float) -> np.ndarray:
        """``A(Ω)`` in model units: the modes with ``C(Ω) + Ω G`` and ``K(Ω)`` (the bearings' and seals' at ``Ω``
        where they follow the speed) and the stators, without contact."""
        m = self.n_modes
        n = self.n_states
        K, C = self.stiffness_damping(speed)
        A = np.zeros((n, n))
        A[:m, m:2 * m] = np.eye(m)
        A[m:2 * m, :m] = -K
        A[m:2 * m, m:2 * m] = -(C + speed * self.G)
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
        if self.speed_table is not None:
            out["bearings"] = self.speed_table.describe()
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
        K, C = self.stiffness_damping(w)
        D = K - w * w * np.eye(m) + 1j * w * (C + w * self.G)
        Q = np.linalg.solve(D, w * w * self.unbalance * (self.uc - 1j * self.us))
        phi = self.basis.shapes[list(dofs)] * math.sqrt(self.mass_ref) * self.scales.length_m
        return phi @ Q

    def modal_report(self, speeds=None, band_hz: float | None = None, tol: float = BAND_TOL) -> dict[str, Any]:
        """What the reduction keeps and truncates (docs/ndof.md §2).

        ``kept``: per kept mode its undamped frequency [Hz]; ``eigenvalues``:
        the reduced model's damped natural frequencies at the speed (0 when
        none is set) beside their full-model partners (paired one to one), with
        the relative error; ``truncated``: how many modes are dropped and the
        lowest dropped undamped frequency [Hz]; ``decoupled_dofs``: how many
        dofs are left out of the basis (exactly decoupled: a ROSS rotor's axial
        and torsional ones), not counted among the truncated modes;
        ``band``: the modes in the band of interest (default up to
        :data:`BAND_FACTOR` × the highest of ``speeds``, model units, default
        the model's speed) at every one of ``speeds``: the worst error, how many
        kept modes are more than ``tol`` off, full modes in the band without a
        kept partner, and ``modes_needed`` (the fewest modes that bring them all
        within ``tol``; ``None`` when they are, or when even every mode does
        not); ``bearings``: which elements follow the speed and over what range.
        Bearings that follow the speed are the full model's at each speed too.
        """
        b = self.basis
        hz = 1.0 / (2 * math.pi)
        T = self.scales.time_s
        speed_si = (self.speed_value or 0.0) / T
        report: dict[str, Any] = {
            "dofs": b.n_dofs,
            "modes": b.n_kept,
            "kept_hz": [float(w * hz) for w in b.omega],
            "decoupled_dofs": len(b.dropped),
            "truncated": {"count": b.n_basis_dofs - b.n_kept,
                          "lowest_hz": float(b.omega_all[b.n_kept] * hz) if b.truncated else None},
            "speed_rad_s": speed_si,
        }
        if self.speed_table is not None:
            report["bearings"] = self.speed_table.describe()
        if self.full is None:
            return report
        M, _, G, _ = self.full
        m = self.n_modes
        cases = sorted({float(s) for s in ([self.speed_value or 0.0] if speeds is None else speeds)})
        band = (BAND_FACTOR * max(cases) / T) if band_hz is None else 2 * math.pi * float(band_hz)
        if band <= 0.0:  # no speed: the kept band
            band = float(b.omega[-1])
        mats, fulls, worst, off, missing = [], [], 0.0, 0, 0
        for w in cases:
            C, K = self._full_at(w / T)
            mu = full_eigenvalues(M, C, K, G, w / T, b.dropped)
            red = np.linalg.eigvals(self.linear_state_matrix(w)[:2 * m, :2 * m]) / T
            miss = band_misses(red, mu, band, tol)
            worst, off, missing = max(worst, miss["worst"]), max(off, miss["off"]), max(missing, miss["missing"])
            mats.append((C, K, G, w / T))
            fulls.append(mu)
            if w == (self.speed_value or 0.0):
                rows = eigen_comparison(red, mu)
                for row in rows:
                    row["frequency_hz"] = row.pop("frequency") * hz
                    row["full_frequency_hz"] = row.pop("full_frequency") * hz
                report["eigenvalues"] = rows
                report["max_error"] = float(max((abs(r["error"]) for r in rows if np.isfinite(r["error"])),
                                                default=0.0))
        needed = None
        if (off or missing) and self.basis_stiffness is not None:
            shapes_all = modal_basis(M, self.basis_stiffness, None, drop=b.dropped).shapes
            needed = modes_needed(shapes_all, m + 1, mats, fulls, band, tol)
        report["band"] = {"top_hz": band * hz, "speeds_rpm": [w / T * 30 / math.pi for w in cases], "tol": tol,
                          "worst_error": worst, "off": off, "missing": missing, "ok": not (off or missing),
                          "modes_needed": needed}
        return report

    def _full_at(self, speed_si: float) -> tuple[np.ndarray, np.ndarray]:
        """The full model's ``C, K`` [SI] at ``speed_si`` (the bearings' at that speed where they follow it)."""
        if self.speed_table is not None:
            return self.speed_table.full_at(speed_si)
        _, C, _, K = self.full
        return C, K

    def summary_notes(self, speeds=None) -> list[str]:
        """Lines for a command's summary: the bearings that follow the speed (or are frozen) and a warning when a
        kept mode in the band of interest is more than 1 % off the full model (:meth:`modal_report`)."""
        lines = [] if self.speed_table is None else [self.speed_table.summary()]
        if self.full is None:
            return lines
        rep = self.modal_report(speeds)
        band = rep["band"]
        if not band["ok"]:
            what = []
            if band["off"]:
                what.append(f"{band['off']} kept mode{'s' if band['off'] != 1 else ''} up to "
                            f"{100 * band['worst_error']:.3g} % off the full model")
            if band["missing"]:
                what.append(f"{band['missing']} full mode{'s' if band['missing'] != 1 else ''} without a kept one")
            fix = (f"modes = {band['modes_needed']} would bring every mode in the band within "
                   f"{100 * band['tol']:g} %" if band["modes_needed"] else "no number of modes of this basis does")
            lines.append(f"warning       truncation: {' and '.join(what)} in the band up to {band['top_hz']:.4g} Hz "
                         f"({self.n_modes} modes kept); {fix}")
        return lines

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
    return Contact(c.name, c.clearance, max_penetration=c.max_penetration, **extra)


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


__all__ = ["BAND_FACTOR", "BAND_TOL", "CONTACT_KEYS", "NDofRotor"]
