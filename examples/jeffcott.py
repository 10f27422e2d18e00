"""A Jeffcott rotor rubbing on a stator with its own mass and spring (docs/models.md).

Rotor (x, y), unit mass, natural frequency 1, damping ratio zeta, unbalance e;
stator (xs, ys) of mass stator_mass on stator_stiffness, stator_damping. With
d = rotor - stator and r = |d| > 1 (clearance 1) the contact pushes with
N = stiffness (r - 1) along -d/r and rubs with mu tanh(v/v_min) N against the slip
v = radius*speed + (dx dvy - dy dvx)/r of the rotor surface; the stator feels the opposite.
"""
import math

import numpy as np
from numba import njit

from rotorrub.model import Contact, ContactObservables, FieldModel

VALUES = dict(speed=1.5, e=0.1, mu=0.1, v_min=0.01, stiffness=20.0, radius=1.0, zeta=0.02,
              stator_mass=0.5, stator_stiffness=5.0, stator_damping=0.05)


@njit(cache=True)
def contact(y, p, on):
    """Force on the rotor (fx, fy) with contact on or off, and what its derivative needs."""
    dx, dy, dvx, dvy = y[0] - y[2], y[1] - y[3], y[4] - y[6], y[5] - y[7]
    r = math.sqrt(dx * dx + dy * dy)
    cross = dx * dvy - dy * dvx
    th = math.tanh((p[5] * p[0] + cross / max(r, 1e-300)) / p[3])
    mus, dmu, g = p[2] * th, p[2] * (1.0 - th * th) / p[3], p[4] * (1.0 - 1.0 / max(r, 1e-300)) if on else 0.0
    return -g * (dx - mus * dy), -g * (dy + mus * dx), g, mus, dmu, r, cross, dx, dy, dvx, dvy


@njit(cache=True)
def branch_rhs(t, y, p, mode, dydt):
    """The field with contact on (mode 1) or off (mode 0), -1: the state's own; returns the state's mode."""
    region = 1 if (y[0] - y[2]) ** 2 + (y[1] - y[3]) ** 2 > 1.0 else 0
    fx, fy = contact(y, p, region == 1 if mode < 0 else mode == 1)[:2]
    w, th = p[0], p[0] * t
    for i in range(4):
        dydt[i] = y[4 + i]
    dydt[4] = -2 * p[6] * y[4] - y[0] + p[1] * w * w * math.cos(th) + fx
    dydt[5] = -2 * p[6] * y[5] - y[1] + p[1] * w * w * math.sin(th) + fy
    dydt[6] = (-p[9] * y[6] - p[8] * y[2] - fx) / p[7]
    dydt[7] = (-p[9] * y[7] - p[8] * y[3] - fy) / p[7]
    return region


@njit(cache=True)
def rhs(t, y, p, dydt):
    branch_rhs(t, y, p, -1, dydt)


@njit(cache=True)
def switching(t, y, p, mode):
    g = (y[0] - y[2]) ** 2 + (y[1] - y[3]) ** 2 - 1.0
    return g if mode == 1 else -g


@njit(cache=True)
def jacobian(t, y, p, J):
    on = (y[0] - y[2]) ** 2 + (y[1] - y[3]) ** 2 > 1.0
    _, _, g, mus, dmu, r, cross, dx, dy, dvx, dvy = contact(y, p, on)
    J[:, :] = 0.0
    for i in range(4):
        J[i, i + 4] = 1.0
    for i in range(2):
        J[4 + i, i] = -1.0
        J[4 + i, 4 + i] = -2 * p[6]
        J[6 + i, 2 + i] = -p[8] / p[7]
        J[6 + i, 6 + i] = -p[9] / p[7]
    if on:  # the contact force F(dx, dy, dvx, dvy): +F on the rotor, -F/stator_mass on the stator
        r3 = r**3
        dg = (p[4] * dx / r3, p[4] * dy / r3, 0.0, 0.0)
        dv = (dvy / r - cross * dx / r3, -dvx / r - cross * dy / r3, -dy / r, dx / r)
        ex, ey = (1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0)
        rotor, stator = (0, 1, 4, 5), (2, 3, 6, 7)
        for k in range(4):
            for i, d in enumerate((-dg[k] * (dx - mus * dy) - g * (ex[k] - mus * ey[k] - dy * dmu * dv[k]),
                                   -dg[k] * (dy + mus * dx) - g * (ey[k] + mus * ex[k] + dx * dmu * dv[k]))):
                J[4 + i, rotor[k]] += d
                J[4 + i, stator[k]] -= d
                J[6 + i, rotor[k]] -= d / p[7]
                J[6 + i, stator[k]] += d / p[7]


def observe(model, t, y):
    p = model.pack()
    dx, dy, dvx, dvy = y[:, 0] - y[:, 2], y[:, 1] - y[:, 3], y[:, 4] - y[:, 6], y[:, 5] - y[:, 7]
    r = np.hypot(dx, dy)
    slip = p[5] * p[0] + np.divide(dx * dvy - dy * dvx, r, out=np.zeros_like(r), where=r > 0)
    return [ContactObservables(dx, dy, dvx, dvy, np.where(r > 1, p[4] * (r - 1), 0.0), slip)]


def make_model(**values):
    return FieldModel(name="jeffcott-on-stator", state_names=("x", "y", "xs", "ys", "vx", "vy", "vxs", "vys"),
                      contacts=(Contact("stator", 1.0, values.get("v_min", VALUES["v_min"])),), rhs=rhs,
                      jacobian=jacobian, piecewise=(branch_rhs, switching), observe=observe,
                      values={**VALUES, **values})
