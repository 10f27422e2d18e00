"""A ROSS rotor file as N-DOF matrices (optional extra ``rotorrub[ross]``; docs/ndof.md §3).

:func:`read_rotor` loads a rotor file written by ROSS's ``Rotor.save`` with
ROSS's own loader (``ross.Rotor.load``; ROSS 2.3 and 3.x) and takes ROSS's
matrices ``M(Ω), C(Ω), K(Ω), G()`` and its dof numbering (``number_dof``
per node, x and y first), once: :func:`tables_from_rotor` turns the rotor
into a :class:`~rotorrub.model.ross_cache.RossTables` (the static sums and
every bearing's and seal's ``K(Ω), C(Ω), M(Ω)`` sampled over a speed
table), which :mod:`rotorrub.model.ross_cache` caches, so that later
commands read it without importing ROSS (imported, when it is, through
:mod:`rotorrub.model.safe_import`). The matrices and the modal basis are
those at the model file's ``speed`` (0 if none, with a warning); the
bearings and seals then follow the spin speed (:mod:`rotorrub.model.ndof_speed`)
unless ``bearings = "frozen"``. The modal basis
uses ROSS's pseudo-modal stiffness, ``K`` without the bearings'
off-diagonal coefficients (``ross.model_reduction.PseudoModal``), and
leaves out the axial and torsional dofs where they are exactly decoupled
from the lateral ones (:attr:`RossMatrices.axial_torsional_dofs`;
docs/ndof.md §2). The matrices are summed in a fixed element order
(:func:`tables_from_rotor`, :func:`assemble`): bit for bit the same in every process.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .parameters import ParameterError
from .ross_cache import STEPS, ElementTable, RossTables, cache_paths, find, store, table_key

#: ROSS's names of the dofs that are not lateral: axial translation and torsion
AXIAL_TORSIONAL = ("z", "theta")
#: the largest difference, relative to a matrix's largest entry, between ROSS's sums and :func:`assemble`'s
ASSEMBLY_RTOL = 1e-12


def ross_module(folders=()):
    """``ross``, imported safely (:mod:`rotorrub.model.safe_import`), or a ParameterError saying how to install it."""
    from .safe_import import safe_import

    try:
        return safe_import("ross", folders)
    except ImportError as exc:
        raise ParameterError("model.kind", f"'ross' needs ROSS: pip install 'rotorrub[ross]' ({exc})") from None


@dataclass(frozen=True, eq=False)
class RossMatrices:
    """ROSS's matrices of a rotor at the model file's speed, from its tables (:class:`~.ross_cache.RossTables`):
    its dof numbering and shaft radii, and the bearings' and seals' ``K(Ω)``, ``C(Ω)`` (``tables``)."""

    tables: RossTables
    speed: float | None
    M: np.ndarray
    C: np.ndarray
    G: np.ndarray
    K: np.ndarray
    K_basis: np.ndarray

    @classmethod
    def of(cls, tables: RossTables, speed: float | None) -> "RossMatrices":
        M, C, K, K_basis = tables.at(0.0 if speed is None else float(speed))
        return cls(tables=tables, speed=speed, M=M, C=C, G=tables.G, K=K, K_basis=K_basis)

    @property
    def number_dof(self) -> int:
        return int(self.tables.number_dof)

    @property
    def n_nodes(self) -> int:
        return int(self.tables.n_nodes)

    @property
    def axial_torsional_dofs(self) -> tuple[int, ...]:
        """The axial (``z``) and torsional (``theta``) dofs, by ROSS's dof names (none for a 4-dof-per-node rotor)."""
        return tuple(self.tables.axial_torsional)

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
        for r in self.tables.radii[node]:
            if np.isfinite(r):
                return float(r)
        raise ParameterError("contact.radius", f"node {node} has no shaft element; give radius")


def matrices(rotor, speed: float | None) -> RossMatrices:
    """ROSS's ``M, C, G, K`` of ``rotor`` at ``speed`` [rad/s] and the pseudo-modal basis stiffness.

    Assembled here in a fixed element order (:func:`tables_from_rotor`), the
    same sums as ROSS's ``Rotor.M(Ω)``, ``C(Ω)``, ``K(Ω)``, ``G()`` but not in
    the order of a ``set`` of elements, so bit for bit the same in every process.
    """
    if speed is None and any(_frequency(b) is not None for b in rotor.bearing_elements):
        warnings.warn("model.speed: not given, so the modal basis takes the speed-dependent bearings at 0 rad/s",
                      RuntimeWarning, stacklevel=3)
    return RossMatrices.of(tables_from_rotor(rotor, "", speed), speed)


