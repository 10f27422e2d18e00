"""The rub model in the frame that turns with the spin (docs/continuation.md §1), as Numba kernels.

At constant speed ``θ = Ω τ`` and without gravity (ĝ = 0) the model of
docs/model.md §3 is invariant under rotations, so ``W = Z e^{−iθ}`` (``Z = φy − iφx``)
obeys the autonomous equation

    W'' + (2ζ + i(2 − Jp)Ω) W' + (1 − (1 − Jp)Ω² + 2iζΩ) W = m e Ω² − β H(r−1)(1 − 1/r)(1 + i μs) W
    r = |W|,   v_rel = R Ω + Ω r + Im(W̄ W')/r

The real state is ``s = (qx, qy, qx', qy')`` with ``W = qy − i qx`` (the same
convention as ``Z = φy − iφx``): the rotating coordinates are the fixed ones
turned back by θ, ``(φx, φy) = Rot(θ)(qx, qy)``. In components, with
``κ = (2 − Jp)Ω``, ``k0 = 1 − (1 − Jp)Ω²``, ``c = 2ζΩ``, ``g = 1 − 1/r``::

    qx'' = −k0 qx + c qy − 2ζ qx' + κ qy' − β H g (qx − μs qy)
    qy'' = −c qx − k0 qy − κ qx' − 2ζ qy' − β H g (qy + μs qx) + m e Ω²

Synchronous whirl (no contact, or synchronous full annular rub) is an
equilibrium of this field; a backward whirl in full annular rub is a periodic
orbit. The kernels follow :mod:`rotorrub.model.field`: they read the packed
parameter record (``P_*`` indices; ``P_SPEED`` is Ω, ``P_G`` and ``P_RATE``
must be 0, checked at the boundary by :func:`check_rotating`), write into
caller buffers, and the field is piecewise smooth with the same four regions
(``MODE_FREE``, ``MODE_SLIP_NEG``, ``MODE_BAND``, ``MODE_SLIP_POS``), with
its own slip speed. :func:`rotating_rhs` and :func:`rotating_tangent_rhs` are
registered with the integrator as piecewise fields, so that
:func:`rotorrub.solver.integrator.integrate` steps them region by region.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# the regions and the friction of a contact branch are the fixed frame's (the slip speed is not)
from ..model.field import MODE_BAND, MODE_FREE, MODE_SLIP_NEG, MODE_SLIP_POS
from ..model.field import _friction_branch as _friction
from ..model.friction import TANH
from ..model.parameters import P_BETA, P_E, P_JP, P_LAW, P_M, P_MU, P_R, P_SPEED, P_VMIN, P_ZETA
from ..model.parameters import ParameterError, RotorParameters
from ..solver.integrator import MODE_TRUE, register_piecewise



@njit(cache=True, error_model="numpy", inline="always")
def _region(r2, v, mu0, law, vmin):
    """The region of a state: free inside the clearance, else its friction mode (band for smooth laws)."""
    region = MODE_FREE
    if r2 > 1.0:
        region = MODE_BAND
        if law != TANH:  # also at μ0 = 0, so that a branch continued in μ0 starts on the right side
            if v >= vmin:
                region = MODE_SLIP_POS
            elif v <= -vmin:
                region = MODE_SLIP_NEG
    return region


@njit(cache=True, error_model="numpy", inline="always")
def _evaluate(x, y, u, w, p, mode):
    """Accelerations and the Jacobian rows of branch ``mode`` (``MODE_TRUE``: the state's own).

    Returns ``(qx'', qy'', region, j20, j21, j22, j23, j30, j31, j32, j33)``.
    """
    m, jp, beta, e, mu0, zeta = p[P_M], p[P_JP], p[P_BETA], p[P_E], p[P_MU], p[P_ZETA]
    R, vmin, law, om = p[P_R], p[P_VMIN], int(p[P_LAW]), p[P_SPEED]
    kappa = (2.0 - jp) * om
    k0 = 1.0 - (1.0 - jp) * om * om
    c = 2.0 * zeta * om
    z2 = 2.0 * zeta
    ax = -k0 * x + c * y - z2 * u + kappa * w
    ay = -c * x - k0 * y - kappa * u - z2 * w + m * e * om * om
    j20, j21, j22, j23 = -k0, c, -z2, kappa
    j30, j31, j32, j33 = -c, -k0, -kappa, -z2
    r2 = x * x + y * y
    region = MODE_FREE
    if (r2 > 1.0) | (mode > MODE_FREE):
        r = math.sqrt(r2)
        inv_r = 1.0 / r
        cross = x * w - y * u
        v = R * om + om * r + cross * inv_r
        region = _region(r2, v, mu0, law, vmin)
        branch = region if mode < 0 else mode
        if branch > MODE_FREE:
            gr = 1.0 - inv_r
            mus, dmu = _friction(v, mu0, law, vmin, branch)
            fx = x - mus * y
            fy = y + mus * x
            bg = beta * gr
            ax -= bg * fx
            ay -= bg * fy
            dg = inv_r * inv_r  # g'(r)
            rx = x * inv_r
            ry = y * inv_r
            c3 = cross * inv_r * inv_r * inv_r
            vx = w * inv_r - c3 * x + om * rx
            vy = -u * inv_r - c3 * y + om * ry
            vu = -y * inv_r
            vw = x * inv_r
            j20 -= beta * (dg * rx * fx + gr * (1.0 - dmu * vx * y))
            j21 -= beta * (dg * ry * fx + gr * (-mus - dmu * vy * y))
            j22 += bg * dmu * vu * y
            j23 += bg * dmu * vw * y
            j30 -= beta * (dg * rx * fy + gr * (mus + dmu * vx * x))
            j31 -= beta * (dg * ry * fy + gr * (1.0 + dmu * vy * x))
            j32 -= bg * dmu * vu * x
            j33 -= bg * dmu * vw * x
    return ax, ay, region, j20, j21, j22, j23, j30, j31, j32, j33


@njit(cache=True, error_model="numpy", inline="always")
def rotating_branch_rhs(t, s, p, mode, dsdt):
    """Branch ``mode`` of the rotating-frame field into ``dsdt``; return the state's own region."""
    out = _evaluate(s[0], s[1], s[2], s[3], p, mode)
    dsdt[0] = s[2]
    dsdt[1] = s[3]
    dsdt[2] = out[0]
    dsdt[3] = out[1]
    return out[2]


@njit(cache=True, error_model="numpy", inline="always")
def rotating_rhs(t, s, p, dsdt):
    """The rotating-frame field ``s' = f(s)`` (module docstring); ``t`` is not used (autonomous)."""
    rotating_branch_rhs(t, s, p, MODE_TRUE, dsdt)


@njit(cache=True, error_model="numpy")
def rotating_branch_jacobian(s, p, mode, jac):
    """The analytic Jacobian ``∂f/∂s`` (4×4) of branch ``mode`` into ``jac``; return the state's region."""
    out = _evaluate(s[0], s[1], s[2], s[3], p, mode)
    jac[:, :] = 0.0
    jac[0, 2] = 1.0
    jac[1, 3] = 1.0
    jac[2, 0], jac[2, 1], jac[2, 2], jac[2, 3] = out[3], out[4], out[5], out[6]
    jac[3, 0], jac[3, 1], jac[3, 2], jac[3, 3] = out[7], out[8], out[9], out[10]
    return out[2]


@njit(cache=True, error_model="numpy")
def rotating_switching(t, s, p, mode):
    """Continuous, ``≥ 0`` in region ``mode`` and ``< 0`` outside (the model's switching function, rotating slip)."""
    x, y, u, w = s[0], s[1], s[2], s[3]
    mu0, vmin, law, R, om = p[P_MU], p[P_VMIN], int(p[P_LAW]), p[P_R], p[P_SPEED]
    r2 = x * x + y * y
    g = r2 - 1.0
    if mode == MODE_FREE:
        g = -g
    elif law != TANH:
        r = math.sqrt(r2)
        v = R * om + om * r + (x * w - y * u) / r
        if mode == MODE_SLIP_POS:
            g = min(g, v - vmin)
        elif mode == MODE_SLIP_NEG:
            g = min(g, -vmin - v)
        else:
            g = min(g, vmin - v, v + vmin)
    return g


@njit(cache=True, error_model="numpy", inline="always")
def rotating_tangent_branch_rhs(t, s, p, mode, dsdt):
    """Branch ``mode`` of the 20-state tangent system ``(f(s), J(s) Φ)``, ``Φ`` column-major in ``s[4:]``."""
    out = _evaluate(s[0], s[1], s[2], s[3], p, mode)
    dsdt[0] = s[2]
    dsdt[1] = s[3]
    dsdt[2] = out[0]
    dsdt[3] = out[1]
    j20, j21, j22, j23, j30, j31, j32, j33 = out[3], out[4], out[5], out[6], out[7], out[8], out[9], out[10]
    for b in range(4, 20, 4):
        w0, w1, w2, w3 = s[b], s[b + 1], s[b + 2], s[b + 3]
        dsdt[b] = w2
        dsdt[b + 1] = w3
        dsdt[b + 2] = j20 * w0 + j21 * w1 + j22 * w2 + j23 * w3
        dsdt[b + 3] = j30 * w0 + j31 * w1 + j32 * w2 + j33 * w3
    return out[2]


@njit(cache=True, error_model="numpy", inline="always")
def rotating_tangent_rhs(t, s, p, dsdt):
    """The 20-state tangent system of the rotating-frame field (monodromy matrices)."""
    rotating_tangent_branch_rhs(t, s, p, MODE_TRUE, dsdt)


register_piecewise(rotating_rhs, rotating_branch_rhs, rotating_switching)
register_piecewise(rotating_tangent_rhs, rotating_tangent_branch_rhs, rotating_switching)


# ---------------------------------------------------------------- boundary and transforms


def check_rotating(params: RotorParameters) -> None:
    """Refuse a model that is not rotation invariant (the rotating frame needs ĝ = 0 and constant speed)."""
    if params.g != 0.0:
        raise ParameterError("g", f"got {params.g!r}; allowed: 0 (the rotating frame needs a rotation-invariant model)")
    if params.speed_rate != 0.0:
        raise ParameterError(
            "speed_rate", f"got {params.speed_rate!r}; allowed: 0 (the rotating frame needs a constant speed)"
        )


def slip_speed(s, speed: float, R: float) -> float:
    """``v_rel = R Ω + Ω r + (qx qy' − qy qx')/r`` of a rotating-frame state (docs/model.md §2 in the rotating frame)."""
    x, y, u, w = (float(v) for v in s[:4])
    r = math.hypot(x, y)
    return R * speed + speed * r + (x * w - y * u) / r if r > 0 else R * speed


def to_fixed(t, s, speed: float) -> np.ndarray:
    """Fixed-frame states ``(φx, φy, φx', φy')`` of rotating states ``s`` at times ``t`` (θ = Ω t).

    ``φ = Rot(θ) q`` and ``φ' = Rot(θ)(q' + Ω J q)`` with ``J q = (−qy, qx)``.
    """
    t = np.asarray(t, dtype=float)
    s = np.asarray(s, dtype=float)
    th = speed * t
    c, sn = np.cos(th), np.sin(th)
    qx, qy, ux, uy = s[..., 0], s[..., 1], s[..., 2] - speed * s[..., 1], s[..., 3] + speed * s[..., 0]
    return np.stack([c * qx - sn * qy, sn * qx + c * qy, c * ux - sn * uy, sn * ux + c * uy], axis=-1)


def to_rotating(t, y, speed: float) -> np.ndarray:
    """Rotating-frame states of fixed-frame states ``y`` at times ``t`` (the inverse of :func:`to_fixed`)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    th = speed * t
    c, sn = np.cos(th), np.sin(th)
    qx = c * y[..., 0] + sn * y[..., 1]
    qy = -sn * y[..., 0] + c * y[..., 1]
    ux = c * y[..., 2] + sn * y[..., 3]
    uy = -sn * y[..., 2] + c * y[..., 3]
    return np.stack([qx, qy, ux + speed * qy, uy - speed * qx], axis=-1)



def _warm_rotating() -> None:
    """The rotating-frame field (the ``rotating`` family): its integrator, and the calls Newton steps make."""
    from ..solver.warmup import integrate_once, tiny_record

    integrate_once(rotating_rhs, 4)
    p = tiny_record()
    s, out = np.zeros(4), np.zeros(4)
    rotating_rhs(0.0, s, p, out)  # the equilibria's Newton steps call the field from Python
    rotating_branch_rhs(0.0, s, p, -1, out)
    rotating_branch_jacobian(s, p, -1, np.zeros((4, 4)))
    rotating_switching(0.0, s, p, 0)


def _warm_rotating_tangent() -> None:
    """The rotating frame's tangent system (the ``rotating_tangent`` family)."""
    from ..solver.warmup import integrate_once

    integrate_once(rotating_tangent_rhs, 20)


def _declare_kernels() -> None:
    from ..solver.warmup import register_family

    register_family("rotating", "the rotating-frame field: whirl orbits of branch --from orbit",
                    "rotorrub.continuation.frame:_warm_rotating", weight=10.0)
    register_family("rotating_tangent", "the rotating frame's tangent system: stability of whirl orbits",
                    "rotorrub.continuation.frame:_warm_rotating_tangent", weight=20.0)


_declare_kernels()  # the kernel families of this room (rotorrub.solver.warmup)

__all__ = [
    "MODE_FREE", "MODE_SLIP_NEG", "MODE_BAND", "MODE_SLIP_POS",
    "rotating_rhs", "rotating_branch_rhs", "rotating_branch_jacobian", "rotating_switching",
    "rotating_tangent_rhs", "rotating_tangent_branch_rhs", "check_rotating", "slip_speed", "to_fixed", "to_rotating",
]
