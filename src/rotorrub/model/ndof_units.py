"""The dimensions of the N-DOF model file's keys (docs/ndof.md §3), beside those of :mod:`rotorrub.model.units`."""

from __future__ import annotations

from .units import DAMPING, LENGTH, MASS, SPEED, STIFFNESS, Dimension, to_si

VELOCITY = Dimension("a speed", "m/s", "0.01 m/s")
SPIN_RATE = Dimension("a spin acceleration", "rad/s**2", "10 rad/s^2")
UNBALANCE = Dimension("an unbalance (mass times eccentricity)", "kg*m", "5e-4 kg*m")
ANGLE = Dimension("an angle", "rad", "90 deg")
HUNT_CROSSLEY = Dimension("a Hunt-Crossley coefficient (per unit radial speed)", "s/m", "0.5 s/m")
ACCELERATION = Dimension("an acceleration", "m/s**2", "9.81 m/s^2")

__all__ = ["ACCELERATION", "ANGLE", "DAMPING", "Dimension", "HUNT_CROSSLEY", "LENGTH", "MASS", "SPEED", "SPIN_RATE",
           "STIFFNESS", "UNBALANCE", "VELOCITY", "to_si"]
