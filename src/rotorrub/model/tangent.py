"""The linearisation of the overhung rub rotor's field (docs/model.md §4), as Numba kernels.

* :func:`rub_jacobian` — the analytic Jacobian ``J = ∂f/∂y``;
* :func:`rub_tangent_rhs` / :func:`rub_tangent_branch_rhs` — the 20-state system
  of the field and its variational equations ``W' = J(y) W`` (``W`` 4×4, stored
  column by column in ``y[4:20]``), for Lyapunov exponents;
* :func:`divergence`, :func:`contact_damping_divergence` — the trace of ``J``;
  :func:`rub_tangent_divergence_rhs` / ``_branch_rhs`` — the 21-state system that
  integrates it along;
* :func:`contact_saltation` — the saltation matrix of the tangent map where the
  linear contact damping's force jumps at onset.

The field itself and its piecewise declaration are :mod:`rotorrub.model.field`;
the terms both use, :mod:`rotorrub.model.forces`.
"""

from __future__ import annotations

import math

from numba import njit

from .forces import (MODE_FREE, MODE_TRUE, _branch_accelerations, _damping_coefficient, _damping_share,
                     _friction_branch, _friction_mode, _unpack)
from .parameters import P_ZETA_S

@njit(cache=True, error_model="numpy", inline="always")
def _jacobian_rows(x, y, u, w, q, thd, gr, mus, dmu, r, v, contact):
    """The two nontrivial rows of ``J`` (rows of φx'' and φy'') as 8 numbers."""
    beta, zeta = q[2], q[5]
    jp = q[1] * thd
    z2 = 2.0 * zeta
    j20, j21, j22, j23 = -1.0, 0.0, -z2, -jp
    j30, j31, j32, j33 = 0.0, -1.0, jp, -z2
    if contact:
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
        zs, zhc = q[12], q[13]
        if (zs != 0.0) | (zhc != 0.0):
            # damping share B_d = c(r) s / r² of N/r, c = 2(ζs + ζhc(r − 1)), s = x u + y w
            cr = _damping_coefficient(r, zs, zhc)
            s = x * u + y * w
            inv_r2 = inv_r * inv_r
            bd = cr * s * inv_r2
            dbx = 2.0 * zhc * rx * s * inv_r2 + cr * (u - 2.0 * s * x * inv_r2) * inv_r2
            dby = 2.0 * zhc * ry * s * inv_r2 + cr * (w - 2.0 * s * y * inv_r2) * inv_r2
            dbu = cr * x * inv_r2
            dbw = cr * y * inv_r2
            j20 -= dbx * fx + bd * (1.0 - dmu * vx * y)
            j21 -= dby * fx + bd * (-mus - dmu * vy * y)
            j22 -= dbu * fx - bd * dmu * vu * y
            j23 -= dbw * fx - bd * dmu * vw * y
            j30 -= dbx * fy + bd * (mus + dmu * vx * x)
            j31 -= dby * fy + bd * (1.0 + dmu * vy * x)
            j32 -= dbu * fy + bd * dmu * vu * x
            j33 -= dbw * fy + bd * dmu * vw * x
    return j20, j21, j22, j23, j30, j31, j32, j33


@njit(cache=True, error_model="numpy")
def rub_jacobian(t, y, p, jac):
    """Write the analytic Jacobian ``∂f/∂y`` (4×4) into ``jac``.

    It jumps at ``r = 1``. The purely elastic contact force does not, so no
    saltation matrix is needed in the variational equations (docs/model.md §4); with
    linear contact damping (``ζs > 0``) the force jumps at contact onset and the
    tangent map needs :func:`contact_saltation` there (docs/units.md).
    """
    x, yy, u, w = y[0], y[1], y[2], y[3]
    q = _unpack(p)
    _, _, gr, mus, dmu, r, v, contact, _, thd = _branch_accelerations(t, x, yy, u, w, q, MODE_TRUE)
    rows = _jacobian_rows(x, yy, u, w, q, thd, gr, mus, dmu, r, v, contact)
    jac[:, :] = 0.0
    jac[0, 2] = 1.0
    jac[1, 3] = 1.0
    for k in range(4):
        jac[2, k] = rows[k]
        jac[3, k] = rows[4 + k]