def _frequency(elm):
    f = getattr(elm, "frequency", None)
    return None if f is None or np.ndim(f) == 0 or len(np.atleast_1d(f)) < 2 else np.asarray(f, dtype=float)


def table_speeds(rotor, speed: float | None, top: float | None = None, keep=()) -> np.ndarray:
    """The speeds [rad/s] at which the bearings and seals are sampled (docs: :mod:`rotorrub.model.ross_cache`)."""
    own = [f for f in (_frequency(b) for b in rotor.bearing_elements) if f is not None]
    at = 0.0 if speed is None else float(speed)
    if not own:
        return np.array([at])
    hi = max(max(float(f.max()) for f in own), 2.0 * at, float(top or 0.0))
    points = [np.linspace(0.0, hi, STEPS), [at], *own, np.asarray(keep, dtype=float)]
    grid = np.unique(np.concatenate([np.asarray(p, dtype=float) for p in points]))
    return grid[(grid >= 0.0) & (grid <= max(hi, float(np.max(keep)) if len(keep) else 0.0))]


def tables_from_rotor(rotor, digest: str, speed: float | None, top: float | None = None, keep=()) -> RossTables:
    """The :class:`~.ross_cache.RossTables` of a ROSS rotor: the sums, the elements' samples, the numbering.

    Checked against ROSS's own ``M(Ω), C(Ω), K(Ω), G()`` at the file's speed to
    :data:`ASSEMBLY_RTOL` of the largest entry; a ROSS whose sums differ more
    (another assembly) gives its own matrices at that speed, frozen, with a
    warning that they may vary in their last bits from run to run.
    """
    at = 0.0 if speed is None else float(speed)
    version = str(getattr(ross_module(), "__version__", "?"))
    n = int(rotor.ndof)
    names: dict[int, str] = {}
    for elm in rotor.elements:
        for name, index in elm.dof_global_index.items():
            names[int(index)] = str(name).rsplit("_", 1)[0]
    axial = tuple(sorted(i for i, name in names.items() if name in AXIAL_TORSIONAL))
    radii = np.full((len(rotor.nodes), 2), np.nan)
    for elm in rotor.shaft_elements:
        if np.isnan(radii[elm.n, 0]):
            radii[elm.n, 0] = float(elm.odl) / 2.0
        if elm.n + 1 < len(rotor.nodes) and np.isnan(radii[elm.n + 1, 1]):
            radii[elm.n + 1, 1] = float(elm.odr) / 2.0
    common = dict(digest=digest, ross_version=version, number_dof=int(rotor.number_dof), n_nodes=len(rotor.nodes),
                  axial_torsional=axial, radii=radii)
    speeds = table_speeds(rotor, speed, top, keep)
    try:
        static = _static_sums(rotor)
        elements = tuple(_element_table(b, speeds) for b in rotor.bearing_elements)
    except (AttributeError, TypeError, ValueError):  # a ROSS whose elements take other arguments
        static = None
    if static is not None:
        tables = RossTables(speeds=speeds, M=static["M"], G=static["G"], K0=static["K"], C0=static["C"],
                            elements=elements, **common)
        M, C, K, _ = tables.at(at)
        if _reproduces(rotor, at, {"M": M, "C": C, "G": tables.G, "K": K}):
            return tables
    warnings.warn(f"model.rotor: rotorrub's element-by-element sum does not reproduce this ROSS's ({version}) "
                  "matrices, so ROSS's own are used, at the model file's speed (bearings frozen); they may differ in "
                  "their last bits from run to run (ROSS sums over a set of elements)", RuntimeWarning, stacklevel=4)
    theirs = {k: np.array(v, dtype=float) for k, v in
              {"M": rotor.M(at), "C": rotor.C(at), "G": rotor.G(), "K": rotor.K(at)}.items()}
    Kb = theirs["K"].copy()
    for elm in rotor.bearing_elements:  # as ross.model_reduction.PseudoModal: no cross-coupled bearing terms
        dofs = list(elm.dof_global_index.values())
        Kb[np.ix_(dofs, dofs)] -= np.asarray(elm.K(at)) * (1 - np.eye(len(dofs)))
    # the frozen rotor as one "element" holding the bearings' diagonal part, so that at() gives K_basis
    return RossTables(speeds=np.array([at]), M=theirs["M"], G=theirs["G"], K0=Kb, C0=theirs["C"],
                      elements=(ElementTable("ROSS's own K(Ω) less its pseudo-modal part", np.arange(n),
                                             (theirs["K"] - Kb)[None] * 1.0, np.zeros((1, n, n)),
                                             np.zeros((1, n, n))),),
                      own_matrices=True, note="ROSS's own matrices", **common)


