"""Equations of motion of the overhung rub rotor (docs/model.md §2), as Numba kernels.

State ``y = (φx, φy, φx', φy')`` in the scaled rotations of docs/model.md §1
(contact starts at ``r = sqrt(φx² + φy²) = 1``), time τ nondimensional::

    φy'' − Jp θ' φx' + 2ζ φy' + φy = m e (θ'² cos θ + θ'' sin θ) + My
    φx'' + Jp θ' φy' + 2ζ φx' + φx = m e (θ'' cos θ − θ'² sin θ) + Mx + m g
    My = −β H(r−1) (1 − 1/r) (φy + μs φx)
    Mx = −β H(r−1) (1 − 1/r) (φx − μs φy)
    v_rel = R θ' + (φx φy' − φy φx') / r,     μs = μ(v_rel)

with ``θ = Ω τ + Ω̇ τ²/2`` (``θ' = Ω + Ω̇ τ``, ``θ'' = Ω̇``). The printed
equations of the paper differ in the unbalance term, the friction sign and the
slip speed; docs/model.md §3 gives the reasons for the form used here.

**Contact damping** (docs/units.md "Contact damping"). With ``ζs`` / ``ζhc``
nonzero the contact moments use the *total* normal force, for friction too::

    N = β (r − 1) + 2 (ζs + ζhc (r − 1)) r',    r' = (φx φx' + φy φy') / r
    My = −H(r−1) H(N) (N/r) (φy + μs φx),       Mx = −H(r−1) H(N) (N/r) (φx − μs φy)

(linear: ``ζs = c_s b²/(2 Js ωn)``; Hunt–Crossley: ``ζhc = c_hc b² c/(2 Js ωn)``).
The stator only pushes: where ``N ≤ 0`` with ``r > 1`` the rotor is free (the
massless contact separates), so contact ends where ``N = 0`` and the force
stays continuous there. At onset (``r = 1``, ``r' > 0``) the Hunt–Crossley
force is continuous but the linear one jumps to ``2ζs r'``: the tangent map
needs the saltation matrix :func:`contact_saltation` at that crossing. With
``ζs = ζhc = 0`` none of the added terms is evaluated (bit-identical results).

Kernels write into caller-owned buffers (no allocation), which is what the
integrator in :mod:`rotorrub.solver.integrator` calls at every stage:

* :func:`rub_rhs` — the 4-state vector field;
* :func:`rub_tangent_rhs` — the 20-state system of the vector field and its
  variational equations ``W' = J(y) W`` (``W`` 4×4, stored column by column
  in ``y[4:20]``), used for Lyapunov exponents;
* :func:`rub_jacobian` — the analytic Jacobian ``J = ∂f/∂y``.

**Branches.** The field is piecewise smooth: it is continuous, but its
derivative jumps on the contact circle ``r = 1`` and, with the ramp law, on
``|v_rel| = v_min``. Each region of state space has its own smooth (analytic)
field, which extends past the region's boundary:

====================  ============================  ==========================
mode                  region                        branch (smooth extension)
====================  ============================  ==========================
``MODE_FREE`` 0       ``r ≤ 1``                     no contact force
``MODE_SLIP_NEG`` 1   ``r > 1``, ``v_rel ≤ −v_min`` contact, ``μs = −μ0``
``MODE_BAND`` 2       ``r > 1``, ``|v_rel| < v_min`` contact, ``μs = μ0 v/v_min``
                      (any ``v`` for ``tanh``/μ0=0)  (the smooth law itself)
``MODE_SLIP_POS`` 3   ``r > 1``, ``v_rel ≥ v_min``  contact, ``μs = +μ0``
====================  ============================  ==========================

:func:`rub_branch_rhs` / :func:`rub_tangent_branch_rhs` evaluate one branch
and report the region the state actually lies in; :func:`rub_switching` is a
continuous function that is ``≥ 0`` inside a region and ``< 0`` outside. They
are declared in :data:`PIECEWISE_FIELDS` (a :class:`PiecewiseField` for the
4-state field, its tangent system and the 21-state system with the divergence);
the solver registers them
(:mod:`rotorrub.solver.registry`; this module does not import the solver),
steps each region with its smooth branch and stops exactly on the switching
surfaces instead of stepping across the kinks. ``mode = MODE_TRUE`` (−1)
evaluates the field itself (the branch of the state's region), which is what
:func:`rub_rhs` does.

**Speed.** An evaluation costs about 20 ns, so the way Numba compiles it
matters as much as the arithmetic:

* the kernels are compiled with ``error_model="numpy"`` (no exception paths)
  and written without early returns, ``and``/``or`` or calls inside branches,
  so that Numba prunes the reference counting of their array arguments (left
  in, it costs six atomic calls an evaluation, more than the arithmetic);
* :func:`rub_rhs` and :func:`rub_branch_rhs` are ``inline="always"``, so the
  integrator's stage kernels inline them (half the cost of a call);
* the unbalance phasor ``(cos θ, sin θ)`` comes from :func:`sincos`, one
  shared argument reduction and two short polynomials (fdlibm's kernels),
  twice the throughput of ``math.cos`` plus ``math.sin`` and within 1.2e-16
  of them.

Pure-NumPy twins (:func:`rhs_reference`, :func:`rhs_complex`) are test oracles.

The terms the field is made of are :mod:`rotorrub.model.forces`; its
linearisation (Jacobian, tangent systems, divergence, saltation)
:mod:`rotorrub.model.tangent`. Both are imported here, so every kernel keeps
its name ``rotorrub.model.field.NAME``.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from .forces import (  # noqa: F401 - the terms of the field, re-exported under their names of before
    MODE_BAND,
    MODE_FREE,
    MODE_SLIP_NEG,
    MODE_SLIP_POS,
    MODE_TRUE,
    _accelerations,
    _branch_accelerations,
    _damping_coefficient,
    _damping_share,
    _friction_branch,
    _friction_mode,
    _has_band,
    _unpack,
    sincos,
    spin,
)
from .parameters import P_BETA, P_LAW, P_MU, P_R, P_RATE, P_SPEED, P_VMIN, P_ZETA_HC, P_ZETA_S
from .tangent import (  # noqa: F401 - the linearisation, re-exported under its names of before
    _damping_divergence,
    _jacobian_rows,
    _tangent,
    contact_damping_divergence,
    contact_saltation,
    divergence,
    rub_jacobian,
    rub_tangent_branch_rhs,
    rub_tangent_divergence_branch_rhs,
    rub_tangent_divergence_rhs,
    rub_tangent_rhs,
)

@njit(cache=True, error_model="numpy", inline="always")
def rub_rhs(t, y, p, dydt):
    """Write ``f(t, y)`` of the 4-state model into ``dydt`` (docs/model.md §2)."""
    ax, ay, _, _, _, _, _ = _accelerations(t, y[0], y[1], y[2], y[3], p)
    dydt[0] = y[2]
    dydt[1] = y[3]
    dydt[2] = ax
    dydt[3] = ay


@njit(cache=True, error_model="numpy", inline="always")
def rub_branch_rhs(t, y, p, mode, dydt):
    """Write branch ``mode`` of the 4-state field into ``dydt``; return the state's own mode."""
    ax, ay, _, _, _, _, _, _, region, _ = _branch_accelerations(t, y[0], y[1], y[2], y[3], _unpack(p), mode)
    dydt[0] = y[2]
    dydt[1] = y[3]
    dydt[2] = ax
    dydt[3] = ay
    return region


