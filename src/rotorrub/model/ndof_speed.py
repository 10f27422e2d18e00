"""Bearings and seals that follow the speed (docs/ndof.md §2 "Speed-dependent bearings and seals").

A ROSS rotor's bearing and seal coefficients depend on the spin speed; ROSS's convention (``run_modal(speed)``,
``Rotor.K(frequency)``) takes them at the spin speed. The modal basis ``Φ`` and the scales stay those of the
model file's speed (model units are fixed for a model); at each table speed ``Ω_j``
(:class:`~rotorrub.model.ross_cache.RossTables`) the whole ``K(Ω_j)``, ``C(Ω_j)`` are projected on it:

    K̂_j = T² Φᵀ K(Ω_j) Φ,   Ĉ_j = T Φᵀ C(Ω_j) Φ

and between two table speeds ``K̂, Ĉ`` are linear in ``Ω`` (the projection of the linearly interpolated
coefficients). :meth:`SpeedTable.at` gives them at a constant speed (``NDofRotor.replace(speed=…)``,
``linear_state_matrix``, Campbell diagrams); along a run-up the kernels interpolate the same table from the
packed record (:mod:`rotorrub.model.ndof_field`, ``H_NTAB``). The table at the file's speed is the matrices
the model was built with, to the bit. ``bearings = "frozen"`` keeps them at the file's speed at every speed.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .modal import one_blas_thread
from .ross_cache import bracket

MODES = ("follow", "frozen")
RPM = 30.0 / math.pi  # rad/s → rpm


@dataclass(frozen=True, eq=False)
class SpeedTable:
    """The reduced ``K̂(Ω), Ĉ(Ω)`` of a model whose bearings or seals depend on the speed (module docstring).

    ``speeds`` in model units (``Ω T``); ``K, C`` ``(n_speeds, m, m)``; ``mode`` ``"follow"`` or ``"frozen"``
    (then ``K, C`` are ``None`` and only the description is kept); :attr:`tables` the SI tables (full model),
    left out of a pickle (a sweep's worker gets the model with each task) when they come from a rotor file, and
    read from its cache where a worker needs them."""

    def __getstate__(self):
        state = dict(self.__dict__)
        if self.rotor_path:
            state["source"] = None
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)

    @property
    def tables(self):
        """The rotor's :class:`~rotorrub.model.ross_cache.RossTables` (read from the cache after unpickling)."""
        if self.source is None:
            from .ndof_ross import read_tables

            top = None if not self.follows else float(self.speeds[-1]) / self.time_s
            object.__setattr__(self, "source", read_tables(Path(self.rotor_path), self.rotor_name, self.file_speed,
                                                           top=top))
        return self.source

    mode: str
    speeds: np.ndarray | None
    K: np.ndarray | None
    C: np.ndarray | None
    source: object  # RossTables (None after unpickling: read again from the cache on first use, :attr:`tables`)
    time_s: float
    file_speed: float | None  # rad/s
    rotor_path: str = ""
    rotor_name: str = ""
    labels: tuple[str, ...] = field(default=())

    @property
    def follows(self) -> bool:
        return self.mode == "follow"

    def covers(self, speed: float) -> bool:
        """Whether ``speed`` (model units) lies within the table (frozen: always)."""
        return not self.follows or speed <= self.speeds[-1] * (1.0 + 1e-9)

    def at(self, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """``K̂, Ĉ`` at ``speed`` (model units): linear between table speeds, clamped at the ends."""
        a, b, w = bracket(self.speeds, float(speed))
        return self.K[a] + w * (self.K[b] - self.K[a]), self.C[a] + w * (self.C[b] - self.C[a])

    def full_at(self, speed_si: float) -> tuple[np.ndarray, np.ndarray]:
        """The full model's ``C(Ω), K(Ω)`` [SI] at ``speed_si`` (frozen: at the file's speed)."""
        at = speed_si if self.follows else (self.file_speed or 0.0)
        _, C, K, _ = self.tables.at(at)
        return C, K

    def extended(self, speed: float, phi: np.ndarray) -> "SpeedTable":
        """The table read again by ROSS up to above ``speed`` (model units), once (with the cache's warning)."""
        from .ndof_ross import read_tables

        tables = read_tables(Path(self.rotor_path), self.rotor_name, self.file_speed, top=speed / self.time_s)
        return project(tables, phi, self.time_s, self.file_speed, self.rotor_path, self.rotor_name)

    def describe(self) -> dict:
        """Which elements vary and over what range: labels, the table's speed range [rpm] and per element the range
        of its direct stiffness and damping (``kxx``, ``kyy``, ``cxx``, ``cyy``) over it."""
        t = self.tables
        rows = []
        for elm in t.varying():
            rows.append({"element": elm.label,
                         "kxx_N_m": [float(elm.K[:, 0, 0].min()), float(elm.K[:, 0, 0].max())],
                         "kyy_N_m": [float(elm.K[:, 1, 1].min()), float(elm.K[:, 1, 1].max())],
                         "cxx_N_s_m": [float(elm.C[:, 0, 0].min()), float(elm.C[:, 0, 0].max())],
                         "cyy_N_s_m": [float(elm.C[:, 1, 1].min()), float(elm.C[:, 1, 1].max())]})
        return {"mode": self.mode, "varying": rows,
                "table_rpm": [float(t.speeds[0] * RPM), float(t.speeds[-1] * RPM)],
                "file_rpm": None if self.file_speed is None else float(self.file_speed * RPM)}

    def summary(self) -> str:
        """One line for a command's summary."""
        d = self.describe()
        names = [r["element"] for r in d["varying"]]
        shown = ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")
        lo, hi = d["table_rpm"]
        if self.follows:
            return (f"bearings      {len(names)} speed-dependent element{'s' if len(names) != 1 else ''} "
                    f"({shown}) follow the speed (table {lo:.0f} … {hi:.0f} rpm; modal basis at "
                    f"{d['file_rpm'] or 0:.0f} rpm)")
        return (f"bearings      frozen at {d['file_rpm'] or 0:.0f} rpm: {len(names)} speed-dependent element"
                f"{'s' if len(names) != 1 else ''} ({shown}) do not follow the speed")


def project(tables, phi: np.ndarray, time_s: float, file_speed: float | None, rotor_path="", rotor_name="",
            mode: str = "follow") -> SpeedTable | None:
    """The :class:`SpeedTable` of ``tables`` on the basis ``phi`` (``n × m``) with time unit ``time_s``; ``None``
    when no element depends on the speed."""
    varying = tables.varying() if not tables.own_matrices else ()
    if not varying:
        return None
    labels = tuple(e.label for e in varying)
    if any(bool(np.any(e.M != e.M[:1])) for e in varying):
        warnings.warn("model.rotor: a bearing's or seal's mass coefficients depend on the speed; the modal basis "
                      "keeps them at the model file's speed", RuntimeWarning, stacklevel=3)
    if mode == "frozen":
        return SpeedTable("frozen", None, None, None, tables, time_s, file_speed, str(rotor_path), rotor_name, labels)
    K, C = _projections(tables, phi, time_s, file_speed)
    return SpeedTable("follow", tables.speeds * time_s, K, C, tables, time_s, file_speed, str(rotor_path),
                      rotor_name, labels)


def _projections(tables, phi: np.ndarray, time_s: float, file_speed: float | None):
    """``K̂_j, Ĉ_j`` at every table speed: ``Φᵀ K0 Φ`` once plus each element's ``Φ_eᵀ K_e(Ω_j) Φ_e`` (``Φ_e``: the
    basis's rows at its dofs); at the file's speed the whole matrix projected as
    :func:`~rotorrub.model.ndof_build.build` projects it, so that the table gives back the built model's bits."""
    with one_blas_thread():  # the same bits on any BLAS thread count (modal.one_blas_thread)
        K = np.repeat((phi.T @ tables.K0 @ phi)[None], tables.speeds.size, axis=0)
        C = np.repeat((phi.T @ tables.C0 @ phi)[None], tables.speeds.size, axis=0)
        for elm in tables.elements:
            pe = phi[elm.dofs]
            K += np.einsum("di,jde,ek->jik", pe, elm.K, pe, optimize=False)
            C += np.einsum("di,jde,ek->jik", pe, elm.C, pe, optimize=False)
        K *= time_s**2
        C *= time_s
        at = np.nonzero(tables.speeds == (file_speed or 0.0))[0]
        for j in at:
            _, Cj, Kj, _ = tables.at(float(tables.speeds[j]))
            K[j] = time_s**2 * (phi.T @ Kj @ phi)
            C[j] = time_s * (phi.T @ Cj @ phi)
    return K, C


__all__ = ["MODES", "SpeedTable", "project"]
