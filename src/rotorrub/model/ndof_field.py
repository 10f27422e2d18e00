"""Kernels of the N-DOF rotor (docs/ndof.md §1), generic in the number of coordinates, as Numba functions.

The equations, in the model's units (length: the first contact's clearance,
time: ``1/ω1`` of the lowest kept mode; :mod:`rotorrub.model.ndof`), in the
mass-normalised modal coordinates ``q`` (``m`` of them; all of them when no
truncation is asked for, an exact change of coordinates)::

    q'' + (C + θ' G) q' + K q = θ'² (u_c cos θ + u_s sin θ) + θ'' (u_c sin θ − u_s cos θ) + g
                                + Σ_c (P_x,c F_x,c + P_y,c F_y,c)
    m_s,c s_c'' + c_s,c s_c' + k_s,c s_c = −F_c            (a stator of its own, 2 dofs)

with ``θ = Ω t + Ω̇ t²/2``. Contact ``c`` sees the rotor at ``(x, y) = (P_x·q, P_y·q)``
(``P`` the rows of the scaled mode shapes at its two translation dofs),
relative to its stator centre ``d = (x − o_x − s_x, y − o_y − s_y)``,
``r = |d|``, penetration ``p = r − δ``::

    N  = N_e(p) (1 + α r') + c r',   N_e = k p (linear) or k p |p|^(e−1) (Hertz)
    v  = R θ' + (d_x d_y' − d_y d_x') / r              (slip of the rotor surface)
    F  = −(N / r) (d_x − μs d_y, d_y + μs d_x),        μs = μ(v)  (docs/model.md §2, §3.2)

in contact (``r > δ`` and ``N > 0``: the stator only pushes), 0 out of it.
This is docs/model.md §2 for one contact written in the disc-centre plane
``(X, Y) = (φy, −φx)``: friction opposes the slip of the rotor surface.

Regions, per contact, are the overhung rotor's (:mod:`rotorrub.model.field`):
free 0, slip− 1, band 2, slip+ 3; the mode of the whole field is
``Σ_c mode_c 4^c`` and its switching function the minimum over the contacts
of each contact's :func:`rotorrub.model.field.rub_switching`-like function.

The parameter record ``p`` (built by :func:`rotorrub.model.ndof.NDofRotor.pack`)
holds a header (``H_*``), the dense ``m × m`` matrices ``K, C, G`` (row-major),
the forcing vectors ``u_c, u_s, g`` and one block per contact (``C_*`` then
``P_x``, ``P_y``). The kernels allocate nothing and cost ``O(m²)`` an
evaluation (the tangent system ``O(m³)``); the state is
``y = (q, q', then per contact with a stator: s_x, s_y, s_x', s_y')``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .field import MODE_BAND, MODE_FREE, MODE_SLIP_NEG, MODE_SLIP_POS, PiecewiseField, sincos
# the overhung model's friction regions and branches, one contact at a time (docs/model.md §2)
from .field import _friction_branch as _friction, _friction_mode as _friction_region
from .friction import RAMP

# header of the record
H_SPEED, H_RATE, H_M, H_NC, H_NS, H_OFF_K, H_OFF_C, H_OFF_G = range(8)
H_OFF_UC, H_OFF_US, H_OFF_GRAV, H_OFF_CONTACTS, H_STRIDE, H_TRACE_C, H_TRACE_G = range(8, 15)
# a speed table (bearings that follow the speed along a run-up): its length (0: none) and offset
H_NTAB, H_OFF_TAB = 15, 16
N_HEADER = 18

# one contact's block (then P_x (m), P_y (m))
(C_DELTA, C_K, C_EXPO, C_HERTZ, C_DAMP, C_ALPHA, C_MU, C_LAW, C_VMIN, C_R, C_OX, C_OY,
 C_STATOR, C_MS, C_KS, C_CS, C_PXX, C_PXY, C_PYY) = range(19)
N_CONTACT = 20  # entries before P_x

MODE_WEIGHT = 4  # mode = Σ_c mode_c · 4^c


@njit(cache=True, error_model="numpy", inline="always")
def _stiffness_damping(p, thd):
    """``(k_a, k_b, c_a, c_b, w, tr C)``: ``K = K_a + w (K_b − K_a)``, ``C`` likewise, at spin speed ``thd``.

    Without a table (``H_NTAB`` 0) the record's own ``K, C`` (``w = 0``). With
    one (``n`` speeds ``Ω_j``, then per speed ``K_j``, ``C_j`` (m² each) and
    ``tr C_j``): linear between the two table speeds around ``thd``, the end
    ones outside (docs/ndof.md §2, bearings that follow the speed).
    """
    ntab = int(p[H_NTAB])
    if ntab == 0:
        ok = int(p[H_OFF_K])
        oc = int(p[H_OFF_C])
        return ok, ok, oc, oc, 0.0, p[H_TRACE_C]
    m = int(p[H_M])
    mm = m * m
    ot = int(p[H_OFF_TAB])
    lo = 0
    hi = ntab - 1
    w = 0.0
    if thd <= p[ot]:
        hi = 0
    elif thd >= p[ot + ntab - 1]:
        lo = hi
    else:
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if p[ot + mid] <= thd:
                lo = mid
            else:
                hi = mid
        w = (thd - p[ot + lo]) / (p[ot + hi] - p[ot + lo])
    stride = 2 * mm + 1
    ka = ot + ntab + lo * stride
    kb = ot + ntab + hi * stride
    tr = p[ka + 2 * mm] + w * (p[kb + 2 * mm] - p[ka + 2 * mm])
    return ka, kb, ka + mm, kb + mm, w, tr


@njit(cache=True, error_model="numpy", inline="always")
def _relative(y, p, b, m):
    """``(d_x, d_y, d_x', d_y', stator state index)`` of the contact whose block starts at ``b``."""
    px = b + N_CONTACT
    py = px + m
    dx = -p[b + C_OX]
    dy = -p[b + C_OY]
    dvx = 0.0
    dvy = 0.0
    for i in range(m):
        a = p[px + i]
        c = p[py + i]
        q = y[i]
        w = y[m + i]
        dx += a * q
        dy += c * q
        dvx += a * w
        dvy += c * w
    si = int(p[b + C_STATOR])
    if si >= 0:
        dx -= y[si]
        dy -= y[si + 1]
        dvx -= y[si + 2]
        dvy -= y[si + 3]
    return dx, dy, dvx, dvy, si


@njit(cache=True, error_model="numpy", inline="always")
def _contact(p, b, dx, dy, dvx, dvy, thd, digit):
    """The force on the rotor at one contact and its partial derivatives.

    ``digit``: the branch (0 free, 1 slip−, 2 band, 3 slip+; −1: the state's own).
    Returns ``(F_x, F_y, N, v, region, J)`` with ``region`` the contact's own
    region and ``J = (∂F_x/∂(d_x, d_y, d_x', d_y'), ∂F_y/∂(…))`` (8 numbers).
    """
    delta = p[b + C_DELTA]
    k = p[b + C_K]
    expo = p[b + C_EXPO]
    hertz = p[b + C_HERTZ] != 0.0
    cl = p[b + C_DAMP]
    alpha = p[b + C_ALPHA]
    mu0 = p[b + C_MU]
    law = int(p[b + C_LAW])
    vmin = p[b + C_VMIN]
    R = p[b + C_R]
    r2 = dx * dx + dy * dy
    inside = r2 > delta * delta
    fx = 0.0
    fy = 0.0
    normal = 0.0
    v = 0.0
    region = MODE_FREE
    jxx = jxy = jxu = jxw = 0.0
    jyx = jyy = jyu = jyw = 0.0
    if inside | (digit > MODE_FREE):
        r = math.sqrt(r2)
        inv = 1.0 / r
        pen = r - delta
        if hertz:
            pw = abs(pen) ** (expo - 1.0)
            ne = k * pen * pw
            dne = k * expo * pw
        else:
            ne = k * pen
            dne = k
        s = dx * dvx + dy * dvy
        rd = s * inv
        cr = dx * dvy - dy * dvx
        v = R * thd + cr * inv
        cdamp = cl + alpha * ne
        normal = ne + cdamp * rd
        if inside:
            region = _friction_region(v, mu0, law, vmin)
            if normal <= 0.0:  # the stator only pushes
                region = MODE_FREE
        branch = region if digit < 0 else digit
        if branch > MODE_FREE:
            mus, dmu = _friction(v, mu0, law, vmin, branch)
            g = normal * inv
            ax = dx - mus * dy
            ay = dy + mus * dx
            fx = -g * ax
            fy = -g * ay
            inv3 = inv * inv * inv
            rdx = dvx * inv - s * dx * inv3
            rdy = dvy * inv - s * dy * inv3
            hc = dne * (1.0 + alpha * rd)
            ndx = hc * dx * inv + cdamp * rdx
            ndy = hc * dy * inv + cdamp * rdy
            ndu = cdamp * dx * inv
            ndw = cdamp * dy * inv
            gdx = ndx * inv - normal * dx * inv3
            gdy = ndy * inv - normal * dy * inv3
            gdu = ndu * inv
            gdw = ndw * inv
            vdx = dvy * inv - cr * dx * inv3
            vdy = -dvx * inv - cr * dy * inv3
            vdu = -dy * inv
            vdw = dx * inv
            jxx = -gdx * ax - g * (1.0 - dmu * vdx * dy)
            jxy = -gdy * ax - g * (-dmu * vdy * dy - mus)
            jxu = -gdu * ax + g * dmu * vdu * dy
            jxw = -gdw * ax + g * dmu * vdw * dy
            jyx = -gdx * ay - g * (dmu * vdx * dx + mus)
            jyy = -gdy * ay - g * (1.0 + dmu * vdy * dx)
            jyu = -gdu * ay - g * dmu * vdu * dx
            jyw = -gdw * ay - g * dmu * vdw * dx
        else:
            normal = 0.0
    if region == MODE_FREE:
        if digit < 0:
            normal = 0.0
    return fx, fy, normal, v, region, (jxx, jxy, jxu, jxw, jyx, jyy, jyu, jyw)


@njit(cache=True, error_model="numpy", inline="always")
def _digit(mode, weight):
    return -1 if mode < 0 else (mode // weight) % MODE_WEIGHT


@njit(cache=True, error_model="numpy", inline="always")
def _field(t, y, p, mode, dydt):
    """Branch ``mode`` of the field into ``dydt[:n_states]``; returns the state's own mode."""
    speed = p[H_SPEED]
    rate = p[H_RATE]
    m = int(p[H_M])
    nc = int(p[H_NC])
    og = int(p[H_OFF_G])
    ouc = int(p[H_OFF_UC])
    ous = int(p[H_OFF_US])
    ogr = int(p[H_OFF_GRAV])
    ocon = int(p[H_OFF_CONTACTS])
    stride = int(p[H_STRIDE])
    th = speed * t + 0.5 * rate * t * t
    thd = speed + rate * t
    sn, cs = sincos(th)
    a2 = thd * thd
    wc = a2 * cs + rate * sn
    ws = a2 * sn - rate * cs
    if int(p[H_NTAB]) == 0:
        ok = int(p[H_OFF_K])
        oc = int(p[H_OFF_C])
        for i in range(m):
            dydt[i] = y[m + i]
            rk = ok + i * m
            rc = oc + i * m
            rg = og + i * m
            # three independent sums (K q, C q', G q'): they overlap in the processor's pipeline
            sk = 0.0
            sc = 0.0
            sg = 0.0
            for j in range(m):
                w = y[m + j]
                sk += p[rk + j] * y[j]
                sc += p[rc + j] * w
                sg += p[rg + j] * w
            dydt[m + i] = wc * p[ouc + i] + ws * p[ous + i] + p[ogr + i] - sk - sc - thd * sg
    else:  # a run-up with a speed table: K, C between two of its speeds
        ka, kb, ca, cb, wt, _ = _stiffness_damping(p, thd)
        for i in range(m):
            dydt[i] = y[m + i]
            rk = ka + i * m
            rc = ca + i * m
            rkb = kb + i * m
            rcb = cb + i * m
            rg = og + i * m
            sk = 0.0
            sc = 0.0
            sg = 0.0
            for j in range(m):
                w = y[m + j]
                sk += (p[rk + j] + wt * (p[rkb + j] - p[rk + j])) * y[j]
                sc += (p[rc + j] + wt * (p[rcb + j] - p[rc + j])) * w
                sg += p[rg + j] * w
            dydt[m + i] = wc * p[ouc + i] + ws * p[ous + i] + p[ogr + i] - sk - sc - thd * sg
    region = 0
    weight = 1
    for c in range(nc):
        b = ocon + c * stride
        dx, dy, dvx, dvy, si = _relative(y, p, b, m)
        fx, fy, _, _, reg, _ = _contact(p, b, dx, dy, dvx, dvy, thd, _digit(mode, weight))
        px = b + N_CONTACT
        py = px + m
        for i in range(m):
            dydt[m + i] += p[px + i] * fx + p[py + i] * fy
        if si >= 0:
            ms = p[b + C_MS]
            ks = p[b + C_KS]
            cst = p[b + C_CS]
            dydt[si] = y[si + 2]
            dydt[si + 1] = y[si + 3]
            dydt[si + 2] = (-ks * y[si] - cst * y[si + 2] - fx) / ms
            dydt[si + 3] = (-ks * y[si + 1] - cst * y[si + 3] - fy) / ms
        region += reg * weight
        weight *= MODE_WEIGHT
    return region


@njit(cache=True, error_model="numpy", inline="always")
def ndof_rhs(t, y, p, dydt):
    """Write ``f(t, y)`` of the N-DOF rotor into ``dydt`` (module docstring)."""
    _field(t, y, p, -1, dydt)


@njit(cache=True, error_model="numpy", inline="always")
def ndof_branch_rhs(t, y, p, mode, dydt):
    """Write branch ``mode`` of the field into ``dydt``; return the state's own mode."""
    return _field(t, y, p, mode, dydt)


@njit(cache=True, error_model="numpy")
def ndof_switching(t, y, p, mode):
    """Continuous, ``≥ 0`` in region ``mode`` and ``< 0`` outside: the minimum over the contacts.

    Per contact (its digit of ``mode``): free ``−min(r² − δ², N)``; contact
    ``min(r² − δ², N, distance of v inside its friction band)``.
    """
    m = int(p[H_M])
    nc = int(p[H_NC])
    ocon = int(p[H_OFF_CONTACTS])
    stride = int(p[H_STRIDE])
    thd = p[H_SPEED] + p[H_RATE] * t
    g = np.inf
    weight = 1
    for c in range(nc):
        b = ocon + c * stride
        dx, dy, dvx, dvy, _ = _relative(y, p, b, m)
        digit = _digit(mode, weight)
        delta = p[b + C_DELTA]
        r2 = dx * dx + dy * dy
        gc = r2 - delta * delta
        r = math.sqrt(r2)
        normal = 0.0
        v = 0.0
        if r > 0.0:  # (at r = 0 the contact is far: r² − δ² alone decides)
            _, _, normal, v, _, _ = _contact(p, b, dx, dy, dvx, dvy, thd, MODE_BAND)
            if (p[b + C_DAMP] != 0.0) | (p[b + C_ALPHA] != 0.0):
                gc = min(gc, normal)
        mu0 = p[b + C_MU]
        vmin = p[b + C_VMIN]
        if digit == MODE_FREE:
            gc = -gc
        elif (mu0 != 0.0) & (int(p[b + C_LAW]) == RAMP) & (r > 0.0):
            if digit == MODE_SLIP_POS:
                gc = min(gc, v - vmin)
            elif digit == MODE_SLIP_NEG:
                gc = min(gc, -vmin - v)
            else:
                gc = min(gc, vmin - v, v + vmin)
        if digit >= 0:
            g = min(g, gc)
        weight *= MODE_WEIGHT
    return g


@njit(cache=True, error_model="numpy")
def ndof_jacobian(t, y, p, jac):
    """Write the analytic Jacobian ``∂f/∂y`` (``n_states × n_states``) into ``jac``."""
    speed = p[H_SPEED]
    rate = p[H_RATE]
    m = int(p[H_M])
    nc = int(p[H_NC])
    og = int(p[H_OFF_G])
    ocon = int(p[H_OFF_CONTACTS])
    stride = int(p[H_STRIDE])
    thd = speed + rate * t
    ok, kb, oc, cb, wt, _ = _stiffness_damping(p, thd)
    jac[:, :] = 0.0
    for i in range(m):
        jac[i, m + i] = 1.0
        for j in range(m):
            a = i * m + j
            jac[m + i, j] = -(p[ok + a] + wt * (p[kb + a] - p[ok + a]))
            jac[m + i, m + j] = -(p[oc + a] + wt * (p[cb + a] - p[oc + a]) + thd * p[og + a])
    for c in range(nc):
        b = ocon + c * stride
        dx, dy, dvx, dvy, si = _relative(y, p, b, m)
        _, _, _, _, _, J = _contact(p, b, dx, dy, dvx, dvy, thd, -1)
        jxx, jxy, jxu, jxw, jyx, jyy, jyu, jyw = J
        px = b + N_CONTACT
        py = px + m
        for i in range(m):
            a = p[px + i]
            e = p[py + i]
            for j in range(m):
                aj = p[px + j]
                ej = p[py + j]
                jac[m + i, j] += a * (jxx * aj + jxy * ej) + e * (jyx * aj + jyy * ej)
                jac[m + i, m + j] += a * (jxu * aj + jxw * ej) + e * (jyu * aj + jyw * ej)
            if si >= 0:  # ∂d/∂s = −1
                jac[m + i, si] -= a * jxx + e * jyx
                jac[m + i, si + 1] -= a * jxy + e * jyy
                jac[m + i, si + 2] -= a * jxu + e * jyu
                jac[m + i, si + 3] -= a * jxw + e * jyw
        if si >= 0:
            ms = p[b + C_MS]
            ks = p[b + C_KS]
            cst = p[b + C_CS]
            jac[si, si + 2] = 1.0
            jac[si + 1, si + 3] = 1.0
            for j in range(m):
                aj = p[px + j]
                ej = p[py + j]
                jac[si + 2, j] = -(jxx * aj + jxy * ej) / ms
                jac[si + 2, m + j] = -(jxu * aj + jxw * ej) / ms
                jac[si + 3, j] = -(jyx * aj + jyy * ej) / ms
                jac[si + 3, m + j] = -(jyu * aj + jyw * ej) / ms
            jac[si + 2, si] = (-ks + jxx) / ms
            jac[si + 2, si + 1] = jxy / ms
            jac[si + 2, si + 2] = (-cst + jxu) / ms
            jac[si + 2, si + 3] = jxw / ms
            jac[si + 3, si] = jyx / ms
            jac[si + 3, si + 1] = (-ks + jyy) / ms
            jac[si + 3, si + 2] = jyu / ms
            jac[si + 3, si + 3] = (-cst + jyw) / ms


@njit(cache=True, error_model="numpy", inline="always")
def _tangent(t, z, p, mode, dz):
    """Branch ``mode`` of ``(f, W' = J W, D' = tr J)`` on ``z = (y, W column-major, D)``; returns the mode."""
    region = _field(t, z, p, mode, dz)
    speed = p[H_SPEED]
    rate = p[H_RATE]
    m = int(p[H_M])
    nc = int(p[H_NC])
    ns = int(p[H_NS])
    og = int(p[H_OFF_G])
    ocon = int(p[H_OFF_CONTACTS])
    stride = int(p[H_STRIDE])
    thd = speed + rate * t
    ok, kb, oc, cb, wt, trc = _stiffness_damping(p, thd)
    trace = -trc - thd * p[H_TRACE_G]
    ntab = int(p[H_NTAB])
    for col in range(ns):
        base = ns + col * ns
        for i in range(m):
            dz[base + i] = z[base + m + i]
            rk = ok + i * m
            rc = oc + i * m
            rg = og + i * m
            sk = 0.0
            sc = 0.0
            sg = 0.0
            if ntab == 0:
                for j in range(m):
                    w = z[base + m + j]
                    sk += p[rk + j] * z[base + j]
                    sc += p[rc + j] * w
                    sg += p[rg + j] * w
            else:  # a run-up with a speed table: K, C between two of its speeds
                rkb = kb + i * m
                rcb = cb + i * m
                for j in range(m):
                    w = z[base + m + j]
                    sk += (p[rk + j] + wt * (p[rkb + j] - p[rk + j])) * z[base + j]
                    sc += (p[rc + j] + wt * (p[rcb + j] - p[rc + j])) * w
                    sg += p[rg + j] * w
            dz[base + m + i] = -sk - sc - thd * sg
    weight = 1
    for c in range(nc):
        b = ocon + c * stride
        dx, dy, dvx, dvy, si = _relative(z, p, b, m)
        _, _, _, _, _, J = _contact(p, b, dx, dy, dvx, dvy, thd, _digit(mode, weight))
        jxx, jxy, jxu, jxw, jyx, jyy, jyu, jyw = J
        px = b + N_CONTACT
        py = px + m
        trace += jxu * p[b + C_PXX] + (jxw + jyu) * p[b + C_PXY] + jyw * p[b + C_PYY]
        ms = 1.0
        ks = 0.0
        cst = 0.0
        if si >= 0:
            ms = p[b + C_MS]
            ks = p[b + C_KS]
            cst = p[b + C_CS]
            trace += (jxu + jyw - 2.0 * cst) / ms
        for col in range(ns):
            base = ns + col * ns
            ddx = 0.0
            ddy = 0.0
            ddu = 0.0
            ddw = 0.0
            for i in range(m):
                a = p[px + i]
                e = p[py + i]
                ddx += a * z[base + i]
                ddy += e * z[base + i]
                ddu += a * z[base + m + i]
                ddw += e * z[base + m + i]
            if si >= 0:
                ddx -= z[base + si]
                ddy -= z[base + si + 1]
                ddu -= z[base + si + 2]
                ddw -= z[base + si + 3]
            dfx = jxx * ddx + jxy * ddy + jxu * ddu + jxw * ddw
            dfy = jyx * ddx + jyy * ddy + jyu * ddu + jyw * ddw
            for i in range(m):
                dz[base + m + i] += p[px + i] * dfx + p[py + i] * dfy
            if si >= 0:
                dz[base + si] = z[base + si + 2]
                dz[base + si + 1] = z[base + si + 3]
                dz[base + si + 2] = (-ks * z[base + si] - cst * z[base + si + 2] - dfx) / ms
                dz[base + si + 3] = (-ks * z[base + si + 1] - cst * z[base + si + 3] - dfy) / ms
        weight *= MODE_WEIGHT
    dz[ns + ns * ns] = trace
    return region


@njit(cache=True, error_model="numpy")
def ndof_tangent_rhs(t, z, p, dz):
    """The ``n + n² + 1``-state system: the field, ``W' = J W`` and the divergence integral last."""
    _tangent(t, z, p, -1, dz)


@njit(cache=True, error_model="numpy")
def ndof_tangent_branch_rhs(t, z, p, mode, dz):
    """Branch ``mode`` of :func:`ndof_tangent_rhs`; returns the state's own mode."""
    return _tangent(t, z, p, mode, dz)


@njit(cache=True, error_model="numpy")
def ndof_observe(t, y, p, out):
    """Per sample and contact: ``(d_x, d_y, d_x', d_y', N, v)`` into ``out`` (``n_samples × n_contacts × 6``)."""
    m = int(p[H_M])
    nc = int(p[H_NC])
    ocon = int(p[H_OFF_CONTACTS])
    stride = int(p[H_STRIDE])
    for k in range(t.shape[0]):
        thd = p[H_SPEED] + p[H_RATE] * t[k]
        yk = y[k]
        for c in range(nc):
            b = ocon + c * stride
            dx, dy, dvx, dvy, _ = _relative(yk, p, b, m)
            _, _, normal, v, _, _ = _contact(p, b, dx, dy, dvx, dvy, thd, -1)
            r = math.sqrt(dx * dx + dy * dy)
            if normal == 0.0:  # out of contact: the slip speed of the surface all the same
                v = p[b + C_R] * thd + (dx * dvy - dy * dvx) / r if r > 0.0 else p[b + C_R] * thd
            out[k, c, 0] = dx
            out[k, c, 1] = dy
            out[k, c, 2] = dvx
            out[k, c, 3] = dvy
            out[k, c, 4] = normal
            out[k, c, 5] = v


NDOF_FIELD = PiecewiseField(ndof_rhs, ndof_branch_rhs, ndof_switching)
NDOF_TANGENT_FIELD = PiecewiseField(ndof_tangent_rhs, ndof_tangent_branch_rhs, ndof_switching)
PIECEWISE_FIELDS = (NDOF_FIELD, NDOF_TANGENT_FIELD)

__all__ = ["NDOF_FIELD", "NDOF_TANGENT_FIELD", "PIECEWISE_FIELDS", "ndof_branch_rhs", "ndof_jacobian", "ndof_observe",
           "ndof_rhs", "ndof_switching", "ndof_tangent_branch_rhs", "ndof_tangent_rhs"]
