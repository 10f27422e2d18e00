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
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
from numba import njit

from .friction import RAMP, TANH
from .parameters import P_BETA, P_E, P_G, P_JP, P_LAW, P_M, P_MU, P_R, P_RATE, P_SPEED, P_VMIN, P_ZETA
from .parameters import P_ZETA_HC, P_ZETA_S

MODE_TRUE = -1  # the mode argument that asks a branch function for the state's own branch
MODE_FREE = 0
MODE_SLIP_NEG = 1
MODE_BAND = 2
MODE_SLIP_POS = 3

# π/2 in three parts (33 + 33 + 53 bits, fdlibm's __ieee754_rem_pio2): q·PIO2_1 and
# q·PIO2_2 are exact for |q| < 2^20, i.e. |θ| < 1.6e6.
_INV_PIO2 = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00
_PIO2_2 = 6.07710050630396597660e-11
_PIO2_3 = 2.02226624871116645580e-21
# fdlibm __kernel_sin / __kernel_cos minimax coefficients on [−π/4, π/4]
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


@njit(cache=True, error_model="numpy", inline="always")
def sincos(x):
    """``(sin x, cos x)`` with one argument reduction (absolute error ≤ 1.2e-16 for |x| < 1e6)."""
    q = math.floor(x * _INV_PIO2 + 0.5)
    r = ((x - q * _PIO2_1) - q * _PIO2_2) - q * _PIO2_3
    z = r * r
    s = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    hz = 0.5 * z
    w = 1.0 - hz
    c = w + (((1.0 - w) - hz) + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6))))))
    # quadrant q mod 4 → (s, c), (c, −s), (−s, −c), (−c, s); written without
    # branches that return, so Numba's reference-count pruning still applies
    quadrant = int(q) & 3
    swap = (quadrant & 1) == 1
    sin_x = c if swap else s
    cos_x = s if swap else c
    if quadrant & 2:
        sin_x = -sin_x
    if (quadrant + 1) & 2:
        cos_x = -cos_x
    return sin_x, cos_x


@njit(cache=True, error_model="numpy", inline="always")
def spin(t, p):
    """``(θ, θ', θ'')`` of the linear speed law at time ``t``."""
    rate = p[P_RATE]
    return p[P_SPEED] * t + 0.5 * rate * t * t, p[P_SPEED] + rate * t, rate


# The kernels below read the parameter record once into a tuple of scalars
# (:func:`_unpack`) and pass that to their helpers: arrays handed to inlined
# helpers with branches keep Numba's reference counting alive (see "Speed"
# above; the compiled IR of rub_rhs, rub_branch_rhs, rub_switching,
# rub_tangent_rhs and rub_tangent_branch_rhs holds no NRT_incref).


@njit(cache=True, error_model="numpy", inline="always")
def _unpack(p):
    """The parameter record as a tuple of scalars (``law`` as an int)."""
    return (
        p[P_M], p[P_JP], p[P_BETA], p[P_E], p[P_MU], p[P_ZETA],
        p[P_G], p[P_R], p[P_VMIN], int(p[P_LAW]), p[P_SPEED], p[P_RATE],
        p[P_ZETA_S], p[P_ZETA_HC],
    )


@njit(cache=True, error_model="numpy", inline="always")
def _damping_coefficient(r, zs, zhc):
    """``2(ζs + ζhc (r − 1))``: the normal damping force per unit radial speed (docs/units.md)."""
    return 2.0 * (zs + zhc * (r - 1.0))


@njit(cache=True, error_model="numpy", inline="always")
def _damping_share(x, y, u, w, r, zs, zhc):
    """``N_d / r`` with ``N_d = 2(ζs + ζhc (r − 1)) r'``, ``r' = (φx φx' + φy φy')/r``."""
    return _damping_coefficient(r, zs, zhc) * (x * u + y * w) / (r * r)


@njit(cache=True, error_model="numpy", inline="always")
def _has_band(mu0, law):
    """Whether the friction law has kinks at ``|v| = v_min`` (ramp law, μ0 > 0)."""
    return (mu0 != 0.0) & (law == RAMP)


@njit(cache=True, error_model="numpy", inline="always")
def _friction_mode(v, mu0, law, vmin):
    """The contact mode of slip speed ``v`` (``MODE_BAND`` for the smooth laws)."""
    mode = MODE_BAND
    if _has_band(mu0, law):
        if v >= vmin:
            mode = MODE_SLIP_POS
        elif v <= -vmin:
            mode = MODE_SLIP_NEG
    return mode