def _reproduces(rotor, at: float, ours: dict) -> bool:
    theirs = {"M": rotor.M(at), "C": rotor.C(at), "G": rotor.G(), "K": rotor.K(at)}
    for k in "MCGK":
        ref = np.array(theirs[k], dtype=float)
        scale = float(np.abs(ref).max()) if ref.size else 0.0
        if ref.shape != ours[k].shape or np.any(np.abs(ours[k] - ref) > ASSEMBLY_RTOL * scale):
            return False
    return True


def _element_table(elm, speeds: np.ndarray) -> ElementTable:
    kind = "seal" if "seal" in type(elm).__name__.lower() else "bearing"
    dofs = np.asarray(list(elm.dof_global_index.values()), dtype=np.int64)
    const = _frequency(elm) is None
    take = speeds[:1] if const else speeds
    K, C, M = (np.array([np.asarray(getattr(elm, k)(float(s)), dtype=float) for s in take]) for k in "KCM")
    if const:
        K, C, M = (np.repeat(a, speeds.size, axis=0) for a in (K, C, M))
    return ElementTable(f"{kind} at node {elm.n}", dofs, K, C, M)


def tables_from_file(path: Path, digest: str, speed: float | None, top: float | None = None,
                     keep=()) -> RossTables:
    """The tables of a rotor file written by ROSS's ``Rotor.save``, read by ROSS (imported safely)."""
    ross = ross_module((Path(path).resolve().parent,))
    try:
        rotor = ross.Rotor.load(str(path))
    except Exception as exc:  # ROSS raises many kinds on a file it cannot read
        raise ParameterError("model.rotor", f"{str(path)!r}: ROSS cannot load it ({type(exc).__name__}: {exc})") from None
    return tables_from_rotor(rotor, digest, speed, top, keep)


def assemble(rotor, at: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``M, C, G, K`` of ``rotor`` at ``at`` [rad/s], summed element by element in ``rotor.elements`` order.

    ROSS (2.3) sums its base matrices over ``set(elements)``, whose order
    follows the elements' string hashes and so changes from process to process
    (``PYTHONHASHSEED``): where three elements meet at a node (two shaft
    elements and a disk) the entries of ``M`` and ``G`` then differ in their
    last bits from run to run, and so does everything computed from them.
    Here the same element matrices are summed in the order of the rotor's
    lists (shaft elements by node, then disks, bearings, point masses as in
    the file), the bearings' speed-dependent ``M, C, K`` added last (as ROSS's
    ``Rotor.M(Ω)`` does); a ROSS 3 rotor damped globally gets ``C = α M + β K``
    of the elements' sums (bearings apart), as ROSS 3 builds it. Checked
    against ROSS's own matrices to rounding; a
    ROSS whose sums differ more (another assembly) is used as it is, with a
    warning that its matrices may vary in their last bits from run to run.
    """
    try:
        out = _element_sums(rotor, at)
    except (AttributeError, TypeError, ValueError):  # a ROSS whose elements take other arguments
        out = None
    theirs = {"M": rotor.M(at), "C": rotor.C(at), "G": rotor.G(), "K": rotor.K(at)}
    for k in "MCGK":
        ref = np.array(theirs[k], dtype=float)
        scale = float(np.abs(ref).max()) if ref.size else 0.0
        if out is None or ref.shape != out[k].shape or np.any(np.abs(out[k] - ref) > ASSEMBLY_RTOL * scale):
            warnings.warn(f"model.rotor: rotorrub's element-by-element sum does not reproduce this ROSS's "
                          f"({getattr(ross_module(), '__version__', '?')}) {k}, so ROSS's own matrices are used; "
                          "they may differ in their last bits from run to run (ROSS sums over a set of elements)",
                          RuntimeWarning, stacklevel=4)
            return tuple(np.array(theirs[k], dtype=float) for k in "MCGK")
    return out["M"], out["C"], out["G"], out["K"]


def _element_sums(rotor, at: float) -> dict[str, np.ndarray]:
    """``{"M", "C", "G", "K"}``: the element matrices summed in list order, the bearings' at ``at`` last."""
    out = _static_sums(rotor)
    for elm in rotor.bearing_elements:
        dofs = list(elm.dof_global_index.values())
        for k in "MCK":
            out[k][np.ix_(dofs, dofs)] += np.asarray(getattr(elm, k)(at), dtype=float)
    return out


