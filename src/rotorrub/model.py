"""Equations of motion of the overhung rub rotor (MODEL.md §2), as Numba kernels.

State ``y = (φx, φy, φx', φy')`` in the scaled rotations of MODEL.md §1
(contact starts at ``r = sqrt(φx² + φy²) = 1``), time τ nondimensional::

    φy'' − Jp θ' φx' + 2ζ φy' + φy = m e (θ'² cos θ + θ'' sin θ) + My
    φx'' + Jp θ' φy' + 2ζ φx' + φx = m e (θ'' cos θ − θ'² sin θ) + Mx + m g
    My = −β H(r−1) (1 − 1/r) (φy + μs φx)
    Mx = −β H(r−1) (1 − 1/r) (φx − μs φy)
    v_rel = R θ' + (φx φy' − φy φx') / r,     μs = μ(v_rel)

with ``θ = Ω τ + Ω̇ τ²/2`` (``θ' = Ω + Ω̇ τ``, ``θ'' = Ω̇``). The printed
equations of the paper differ in the unbalance term, the friction sign and the
slip speed; MODEL.md §3 gives the reasons for the form used here.

Kernels write into caller-owned buffers (no allocation), which is what the
integrator in :mod:`rotorrub.integrator` calls at every stage:

* :func:`rub_rhs` — the 4-state vector field;
* :func:`rub_tangent_rhs` — the 20-state system of the vector field and its
  variational equations ``W' = J(y) W`` (``W`` 4×4, stored column by column
  in ``y[4:20]``), used for Lyapunov exponents;
* :func:`rub_jacobian` — the analytic Jacobian ``J = ∂f/∂y``.

Pure-NumPy twins (:func:`rhs_reference`, :func:`rhs_complex`) are test oracles.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .friction import friction_coefficient
from .parameters import P_BETA, P_E, P_G, P_JP, P_LAW, P_M, P_MU, P_R, P_RATE, P_SPEED, P_VMIN, P_ZETA


@njit(cache=True, inline="always")
def spin(t, p):
    """``(θ, θ', θ'')`` of the linear speed law at time ``t``."""
    rate = p[P_RATE]
    return p[P_SPEED] * t + 0.5 * rate * t * t, p[P_SPEED] + rate * t, rate


@njit(cache=True, inline="always")
def _accelerations(t, x, y, u, w, p):
    """``(φx'', φy'', g(r), μs, μ'(v_rel), r, v_rel)`` at one state; g = 1 − 1/r in contact, 0 out."""
    th, thd, thdd = spin(t, p)
    c = math.cos(th)
    s = math.sin(th)
    me = p[P_M] * p[P_E]
    jp = p[P_JP] * thd
    z2 = 2.0 * p[P_ZETA]
    ax = -jp * w - z2 * u - x + me * (thdd * c - thd * thd * s) + p[P_M] * p[P_G]
    ay = jp * u - z2 * w - y + me * (thd * thd * c + thdd * s)
    r2 = x * x + y * y
    gr = 0.0
    mus = 0.0
    dmu = 0.0
    r = 0.0
    v = 0.0
    if r2 > 1.0:
        r = math.sqrt(r2)
        gr = 1.0 - 1.0 / r
        v = p[P_R] * thd + (x * w - y * u) / r
        mus, dmu = friction_coefficient(v, p[P_MU], int(p[P_LAW]), p[P_VMIN])
        bg = p[P_BETA] * gr
        ax -= bg * (x - mus * y)
        ay -= bg * (y + mus * x)
    return ax, ay, gr, mus, dmu, r, v


@njit(cache=True)
def rub_rhs(t, y, p, dydt):
    """Write ``f(t, y)`` of the 4-state model into ``dydt`` (MODEL.md §2)."""
    ax, ay, _, _, _, _, _ = _accelerations(t, y[0], y[1], y[2], y[3], p)
    dydt[0] = y[2]
    dydt[1] = y[3]
    dydt[2] = ax
    dydt[3] = ay


@njit(cache=True, inline="always")
def _jacobian_rows(t, x, y, u, w, p, gr, mus, dmu, r, v):
    """The two nontrivial rows of ``J`` (rows of φx'' and φy'') as 8 numbers."""
    _, thd, _ = spin(t, p)
    jp = p[P_JP] * thd
    z2 = 2.0 * p[P_ZETA]
    j20, j21, j22, j23 = -1.0, 0.0, -z2, -jp
    j30, j31, j32, j33 = 0.0, -1.0, jp, -z2
    if gr > 0.0:
        beta = p[P_BETA]
        inv_r = 1.0 / r
        dg = inv_r * inv_r  # g'(r)
        rx = x * inv_r
        ry = y * inv_r
        cross = (x * w - y * u) * inv_r * inv_r * inv_r
        vx = w * inv_r - cross * x
        vy = -u * inv_r - cross * y
        vu = -y * inv_r
        vw = x * inv_r
        fx = x - mus * y  # Mx = -β g fx
        fy = y + mus * x  # My = -β g fy
        j20 -= beta * (dg * rx * fx + gr * (1.0 - dmu * vx * y))
        j21 -= beta * (dg * ry * fx + gr * (-mus - dmu * vy * y))
        j22 += beta * gr * dmu * vu * y
        j23 += beta * gr * dmu * vw * y
        j30 -= beta * (dg * rx * fy + gr * (mus + dmu * vx * x))
        j31 -= beta * (dg * ry * fy + gr * (1.0 + dmu * vy * x))
        j32 -= beta * gr * dmu * vu * x
        j33 -= beta * gr * dmu * vw * x
    return j20, j21, j22, j23, j30, j31, j32, j33


@njit(cache=True)
def rub_jacobian(t, y, p, jac):
    """Write the analytic Jacobian ``∂f/∂y`` (4×4) into ``jac``.

    It jumps at ``r = 1`` (the contact force does not), so no saltation matrix
    is needed in the variational equations (MODEL.md §4).
    """
    x, yy, u, w = y[0], y[1], y[2], y[3]
    _, _, gr, mus, dmu, r, v = _accelerations(t, x, yy, u, w, p)
    rows = _jacobian_rows(t, x, yy, u, w, p, gr, mus, dmu, r, v)
    jac[:, :] = 0.0
    jac[0, 2] = 1.0
    jac[1, 3] = 1.0
    for k in range(4):
        jac[2, k] = rows[k]
        jac[3, k] = rows[4 + k]


@njit(cache=True)
def rub_tangent_rhs(t, y, p, dydt):
    """Write the 20-state vector field: ``f(y)`` and ``W' = J W`` (``W`` column-major in ``y[4:]``)."""
    x, yy, u, w = y[0], y[1], y[2], y[3]
    ax, ay, gr, mus, dmu, r, v = _accelerations(t, x, yy, u, w, p)
    j20, j21, j22, j23, j30, j31, j32, j33 = _jacobian_rows(t, x, yy, u, w, p, gr, mus, dmu, r, v)
    dydt[0] = u
    dydt[1] = w
    dydt[2] = ax
    dydt[3] = ay
    for c in range(4):
        b = 4 + 4 * c
        w0, w1, w2, w3 = y[b], y[b + 1], y[b + 2], y[b + 3]
        dydt[b] = w2
        dydt[b + 1] = w3
        dydt[b + 2] = j20 * w0 + j21 * w1 + j22 * w2 + j23 * w3
        dydt[b + 3] = j30 * w0 + j31 * w1 + j32 * w2 + j33 * w3


@njit(cache=True)
def contact_state(t, y, p):
    """``(r, g(r), μs, dμ/dv, v_rel)`` at one state (``g = μs = 0`` out of contact)."""
    _, _, gr, mus, dmu, r, v = _accelerations(t, y[0], y[1], y[2], y[3], p)
    if r == 0.0:
        r = math.sqrt(y[0] * y[0] + y[1] * y[1])
    return r, gr, mus, dmu, v


@njit(cache=True)
def divergence(t, y, p):
    """Divergence of the vector field: ``−4ζ − H(r−1) β (1 − 1/r) r μ'(v_rel)`` (MODEL.md §4)."""
    _, _, gr, _, dmu, r, _ = _accelerations(t, y[0], y[1], y[2], y[3], p)
    return -4.0 * p[P_ZETA] - p[P_BETA] * gr * r * dmu


# ---------------------------------------------------------------- test oracles


def rhs_reference(t: float, y, params) -> np.ndarray:
    """Pure-NumPy twin of :func:`rub_rhs` from a :class:`~rotorrub.parameters.RotorParameters`."""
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
        my = -params.beta * (1 - 1 / r) * (yy + mus * x)
        mx = -params.beta * (1 - 1 / r) * (x - mus * yy)
    ay = params.Jp * thd * u - 2 * params.zeta * w - yy + me * (thd**2 * math.cos(th) + thdd * math.sin(th)) + my
    ax = -params.Jp * thd * w - 2 * params.zeta * u - x + me * (thdd * math.cos(th) - thd**2 * math.sin(th)) + mx + params.m * params.g
    return np.array([u, w, ax, ay])


def rhs_complex(t: float, y, params) -> np.ndarray:
    """The complex form of MODEL.md §3, ``Z = φy − iφx``, returned as ``(φx', φy', φx'', φy'')``::

        Z'' = −(2ζ − i Jp θ') Z' − Z + m e (θ'² − i θ'') e^{iθ} − i m g
              − β H(r−1)(1 − 1/r)(1 + i μs) Z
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
        zdd -= params.beta * (1 - 1 / r) * (1 + 1j * mus) * z
    return np.array([u, w, -zdd.imag, zdd.real])