@njit(cache=True, error_model="numpy", inline="always")
def _friction_branch(v, mu0, law, vmin, branch):
    """``(μ, dμ/dv)`` of one contact branch; equals :func:`rotorrub.model.friction.friction_coefficient` in its own region."""
    mu = 0.0
    dmu = 0.0
    if mu0 != 0.0:
        if law == TANH:
            # friction_coefficient's expressions, inlined (a call here costs the
            # reference-count pruning of the caller, see above)
            th = math.tanh(v / vmin)
            mu = mu0 * th
            dmu = mu0 * (1.0 - th * th) / vmin
        elif branch == MODE_SLIP_POS:
            mu = mu0
        elif branch == MODE_SLIP_NEG:
            mu = -mu0
        else:
            mu = mu0 * v / vmin
            dmu = mu0 / vmin
    return mu, dmu


@njit(cache=True, error_model="numpy", inline="always")
def _branch_accelerations(t, x, y, u, w, q, mode):
    """Accelerations of branch ``mode`` (``MODE_TRUE``: the state's own branch); ``q`` from :func:`_unpack`.

    Returns ``(φx'', φy'', g, μs, μ'(v_rel), r, v_rel, contact, region, θ')``: ``g = 1 − 1/r``
    on contact branches (negative on their extension into ``r < 1``), 0 on the free
    one; ``contact`` says whether the contact Jacobian applies; ``region`` is the
    mode of the state's own region. ``r`` and ``v_rel`` are 0 when not needed.
    """
    m, jp0, beta, e, mu0, zeta, grav, R, vmin, law, speed, rate, zs, zhc = q
    th = speed * t + 0.5 * rate * t * t
    thd = speed + rate * t
    s, c = sincos(th)
    me = m * e
    jp = jp0 * thd
    z2 = 2.0 * zeta
    ax = -jp * w - z2 * u - x + me * (rate * c - thd * thd * s) + m * grav
    ay = jp * u - z2 * w - y + me * (thd * thd * c + rate * s)
    r2 = x * x + y * y
    gr = 0.0
    mus = 0.0
    dmu = 0.0
    r = 0.0
    v = 0.0
    region = MODE_FREE
    contact = False
    if (r2 > 1.0) | (mode > MODE_FREE):
        r = math.sqrt(r2)
        v = R * thd + (x * w - y * u) / r
        damped = (zs != 0.0) | (zhc != 0.0)
        bd = 0.0
        if damped:
            bd = _damping_share(x, y, u, w, r, zs, zhc)
        if r2 > 1.0:
            region = _friction_mode(v, mu0, law, vmin)
            if damped:
                # the stator only pushes: no contact where N = β(r − 1) + N_d <= 0
                if beta * (r - 1.0) + bd * r <= 0.0:
                    region = MODE_FREE
        branch = region if mode < 0 else mode
        if branch > MODE_FREE:
            gr = 1.0 - 1.0 / r
            # the field itself keeps the free Jacobian where r rounds to 1 (g = 0)
            contact = (mode >= 0) | (gr > 0.0)
            mus, dmu = _friction_branch(v, mu0, law, vmin, branch)
            bg = beta * gr
            ax -= bg * (x - mus * y)
            ay -= bg * (y + mus * x)
            if damped:  # added apart, so that undamped arithmetic is unchanged to the bit
                ax -= bd * (x - mus * y)
                ay -= bd * (y + mus * x)
    return ax, ay, gr, mus, dmu, r, v, contact, region, thd


@njit(cache=True, error_model="numpy", inline="always")
def _accelerations(t, x, y, u, w, p):
    """``(φx'', φy'', g(r), μs, μ'(v_rel), r, v_rel)`` at one state; g = 1 − 1/r in contact, 0 out."""
    ax, ay, gr, mus, dmu, r, v, _, _, _ = _branch_accelerations(t, x, y, u, w, _unpack(p), MODE_TRUE)
    return ax, ay, gr, mus, dmu, r, v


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
def contact_state(t, y, p):
    """``(r, g(r), μs, dμ/dv, v_rel)`` at one state (``g = μs = 0`` out of contact)."""
    _, _, gr, mus, dmu, r, v = _accelerations(t, y[0], y[1], y[2], y[3], p)
    if r == 0.0:
        r = math.sqrt(y[0] * y[0] + y[1] * y[1])
    return r, gr, mus, dmu, v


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
