"""A ROSS rotor file as N-DOF matrices (optional extra ``rotorrub[ross]``; docs/ndof.md §3).

:func:`read_rotor` loads a rotor file written by ROSS's ``Rotor.save`` with
ROSS's own loader (``ross.Rotor.load``; ROSS 2.3 and 3.x) and takes ROSS's
matrices ``M(Ω), C(Ω), K(Ω), G()`` and its dof numbering (``number_dof``
per node, x and y first). Bearings whose coefficients depend on the
frequency are evaluated at the model file's ``speed`` (0 if none, with a
warning): a later change of speed keeps those matrices. The modal basis
uses ROSS's pseudo-modal stiffness, ``K`` without the bearings'
off-diagonal coefficients (``ross.model_reduction.PseudoModal``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .parameters import ParameterError


def ross_module():
    """``ross``, or a ParameterError saying how to install it."""
    try:
        import ross
    except ImportError:
        raise ParameterError("model.kind", "'ross' needs ROSS: pip install 'rotorrub[ross]'") from None
    return ross


@dataclass(frozen=True, eq=False)
class RossMatrices:
    """ROSS's matrices of a rotor at one speed, its dof numbering and shaft radii."""

    rotor: object
    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    K: np.ndarray
    K_basis: np.ndarray

    @property
    def number_dof(self) -> int:
        return int(self.rotor.number_dof)

    @property
    def n_nodes(self) -> int:
        return len(self.rotor.nodes)

    @property
    def y_dofs(self) -> list[int]:
        return [self.number_dof * k + 1 for k in range(self.n_nodes)]

    def node_dofs(self, node: int, key: str) -> tuple[int, int]:
        """The x and y translation dofs of ``node`` (ROSS's numbering); refused out of range, naming ``key``."""
        if not 0 <= node < self.n_nodes:
            raise ParameterError(key, f"got {node!r}; allowed: a node number in 0 … {self.n_nodes - 1}")
        return self.number_dof * node, self.number_dof * node + 1

    def radius(self, node: int) -> float:
        """The shaft's outer radius at ``node`` [m] (the element starting there, as ROSS's rubbing takes it)."""
        for elm in self.rotor.shaft_elements:
            if elm.n == node:
                return float(elm.odl) / 2.0
        for elm in self.rotor.shaft_elements:
            if elm.n + 1 == node:
                return float(elm.odr) / 2.0
        raise ParameterError("contact.radius", f"node {node} has no shaft element; give radius")


def matrices(rotor, speed: float | None) -> RossMatrices:
    """ROSS's ``M, C, G, K`` of ``rotor`` at ``speed`` [rad/s] and the pseudo-modal basis stiffness."""
    varying = [b for b in rotor.bearing_elements if getattr(b, "frequency", None) is not None]
    at = 0.0 if speed is None else float(speed)
    if varying and speed is None:
        warnings.warn("model.speed: not given, so the speed-dependent bearings are evaluated at 0 rad/s",
                      RuntimeWarning, stacklevel=3)
    M = np.array(rotor.M(at), dtype=float)
    K = np.array(rotor.K(at), dtype=float)
    C = np.array(rotor.C(at), dtype=float)
    G = np.array(rotor.G(), dtype=float)
    K_basis = K.copy()
    for elm in rotor.bearing_elements:  # as ross.model_reduction.PseudoModal: no cross-coupled bearing terms
        dofs = list(elm.dof_global_index.values())
        off = 1 - np.eye(len(dofs))
        K_basis[np.ix_(dofs, dofs)] -= np.asarray(elm.K(at)) * off
    return RossMatrices(rotor=rotor, M=M, C=C, G=G, K=K, K_basis=K_basis)


def read_rotor(path: Path, speed: float | None) -> RossMatrices:
    """The :class:`RossMatrices` of a rotor file written by ROSS's ``Rotor.save``."""
    ross = ross_module()
    try:
        rotor = ross.Rotor.load(str(path))
    except Exception as exc:  # ROSS raises many kinds on a file it cannot read
        raise ParameterError("model.rotor", f"{str(path)!r}: ROSS cannot load it ({type(exc).__name__}: {exc})") from None
    return matrices(rotor, speed)


__all__ = ["RossMatrices", "matrices", "read_rotor", "ross_module"]