@njit(cache=True, error_model="numpy")
def rub_switching(t, y, p, mode):
    """A continuous function of ``(t, y)``, ``≥ 0`` in the region of ``mode`` and ``< 0`` outside.

    Free: ``1 − r²``. Contact: ``min(r² − 1, distance of v_rel inside its friction
    band)``, e.g. ``min(r² − 1, v_min − v, v + v_min)`` in the ramp band. With
    contact damping, ``r² − 1`` is replaced by ``min(r² − 1, N)`` (contact needs a
    pushing normal force ``N = β(r − 1) + N_d``), and free is its negative. Only
    ``y[0:4]`` is read, so it serves the tangent system too.
    """
    x, yy, u, w = y[0], y[1], y[2], y[3]
    mu0, vmin, law, R, speed, rate = p[P_MU], p[P_VMIN], int(p[P_LAW]), p[P_R], p[P_SPEED], p[P_RATE]
    beta, zs, zhc = p[P_BETA], p[P_ZETA_S], p[P_ZETA_HC]  # read before any branch (reference counting)
    r2 = x * x + yy * yy
    g = r2 - 1.0
    if (zs != 0.0) | (zhc != 0.0):
        # contact also needs a pushing normal force N = β(r − 1) + N_d > 0
        r = math.sqrt(r2)
        g = min(g, beta * (r - 1.0) + _damping_share(x, yy, u, w, r, zs, zhc) * r)
    if mode == MODE_FREE:
        g = -g
    elif _has_band(mu0, law):
        v = R * (speed + rate * t) + (x * w - yy * u) / math.sqrt(r2)
        if mode == MODE_SLIP_POS:
            g = min(g, v - vmin)
        elif mode == MODE_SLIP_NEG:
            g = min(g, -vmin - v)
        else:
            g = min(g, vmin - v, v + vmin)
    return g


@njit(cache=True, error_model="numpy")
def contact_state(t, y, p):
    """``(r, g(r), μs, dμ/dv, v_rel)`` at one state (``g = μs = 0`` out of contact)."""
    _, _, gr, mus, dmu, r, v = _accelerations(t, y[0], y[1], y[2], y[3], p)
    if r == 0.0:
        r = math.sqrt(y[0] * y[0] + y[1] * y[1])
    return r, gr, mus, dmu, v