@njit(cache=True, error_model="numpy", inline="always")
def _tangent(t, y, p, mode, dydt):
    x, yy, u, w = y[0], y[1], y[2], y[3]
    q = _unpack(p)
    ax, ay, gr, mus, dmu, r, v, contact, region, thd = _branch_accelerations(t, x, yy, u, w, q, mode)
    j20, j21, j22, j23, j30, j31, j32, j33 = _jacobian_rows(x, yy, u, w, q, thd, gr, mus, dmu, r, v, contact)
    dydt[0] = u
    dydt[1] = w
    dydt[2] = ax
    dydt[3] = ay
    for b in range(4, 20, 4):
        w0, w1, w2, w3 = y[b], y[b + 1], y[b + 2], y[b + 3]
        dydt[b] = w2
        dydt[b + 1] = w3
        dydt[b + 2] = j20 * w0 + j21 * w1 + j22 * w2 + j23 * w3
        dydt[b + 3] = j30 * w0 + j31 * w1 + j32 * w2 + j33 * w3
    return region


@njit(cache=True, error_model="numpy")
def rub_tangent_rhs(t, y, p, dydt):
    """Write the 20-state vector field: ``f(y)`` and ``W' = J W`` (``W`` column-major in ``y[4:]``)."""
    _tangent(t, y, p, MODE_TRUE, dydt)


@njit(cache=True, error_model="numpy")
def rub_tangent_branch_rhs(t, y, p, mode, dydt):
    """Branch ``mode`` of the 20-state tangent system; return the state's own mode."""
    return _tangent(t, y, p, mode, dydt)


@njit(cache=True, error_model="numpy")
def divergence(t, y, p):
    """Divergence of the vector field: ``−4ζ − H(r−1) β (1 − 1/r) r μ'(v_rel)`` (docs/model.md §4).

    With contact damping, in contact: ``−4ζ − N μ'(v_rel) − 2(ζs + ζhc (r − 1))``,
    ``N = β(r − 1) + N_d`` the total normal force (docs/units.md).
    """
    x, yy, u, w = y[0], y[1], y[2], y[3]
    q = _unpack(p)
    _, _, gr, _, dmu, r, _, _, _, _ = _branch_accelerations(t, x, yy, u, w, q, MODE_TRUE)
    out = -4.0 * q[5] - q[2] * gr * r * dmu
    if (q[12] != 0.0) | (q[13] != 0.0):  # added apart: undamped arithmetic unchanged to the bit
        out += _damping_divergence(t, x, yy, u, w, q, MODE_TRUE)
    return out


@njit(cache=True, error_model="numpy", inline="always")
def _damping_divergence(t, x, y, u, w, q, mode):
    """:func:`contact_damping_divergence` on scalars and the :func:`_unpack` tuple."""
    zs, zhc = q[12], q[13]
    out = 0.0
    if (zs != 0.0) | (zhc != 0.0):
        _, _, _, _, dmu, r, _, _, region, _ = _branch_accelerations(t, x, y, u, w, q, mode)
        branch = region if mode < 0 else mode
        if branch > MODE_FREE:
            out = -_damping_share(x, y, u, w, r, zs, zhc) * r * dmu - _damping_coefficient(r, zs, zhc)
    return out


@njit(cache=True, error_model="numpy", inline="always")
def contact_damping_divergence(t, y, p, mode):
    """The contact damping's share of ``∇·f`` on branch ``mode`` (−1: the state's own region).

    ``−N_d μ'(v_rel) − 2(ζs + ζhc (r − 1))`` on contact branches, 0 on the free
    one and whenever ``ζs = ζhc = 0``.
    """
    x, yy, u, w = y[0], y[1], y[2], y[3]
    return _damping_divergence(t, x, yy, u, w, _unpack(p), mode)


