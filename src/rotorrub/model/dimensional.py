"""Dimensional parameters of the paper's Eq. (1) and their nondimensional set (docs/model.md §1–2).

With ``Js = Jt + a² m``, ``ωn² = kφ/Js``, ``c* = c a / b`` and ``kr = kφ/b²``::

    m̂ = m a²/Js      Ĵp = Jp/Js      β = ks/kr = ks b²/kφ      ê = e/c*
    ζ = D/(2 Js ωn)  ĝ = g/(c* ωn²)  Ω̂ = Ω/ωn                  R̂ = R_contact/c
    ζs = c_s b²/(2 Js ωn)             ζhc = c_hc b² c/(2 Js ωn)

The contact damping (docs/units.md "Contact damping") acts at the stator, at
distance ``b``, on the penetration ``δ = c (r̂ − 1)``: linear ``F_d = c_s δ̇``
[N s/m], Hunt–Crossley ``F_d = c_hc δ δ̇`` [N s/m²]. The stator force ``F``
enters the nondimensional equations as ``N̂ = F b²/(c kφ)``, so ``β = ks b²/kφ``
and the two ratios above follow.

``R_contact`` is the radius of the rotor surface at the stator (its surface
speed is ``R_contact·Ω``); it enters only the slip speed. At the stator the
shaft moves by ``c`` when ``r̂ = 1``, so its displacement scale there is ``c``
and ``v̂_rel = v_rel/(c ωn) = R̂ Ω̂ + r̂ ψ'``.

The map from twelve dimensional quantities to the nondimensional set forgets
the scales; :func:`to_dimensional` takes them back (``a``, ``b``, ``c``, ``kφ``,
``Js``) and reproduces the dimensional set exactly (up to rounding).
SI units throughout (kg, m, s, rad, N·m/rad).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from .parameters import ParameterError, RotorParameters


@dataclass(frozen=True)
class DimensionalRotor:
    """The paper's Eq. (1) quantities.

    m disc mass [kg]; Jt, Jp transverse / polar moments of inertia of the disc [kg m²];
    a disc overhang, b stator distance from the pivot [m]; c radial clearance at the
    stator [m]; e mass eccentricity [m]; k_phi angular bearing stiffness [N m/rad];
    k_s stator contact stiffness [N/m]; D angular damping [N m s/rad]; g gravity
    [m/s²]; speed Ω [rad/s] (``None``: not fixed, given per run); contact_radius
    rotor radius at the stator [m]; c_s linear contact damping [N s/m]; c_hc
    Hunt–Crossley contact damping [N s/m²].
    """

    m: float
    Jt: float
    Jp: float
    a: float
    b: float
    c: float
    e: float
    k_phi: float
    k_s: float
    D: float
    speed: float | None = None
    g: float = 0.0
    contact_radius: float | None = None
    c_s: float = 0.0
    c_hc: float = 0.0

    def __post_init__(self):
        for name in ("m", "Jt", "Jp", "a", "b", "c", "k_phi", "speed"):
            v = getattr(self, name)
            if v is None and name == "speed":
                continue
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ParameterError(name, f"got {v!r}; allowed: a finite number > 0")
        if self.contact_radius is not None:
            v = self.contact_radius
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ParameterError("contact_radius", f"got {v!r}; allowed: a finite number >= 0")
        for name in ("e", "k_s", "D", "c_s", "c_hc"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ParameterError(name, f"got {v!r}; allowed: a finite number >= 0")
        if not math.isfinite(self.g):
            raise ParameterError("g", f"got {self.g!r}; allowed: a finite number")

    @property
    def Js(self) -> float:
        return self.Jt + self.a**2 * self.m

    @property
    def natural_frequency(self) -> float:
        """``ωn = sqrt(kφ/Js)`` [rad/s], the time scale: ``τ = ωn t``."""
        return math.sqrt(self.k_phi / self.Js)

    @property
    def contact_displacement(self) -> float:
        """``c* = c a / b``: disc-centre displacement at which contact starts [m]."""
        return self.c * self.a / self.b

    def to_dict(self) -> dict:
        return asdict(self)


def to_nondimensional(rotor: DimensionalRotor, **model_options) -> RotorParameters:
    """The nondimensional :class:`RotorParameters` of a dimensional rotor.

    ``model_options`` set what Eq. (1) does not fix (``mu``, ``friction``, ``v_min``,
    ``speed_rate``; ``R`` when ``contact_radius`` is not given; the nondimensional
    ``speed`` when ``rotor.speed`` is None).
    """
    js = rotor.Js
    wn = rotor.natural_frequency
    cstar = rotor.contact_displacement
    values = dict(
        m=rotor.m * rotor.a**2 / js,
        Jp=rotor.Jp / js,
        beta=rotor.k_s * rotor.b**2 / rotor.k_phi,
        e=rotor.e / cstar,
        zeta=rotor.D / (2.0 * js * wn),
        g=rotor.g / (cstar * wn**2),
    )
    if rotor.speed is not None:
        values["speed"] = rotor.speed / wn
    if rotor.contact_radius is not None:
        values["R"] = rotor.contact_radius / rotor.c
    if rotor.c_s != 0.0:
        values["zeta_s"] = rotor.c_s * rotor.b**2 / (2.0 * js * wn)
    if rotor.c_hc != 0.0:
        values["zeta_hc"] = rotor.c_hc * rotor.b**2 * rotor.c / (2.0 * js * wn)
    values.update(model_options)
    if "speed" not in values:
        raise ParameterError("speed", "required (the machine fixes none); allowed: a finite number > 0")
    return RotorParameters(**values)


def to_dimensional(
    params: RotorParameters, *, a: float, b: float, c: float, k_phi: float, Js: float
) -> DimensionalRotor:
    """Invert :func:`to_nondimensional` given the scales ``a, b, c, kφ, Js``.

    ``m = m̂ Js/a²``, ``Jt = Js − a² m``, ``Jp = Ĵp Js``, ``e = ê c*``,
    ``ks = β kφ/b²``, ``D = 2ζ Js ωn``, ``g = ĝ c* ωn²``, ``Ω = Ω̂ ωn``,
    ``R_contact = R̂ c``, ``c_s = 2ζs Js ωn/b²``, ``c_hc = 2ζhc Js ωn/(b² c)``.
    """
    for name, v in (("a", a), ("b", b), ("c", c), ("k_phi", k_phi), ("Js", Js)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ParameterError(name, f"got {v!r}; allowed: a finite number > 0")
    m = params.m * Js / a**2
    jt = Js - a**2 * m
    if jt <= 0:
        raise ParameterError("m", f"m̂ = {params.m} >= 1 leaves no transverse inertia; allowed: m < 1 for a dimensional rotor")
    wn = math.sqrt(k_phi / Js)
    cstar = c * a / b
    return DimensionalRotor(
        m=m,
        Jt=jt,
        Jp=params.Jp * Js,
        a=a,
        b=b,
        c=c,
        e=params.e * cstar,
        k_phi=k_phi,
        k_s=params.beta * k_phi / b**2,
        D=2.0 * params.zeta * Js * wn,
        speed=params.speed * wn,
        g=params.g * cstar * wn**2,
        contact_radius=params.R * c,
        c_s=2.0 * params.zeta_s * Js * wn / b**2,
        c_hc=2.0 * params.zeta_hc * Js * wn / (b**2 * c),
    )