# ---------------------------------------------------------------- test oracles


def rhs_reference(t: float, y, params) -> np.ndarray:
    """Pure-NumPy twin of :func:`rub_rhs` from a :class:`~rotorrub.model.parameters.RotorParameters`."""
    from .friction import friction_curve

    x, yy, u, w = (float(v) for v in y)
    th = params.speed * t + 0.5 * params.speed_rate * t * t
    thd = params.speed + params.speed_rate * t
    thdd = params.speed_rate
    me = params.m * params.e
    r = math.hypot(x, yy)
    my = mx = 0.0
    if r > 1.0:
        v = params.R * thd + (x * w - yy * u) / r
        mus = float(friction_curve(v, params.mu, params.friction, params.v_min))
        # total normal force: elastic β(r − 1) plus damping (ζs + ζhc (r − 1))·2 r'
        normal = params.beta * (r - 1) + 2 * (params.zeta_s + params.zeta_hc * (r - 1)) * (x * u + yy * w) / r
        if normal > 0:
            my = -normal / r * (yy + mus * x)
            mx = -normal / r * (x - mus * yy)
    ay = params.Jp * thd * u - 2 * params.zeta * w - yy + me * (thd**2 * math.cos(th) + thdd * math.sin(th)) + my
    ax = -params.Jp * thd * w - 2 * params.zeta * u - x + me * (thdd * math.cos(th) - thd**2 * math.sin(th)) + mx + params.m * params.g
    return np.array([u, w, ax, ay])


def rhs_complex(t: float, y, params) -> np.ndarray:
    """The complex form of docs/model.md §3, ``Z = φy − iφx``, returned as ``(φx', φy', φx'', φy'')``::

        Z'' = −(2ζ − i Jp θ') Z' − Z + m e (θ'² − i θ'') e^{iθ} − i m g
              − H(r−1) max(N, 0)/r (1 + i μs) Z,   N = β(r − 1) + 2(ζs + ζhc(r − 1)) r'

    (``r' = Re(Z̄ Z')/r``; ζs = ζhc = 0 gives docs/model.md §3's ``β(1 − 1/r)``.)
    """
    from .friction import friction_curve

    x, yy, u, w = (float(v) for v in y)
    z = complex(yy, -x)
    zd = complex(w, -u)
    th = params.speed * t + 0.5 * params.speed_rate * t * t
    thd = params.speed + params.speed_rate * t
    thdd = params.speed_rate
    r = abs(z)
    zdd = -(2 * params.zeta - 1j * params.Jp * thd) * zd - z
    zdd += params.m * params.e * (thd**2 - 1j * thdd) * np.exp(1j * th) - 1j * params.m * params.g
    if r > 1.0:
        v = params.R * thd + (z.conjugate() * zd).imag / r
        mus = float(friction_curve(v, params.mu, params.friction, params.v_min))
        rdot = (z.conjugate() * zd).real / r
        normal = params.beta * (r - 1) + 2 * (params.zeta_s + params.zeta_hc * (r - 1)) * rdot
        zdd -= max(normal, 0.0) / r * (1 + 1j * mus) * z
    return np.array([u, w, -zdd.imag, zdd.real])


# ---------------------------------------------------------------- the piecewise fields, declared for the solver


class PiecewiseField(NamedTuple):
    """A piecewise-smooth field and its smooth branches: what the solver needs to step it region by region.

    * ``rhs(t, y, p, dydt)`` — the field;
    * ``branch_rhs(t, y, p, mode, dydt) -> int`` — writes the smooth branch of
      region ``mode`` (``MODE_TRUE``: the state's own, equal to ``rhs``) and
      returns the mode of the region ``y`` lies in (an integer ``>= 0``);
    * ``switching(t, y, p, mode) -> float`` — continuous, ``≥ 0`` in region
      ``mode`` and ``< 0`` outside.

    All three are Numba dispatchers. A module declares its fields in a
    module-level ``PIECEWISE_FIELDS`` tuple; :mod:`rotorrub.solver.registry`
    registers this module's when the solver is imported, and
    :func:`rotorrub.solver.integrator.register_piecewise` registers others.
    """

    rhs: Any
    branch_rhs: Any
    switching: Any


RUB_FIELD = PiecewiseField(rub_rhs, rub_branch_rhs, rub_switching)
RUB_TANGENT_FIELD = PiecewiseField(rub_tangent_rhs, rub_tangent_branch_rhs, rub_switching)
RUB_TANGENT_DIVERGENCE_FIELD = PiecewiseField(rub_tangent_divergence_rhs, rub_tangent_divergence_branch_rhs, rub_switching)
PIECEWISE_FIELDS = (RUB_FIELD, RUB_TANGENT_FIELD, RUB_TANGENT_DIVERGENCE_FIELD)
