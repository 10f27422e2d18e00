"""The terms of the overhung rub rotor's equations of motion (docs/model.md §2), as Numba kernels.

The spin angle and the unbalance phasor (:func:`spin`, :func:`sincos`: one
shared argument reduction and two short polynomials, fdlibm's kernels, twice the
throughput of ``math.cos`` plus ``math.sin`` and within 1.2e-16 of them), the
packed parameters (:func:`_unpack`), the contact damping
(:func:`_damping_coefficient`, docs/units.md "Contact damping"), the friction
law's regions and branches (:func:`_friction_mode`, :func:`_friction_branch`:
``MODE_FREE``, ``MODE_SLIP_NEG``, ``MODE_BAND``, ``MODE_SLIP_POS``) and the
accelerations of one branch (:func:`_branch_accelerations`). The vector field
is :mod:`rotorrub.model.field`; its linearisation :mod:`rotorrub.model.tangent`.
"""

from __future__ import annotations

import math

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
