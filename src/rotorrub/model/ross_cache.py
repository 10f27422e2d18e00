"""A ROSS rotor file read once: its matrices and its bearings' and seals' K(Ω), C(Ω) tables, cached (docs/ndof.md §3).

Importing ROSS takes 6–20 s; every command on a ``kind = "ross"`` model paid it. ``read_tables`` turns a
rotor file into a :class:`RossTables` once (:func:`rotorrub.model.ndof_ross.read_tables`; that module is the
only place ROSS is imported; this one holds the tables and their cache files and imports neither):

* ``M``, ``G`` and the speed-independent sums ``K0``, ``C0`` of the shaft elements, disks and point masses
  (ROSS 3's global ``C = α M + β K`` included), summed in the rotor's element order (bit for bit the same in
  every process);
* per bearing or seal element (ROSS's ``bearing_elements``, seals included) its dofs and its ``K(Ω)``,
  ``C(Ω)``, ``M(Ω)`` sampled at the table's speeds ``Ω_j`` [rad/s]: the elements' own frequency points,
  201 even steps from 0 to the top and the model file's speed. The top is the larger of the elements' own
  tables' top and twice the file's speed (or the speed asked); between the samples the coefficients are
  interpolated linearly (:meth:`RossTables.at`; ROSS's own splines are smooth, so the steps make that error
  small, and exact at the samples);
* the dof numbering, the axial and torsional dofs and the shaft radius at each node.

The tables are cached, keyed by :func:`rotorrub.model.identity.identify_table`'s digest of the rotor file's
content, its name, the ROSS and rotorrub versions and :data:`FORMAT`, in the user's cache folder
(``$ROTORRUB_CACHE_DIR``, else the platform's: ``~/.cache/rotorrub`` on Linux) under ``ross/``, or, when that
is not writable, beside the model in ``.rotorrub-cache/``; a later command, a sweep's worker, ``info`` and
``plot`` read them without importing ROSS. A speed above the cached top reads the rotor once more with a
wider table, and says so (a ``RuntimeWarning``). A cache file that cannot be read, or is not the file's, is
read again from the rotor file.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: the layout of a cache file: part of the key, so that a new layout never reads an old file
FORMAT = "ross-tables-1"
#: the even steps of a table from 0 to its top
STEPS = 201
#: environment variable naming the cache folder (tests, read-only homes)
CACHE_VARIABLE = "ROTORRUB_CACHE_DIR"
#: a speed above the table's top by more than this fraction of it extends the table
TOP_SLACK = 1e-9


def bracket(speeds: np.ndarray, speed: float) -> tuple[int, int, float]:
    """``(j, j + 1, w)``: ``speed`` between ``speeds[j]`` and ``speeds[j + 1]`` (increasing) at fraction ``w``; the end
    sample with ``w = 0`` outside them (so a value at a sample is that sample's, to the bit)."""
    if speeds.size == 1 or speed <= speeds[0]:
        return 0, 0, 0.0
    if speed >= speeds[-1]:
        return speeds.size - 1, speeds.size - 1, 0.0
    j = int(np.searchsorted(speeds, speed, side="right")) - 1
    return j, j + 1, float((speed - speeds[j]) / (speeds[j + 1] - speeds[j]))


@dataclass(frozen=True)
class ElementTable:
    """One bearing or seal: its ``label`` (``"bearing at node 7"``), dofs and ``K, C, M`` at the table's speeds."""

    label: str
    dofs: np.ndarray  # (d,)
    K: np.ndarray  # (n_speeds, d, d)
    C: np.ndarray
    M: np.ndarray

    def varies(self) -> bool:
        """Whether any coefficient differs between two speeds of the table."""
        return any(bool(np.any(a != a[:1])) for a in (self.K, self.C, self.M))


@dataclass(frozen=True, eq=False)
class RossTables:
    """What a rotor file gives rotorrub (module docstring); ``speeds`` increasing, [rad/s]."""

    digest: str
    ross_version: str
    speeds: np.ndarray
    M: np.ndarray
    G: np.ndarray
    K0: np.ndarray
    C0: np.ndarray
    elements: tuple[ElementTable, ...]
    number_dof: int
    n_nodes: int
    axial_torsional: tuple[int, ...]
    radii: np.ndarray  # (n_nodes, 2): outer radius of the element starting at the node, of the one ending there
    own_matrices: bool = False  # ROSS's own matrices at one speed (rotorrub's sums did not reproduce them)
    note: str = field(default="", compare=False)

    @property
    def top(self) -> float:
        return float(self.speeds[-1])

    def covers(self, speed: float) -> bool:
        return self.own_matrices or not self.varying() or speed <= self.top * (1.0 + TOP_SLACK)

    def varying(self) -> tuple[ElementTable, ...]:
        """The elements whose coefficients depend on the speed."""
        return tuple(e for e in self.elements if e.varies())

    def weights(self, speed: float) -> tuple[int, int, float]:
        return bracket(self.speeds, speed)

    def element_at(self, elm: ElementTable, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``K, C, M`` of ``elm`` at ``speed``: linear between the samples, the sample itself at a sample."""
        a, b, w = self.weights(speed)
        return tuple(x[a] + w * (x[b] - x[a]) for x in (elm.K, elm.C, elm.M))

    def at(self, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``M, C, K, K_basis`` of the whole rotor at ``speed`` [rad/s], bearings and seals added in file order.

        ``K_basis`` is ``K`` without the elements' off-diagonal coefficients (ROSS's ``PseudoModal``)."""
        M, C, K = self.M.copy(), self.C0.copy(), self.K0.copy()
        Kb = self.K0.copy()
        for elm in self.elements:
            ke, ce, me = self.element_at(elm, speed)
            ix = np.ix_(elm.dofs, elm.dofs)
            M[ix] += me
            C[ix] += ce
            K[ix] += ke
            Kb[ix] += ke * np.eye(len(elm.dofs))
        return M, C, K, Kb

    # ------------------------------------------------ the cache file

    def save(self, path: Path) -> None:
        """Write the tables to ``path`` (``.npz``) atomically (a temporary file in the same folder, renamed)."""
        arrays = {"format": np.array(FORMAT), "digest": np.array(self.digest), "ross_version": np.array(self.ross_version),
                  "speeds": self.speeds, "M": self.M, "G": self.G, "K0": self.K0, "C0": self.C0,
                  "sizes": np.array([self.number_dof, self.n_nodes, int(self.own_matrices)]),
                  "axial_torsional": np.asarray(self.axial_torsional, dtype=np.int64), "radii": self.radii,
                  "labels": np.array([e.label for e in self.elements] or [""]), "note": np.array(self.note)}
        for i, e in enumerate(self.elements):
            arrays[f"e{i}_dofs"], arrays[f"e{i}_K"], arrays[f"e{i}_C"], arrays[f"e{i}_M"] = e.dofs, e.K, e.C, e.M
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as fh:
                np.savez(fh, **arrays)
            os.replace(tmp, path)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise

    @classmethod
    def load(cls, path: Path, digest: str) -> "RossTables | None":
        """The tables in ``path`` if it is a readable cache file of ``digest`` in this :data:`FORMAT`, else None."""
        try:
            with np.load(path, allow_pickle=False) as d:
                if str(d["format"]) != FORMAT or str(d["digest"]) != digest:
                    return None
                number_dof, n_nodes, own = (int(x) for x in d["sizes"])
                labels = [str(x) for x in d["labels"]]
                n_el = sum(1 for k in d.files if k.endswith("_dofs"))
                elements = tuple(ElementTable(labels[i], d[f"e{i}_dofs"], d[f"e{i}_K"], d[f"e{i}_C"], d[f"e{i}_M"])
                                 for i in range(n_el))
                return cls(digest=digest, ross_version=str(d["ross_version"]), speeds=d["speeds"], M=d["M"],
                           G=d["G"], K0=d["K0"], C0=d["C0"], elements=elements, number_dof=number_dof,
                           n_nodes=n_nodes, axial_torsional=tuple(int(x) for x in d["axial_torsional"]),
                           radii=d["radii"], own_matrices=bool(own), note=str(d["note"]))
        except (OSError, ValueError, KeyError, EOFError, IndexError):
            return None
        except Exception:  # a damaged zip (BadZipFile) and the like: read the rotor file again
            return None


def user_cache_dir() -> Path:
    """``$ROTORRUB_CACHE_DIR``, else the platform's user cache folder for rotorrub."""
    given = os.environ.get(CACHE_VARIABLE)
    if given:
        return Path(given)
    try:
        from platformdirs import user_cache_dir as _platform
        return Path(_platform("rotorrub", appauthor=False))
    except ImportError:
        if sys.platform == "darwin":
            return Path.home() / "Library" / "Caches" / "rotorrub"
        if os.name == "nt":
            return Path(os.environ.get("LOCALAPPDATA", Path.home())) / "rotorrub" / "Cache"
        return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "rotorrub"


def cache_paths(rotor_path: Path, digest: str) -> list[Path]:
    """Where the tables of ``digest`` may lie, in order: the user's cache folder, beside the model."""
    name = f"{digest[:32]}.npz"
    return [user_cache_dir() / "ross" / name, Path(rotor_path).resolve().parent / ".rotorrub-cache" / name]


def table_key(rotor_path: Path, name: str) -> str:
    """The cache key: the identity digest of the rotor file (content, name), the versions and :data:`FORMAT`."""
    from .identity import identify_table

    table = {"model": {"kind": "ross", "rotor": name}}
    return identify_table(table, Path(rotor_path).resolve().parent, {"cache_format": FORMAT}).digest


def find(rotor_path: Path, digest: str, speed: float | None, want: float) -> tuple[RossTables | None, RossTables | None]:
    """``(tables, older)``: cached tables that serve a model file at ``speed`` up to ``want`` [rad/s] (:func:`usable`),
    else ``None`` and the cached tables that do not (``None`` if none), whose speeds a new table keeps."""
    old = None
    for path in cache_paths(rotor_path, digest):
        tables = RossTables.load(path, digest)
        if tables is None:
            continue
        if usable(tables, speed, want):
            return tables, None
        old = tables
    return None, old


def usable(tables: RossTables, speed: float | None, want: float) -> bool:
    """Whether cached ``tables`` serve a model file at ``speed`` wanting speeds up to ``want``: ROSS's own matrices
    only at their one speed; constant bearings at any; varying ones when the table reaches ``want`` and holds the
    file's speed as a sample (the modal basis is taken there, exactly)."""
    at = 0.0 if speed is None else float(speed)
    if tables.own_matrices:
        return bool(tables.speeds[0] == at)
    if not tables.varying():
        return True
    return tables.covers(want) and bool(np.any(tables.speeds == at))


def store(tables: RossTables, paths: list[Path]) -> Path | None:
    for path in paths:
        try:
            tables.save(path)
            return path
        except OSError:
            continue
    warnings.warn(f"model.rotor: no writable cache folder ({', '.join(str(p.parent) for p in paths)}); the next "
                  "command reads the rotor with ROSS again", RuntimeWarning, stacklevel=4)
    return None


__all__ = ["CACHE_VARIABLE", "FORMAT", "ElementTable", "RossTables", "bracket", "cache_paths", "find", "store", "table_key",
           "user_cache_dir"]