@njit(cache=True, error_model="numpy")
def contact_saltation(t, y, p, S):
    """Write the saltation matrix of contact onset at ``r = 1`` (free → contact) into ``S`` (4×4).

    With linear contact damping the normal force jumps there from 0 to
    ``N_d = 2ζs r'``, so the field jumps by ``Δf = (0, 0, −N_d/r (φx − μs φy),
    −N_d/r (φy + μs φx))`` and a perturbation of the state before the crossing
    maps to one after it by (Aizerman & Gantmacher; Leine & Nijmeijer 2004, §7)::

        S = I + Δf ∇hᵀ / (∇h · f⁻),   h = r² − 1,  ∇h = (2φx, 2φy, 0, 0)

    ``∇h · f⁻ = 2 r r'`` cancels the ``r'`` of ``N_d``: ``S`` stays finite at
    grazing. ``S = I`` when ``ζs = 0`` (the force is continuous: elastic and
    Hunt–Crossley contact) and at exit (which happens where ``N = 0``).
    """
    S[:, :] = 0.0
    for k in range(4):
        S[k, k] = 1.0
    zs = p[P_ZETA_S]
    if zs != 0.0:
        q = _unpack(p)
        x, yy, u, w = y[0], y[1], y[2], y[3]
        r2 = x * x + yy * yy
        # the friction coefficient of the contact branch the crossing enters
        thd = q[10] + q[11] * t
        r = math.sqrt(r2)
        v = q[7] * thd + (x * w - yy * u) / r
        mode = _friction_mode(v, q[4], q[9], q[8])
        mus, _ = _friction_branch(v, q[4], q[9], q[8], mode)
        k = 2.0 * zs / r2  # Δa = −(2ζs s/r²) f and ∇h·f⁻ = 2s, s = φx φx' + φy φy'
        fx = x - mus * yy
        fy = yy + mus * x
        S[2, 0] -= k * fx * x
        S[2, 1] -= k * fx * yy
        S[3, 0] -= k * fy * x
        S[3, 1] -= k * fy * yy


# ------------------------------------------------- the tangent system with its divergence (21 states)


@njit(cache=True, error_model="numpy", inline="always")
def _branch_trace(t, y, p, mode):
    """``tr J`` of branch ``mode``: ``J[2,2] + J[3,3]`` of :func:`_jacobian_rows` (``J[0,0] = J[1,1] = 0``).

    In the state's own region (``mode = MODE_TRUE``) it equals :func:`divergence`,
    ``−4ζ − H(r−1) β (1 − 1/r) r μ'(v_rel)`` (docs/model.md §4): the rows give
    ``−4ζ − β g μ' (y²/r + x²/r)``.
    """
    x, yy, u, w = y[0], y[1], y[2], y[3]
    q = _unpack(p)
    _, _, gr, mus, dmu, r, v, contact, _, thd = _branch_accelerations(t, x, yy, u, w, q, mode)
    rows = _jacobian_rows(x, yy, u, w, q, thd, gr, mus, dmu, r, v, contact)
    return rows[2] + rows[7]


@njit(cache=True, error_model="numpy")
def rub_tangent_divergence_rhs(t, y, p, dydt):
    """The 21-state system: :func:`rub_tangent_rhs` in ``y[:20]`` and ``D' = ∇·f = tr J`` in ``y[20]``.

    ``D`` is the running integral of the divergence along the trajectory (the
    logarithm of the phase-volume contraction, Liouville's formula; docs/model.md §4),
    from the same Jacobian rows as the tangent system: one field, not a copy.
    """
    _tangent(t, y, p, MODE_TRUE, dydt)
    dydt[20] = _branch_trace(t, y, p, MODE_TRUE)


@njit(cache=True, error_model="numpy")
def rub_tangent_divergence_branch_rhs(t, y, p, mode, dydt):
    """Branch ``mode`` of :func:`rub_tangent_divergence_rhs`; return the state's own mode."""
    region = _tangent(t, y, p, mode, dydt)
    dydt[20] = _branch_trace(t, y, p, mode)
    return region
