"""Starts of a branch from a dry-whip seed (docs/continuation.md §4.4, docs/dry-whip.md §1).

``--from dry-whip[:FAMILY]`` starts a branch on the backward whirl in rolling
contact that Black's construction predicts (:mod:`rotorrub.analysis.dry_whip`):
the seed state of the family at the start speed. What can be continued from it
depends on the rotor as seen from the contact:

* **axisymmetric** (``contact_isotropy`` below :data:`ISOTROPY_TOL`, e.g. the
  built-in overhung rotor): the whirl is a circle, a periodic orbit of the
  frame rotating with the spin; the built-in continues it there with its
  Floquet stability (:func:`rotorrub.continuation.orbits.orbit_branch`, the run
  from the seed refined by shooting);
* **anisotropic** (most real rotors: anisotropic bearings): the whirl is an
  ellipse and a 2-torus, quasi-periodic in every frame, so there is no
  periodic orbit to continue; the command runs the existence scan
  (:func:`rotorrub.transients.whirl_scan.existence_scan`) instead and says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis import dry_whip as dw
from ..model.parameters import ParameterError

#: below this largest |h_c/h_d| the contact is axisymmetric (0 to rounding for an isotropic rotor)
ISOTROPY_TOL = 1e-9
#: the starts of ``rotorrub branch --from`` (``dry-whip`` takes ``:FAMILY``)
STARTS = ("synchronous", "orbit", "dry-whip")


def parse_start(text) -> tuple[str, int | None]:
    """``"orbit"`` → ``("orbit", None)``, ``"dry-whip:3"`` → ``("dry-whip", 3)``; a ParameterError (field ``from``) else."""
    word = str(text).strip()
    if word in ("synchronous", "orbit"):
        return word, None
    if word.partition(":")[0] == "dry-whip":
        try:
            return "dry-whip", dw.parse_seed(word)
        except ParameterError as exc:
            raise ParameterError("from", str(exc).partition(": ")[2]) from None
    raise ParameterError("from", f"got {text!r}; allowed: synchronous, orbit, dry-whip, dry-whip:FAMILY")


@dataclass(frozen=True)
class DryWhipStart:
    """A family's seed at the start speed: ``state`` (the model's ``n_states``), ``family``, the contact's ``isotropy``."""

    family: dw.Family
    state: np.ndarray
    isotropy: float

    @property
    def axisymmetric(self) -> bool:
        return self.isotropy < ISOTROPY_TOL


def dry_whip_start(model, family: int | None = None, speed: float | None = None, contact: int = 0,
                   where: str = "from") -> DryWhipStart:
    """The seed of ``family`` (default: the first that rolls) of ``model`` at ``speed`` (default the model's).

    ``where`` names the option in the error where there is no such family.
    """
    ports = dw.contact_ports(model, speed, contact)
    chosen = dw.select(dw.families(model, speed, contact, ports), family, where=where)
    return DryWhipStart(chosen, dw.seed_state(ports, chosen), dw.contact_isotropy(ports))


def builtin_seed(params, family: int | None = None, where: str = "from") -> tuple[float, float, float, float]:
    """The built-in rotor's fixed-frame seed ``(φx, φy, φx', φy')`` at ``params.speed`` (a :class:`RotorParameters`)."""
    from ..model.overhung import OverhungRotor

    return tuple(float(v) for v in dry_whip_start(OverhungRotor(params), family, where=where).state)


def is_dry_whip(text) -> bool:
    """Whether a start or ``--x0`` text names a dry-whip seed (``dry-whip`` or ``dry-whip:FAMILY``)."""
    return isinstance(text, str) and text.strip().partition(":")[0] == "dry-whip"


def scan_speeds(start: float, to: float, count: int) -> np.ndarray:
    """The existence scan's grid for ``branch --from dry-whip`` on a model: ``count`` speeds from ``start`` to ``to``."""
    return np.linspace(float(start), float(to), int(count))


__all__ = ["DryWhipStart", "ISOTROPY_TOL", "STARTS", "builtin_seed", "dry_whip_start", "is_dry_whip", "parse_start",
           "scan_speeds"]