def _static_sums(rotor) -> dict[str, np.ndarray]:
    """``{"M", "C", "G", "K"}`` of every element but the bearings and seals, summed in list order."""
    n = int(rotor.ndof)
    out = {k: np.zeros((n, n)) for k in "MCGK"}
    bearings = {id(b) for b in rotor.bearing_elements}
    for elm in rotor.elements:
        if id(elm) in bearings:
            continue
        dofs = list(elm.dof_global_index.values())
        for k in "MCGK":
            out[k][np.ix_(dofs, dofs)] += np.asarray(getattr(elm, k)(), dtype=float)
    # ROSS 3 damps the rotor globally when asked (C0 = α M0 + β K0, the elements' damping then ignored)
    # or modally (from its eigenvectors: not reproduced here, so ROSS's own matrices are used)
    if getattr(rotor, "modal_damping_ratio", None) is not None:
        raise ValueError("modal damping")
    alpha, beta = float(getattr(rotor, "alpha", 0.0) or 0.0), float(getattr(rotor, "beta", 0.0) or 0.0)
    if alpha != 0.0 or beta != 0.0:
        out["C"] = alpha * out["M"] + beta * out["K"]
    return out


def read_tables(rotor_path: Path, name: str, speed: float | None, top: float | None = None) -> RossTables:
    """The :class:`RossTables` of the rotor file ``rotor_path`` (``name`` as the model file gives it), from the cache
    or read by ROSS (then cached). ``speed`` [rad/s]: the model file's (a sample of the table); ``top``: the
    highest speed wanted (a cached table that stops below it is read again, wider, with a warning)."""
    digest = table_key(rotor_path, name)
    want = max(top or 0.0, speed or 0.0)
    cached, old = find(rotor_path, digest, speed, want)
    if cached is not None:
        return cached
    new_top = None if old is None else max(2.0 * want, old.top)
    tables = tables_from_file(rotor_path, digest, speed, top=new_top if new_top is not None else top,
                              keep=() if old is None else old.speeds)
    if old is not None and not old.covers(want):
        warnings.warn(f"model.rotor: {want * 30 / np.pi:.6g} rpm is above the bearing and seal table of {name} "
                      f"(0 … {old.top * 30 / np.pi:.6g} rpm), so ROSS read it again to extend the table to "
                      f"0 … {tables.top * 30 / np.pi:.6g} rpm", RuntimeWarning, stacklevel=3)
    store(tables, cache_paths(rotor_path, digest))
    return tables


def read_rotor(path: Path, speed: float | None, name: str | None = None) -> RossMatrices:
    """The :class:`RossMatrices` of a rotor file written by ROSS's ``Rotor.save`` at the model file's ``speed``
    [rad/s], from the cache when it holds them (:func:`read_tables`: no ROSS import)."""
    tables = read_tables(Path(path), name or Path(path).name, speed)
    if speed is None and tables.varying() and not tables.own_matrices:
        warnings.warn("model.speed: not given, so the modal basis takes the speed-dependent bearings at 0 rad/s",
                      RuntimeWarning, stacklevel=3)
    return RossMatrices.of(tables, speed)


__all__ = ["ASSEMBLY_RTOL", "AXIAL_TORSIONAL", "RossMatrices", "assemble", "matrices", "read_rotor", "ross_module",
           "read_tables", "table_speeds", "tables_from_file", "tables_from_rotor"]
