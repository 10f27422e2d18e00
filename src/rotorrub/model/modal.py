"""Modal truncation of an N-DOF rotor (docs/ndof.md §2): the undamped, non-gyroscopic modes of ``(K, M)``.

As ROSS's pseudo-modal reduction does, the basis is the eigenvectors of the
generalised symmetric problem ``K_s φ = ω² M φ`` (``K_s``: the stiffness
without its non-symmetric part, e.g. without the bearings' cross-coupling;
ROSS drops the bearings' off-diagonal coefficients), mass-normalised
(``Φᵀ M Φ = I``), in increasing ``ω``. Keeping all of them is an exact change
of coordinates; keeping the lowest ``N`` projects ``M, C, G, K`` on them:
``q̈ + Φᵀ(C + Ω G)Φ q̇ + Φᵀ K Φ q = Φᵀ f``.

:func:`modal_basis` builds the basis (refusing a singular or indefinite ``M``
and an ``N`` outside ``1 … n``), on every dof or on those left when the
dofs ``drop`` are exactly decoupled from them (:func:`coupling`: the
axial and torsional dofs of a finite-element rotor, whose undamped rigid
modes would otherwise sit in the basis with Floquet multipliers exactly at 1);
:func:`eigen_comparison` sets the
eigenvalues of the reduced state matrix beside their partners in the full one
(paired one to one, :func:`pair_modes`), which is what a model reports as
"kept" and "truncated"; :func:`band_misses` and :func:`modes_needed` say
whether the modes in a band of interest are within a tolerance and how many
kept modes would make them so (``modes = "auto"``).
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass

import numpy as np

from .parameters import ParameterError


def one_blas_thread():
    """A context with BLAS/LAPACK on one thread (``threadpoolctl``): the basis the same bits on any thread count.

    OpenBLAS splits the reductions of ``eigh`` (and of long products) among its
    threads, so with 2 threads the shapes and frequencies differ in their last
    bits from those with 1 (a Dask worker's), and a model built in one process
    would not be the model built in another.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - a dependency
        return contextlib.nullcontext()
    return threadpool_limits(limits=1, user_api="blas")


@dataclass(frozen=True, eq=False)
class ModalBasis:
    """Mass-normalised shapes ``(n_dofs, n_kept)`` and the undamped frequencies [rad/s] (kept, and all).

    ``dropped``: the dofs left out of the basis (exactly decoupled from the
    others; their rows of ``shapes`` are 0); ``omega_all`` holds the modes of
    the dofs kept in the basis.
    """

    shapes: np.ndarray
    omega: np.ndarray
    omega_all: np.ndarray
    dropped: tuple[int, ...] = ()

    @property
    def n_dofs(self) -> int:
        return self.shapes.shape[0]

    @property
    def n_basis_dofs(self) -> int:
        """The dofs the basis spans (all but :attr:`dropped`)."""
        return self.n_dofs - len(self.dropped)

    @property
    def n_kept(self) -> int:
        return self.shapes.shape[1]

    @property
    def truncated(self) -> bool:
        return self.n_kept < self.n_basis_dofs


def coupling(matrices: dict[str, np.ndarray], drop) -> dict[str, float]:
    """Per matrix the largest ``|entry|`` coupling the dofs ``drop`` to the others (both off-diagonal blocks).

    All 0.0: the dofs ``drop`` are exactly decoupled, their modes are modes of
    their own block and the others' modes do not move them.
    """
    drop = np.asarray(sorted(set(int(d) for d in drop)), dtype=int)
    out = {}
    for name, a in matrices.items():
        a = np.asarray(a)
        keep = np.setdiff1d(np.arange(a.shape[0]), drop)
        if drop.size == 0 or keep.size == 0:
            out[name] = 0.0
            continue
        out[name] = float(max(np.abs(a[np.ix_(keep, drop)]).max(), np.abs(a[np.ix_(drop, keep)]).max()))
    return out


def modal_basis(M: np.ndarray, K_basis: np.ndarray, modes: int | None, field: str = "model.modes",
                drop=()) -> ModalBasis:
    """The lowest ``modes`` (all if ``None``) mass-normalised eigenvectors of ``K_basis φ = ω² M φ``.

    ``M`` must be symmetric positive definite (refused otherwise, naming
    ``model.M``); ``K_basis`` is symmetrised. ``drop``: dofs left out of the
    basis, which must be exactly decoupled from the others in ``M`` and
    ``K_basis`` (:func:`coupling`; a ``ValueError`` otherwise): the modes are
    those of the remaining block, their shapes 0 on ``drop``. ``modes`` must be
    an integer in ``1 … n`` (``n`` the dofs the basis spans; ``field`` names it
    in the refusal). Computed on one BLAS thread (:func:`one_blas_thread`).
    """
    from scipy.linalg import LinAlgError, cholesky, eigh

    n_all = M.shape[0]
    dropped = tuple(sorted(set(int(d) for d in drop)))
    if any(not 0 <= d < n_all for d in dropped):
        raise ValueError(f"drop: dofs {dropped} out of 0 … {n_all - 1}")
    if any(coupling({"M": M, "K_basis": K_basis}, dropped).values()):
        raise ValueError("drop: the dofs to drop are coupled to the others in M or K_basis")
    keep = np.setdiff1d(np.arange(n_all), np.asarray(dropped, dtype=int))
    M_all, M, K_basis = M, M[np.ix_(keep, keep)], K_basis[np.ix_(keep, keep)]
    n = M.shape[0]
    if modes is not None:
        if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)) or not 1 <= modes <= n:
            what = f"the number of dofs ({n})" if not dropped else (
                f"the number of dofs in the basis ({n}: {n_all} less {len(dropped)} decoupled ones)")
            raise ParameterError(field, f"got {modes!r}; allowed: an integer from 1 to {what}")
    if not np.allclose(M_all, M_all.T, rtol=1e-10, atol=1e-14 * np.abs(M_all).max()):
        raise ParameterError("model.M", "not symmetric; allowed: a symmetric positive definite mass matrix")
    try:
        cholesky(M_all, lower=True)
    except LinAlgError:
        raise ParameterError("model.M", "singular or not positive definite (a dof without mass cannot be integrated "
                             "explicitly; condense it out, e.g. by Guyan reduction, or give it a mass)") from None
    Ks = 0.5 * (K_basis + K_basis.T)
    with one_blas_thread():
        w2, shapes = eigh(Ks, M)
    if np.any(w2 < -1e-9 * max(1.0, abs(w2).max())):
        raise ParameterError("model.K", f"has negative eigenvalues (lowest ω² = {w2[0]:.3g}): the rotor is unstable "
                             "at rest; allowed: a positive semi-definite stiffness")
    omega_all = np.sqrt(np.clip(w2, 0.0, None))
    kept = n if modes is None else int(modes)
    # a deterministic sign: the largest entry of each shape positive
    full = np.zeros((n_all, kept))
    full[keep] = shapes[:, :kept]
    for i in range(kept):
        j = int(np.argmax(np.abs(full[:, i])))
        if full[j, i] < 0:
            full[:, i] = -full[:, i]
    return ModalBasis(shapes=full, omega=omega_all[:kept].copy(), omega_all=omega_all, dropped=dropped)


def state_matrix(M: np.ndarray, C: np.ndarray, K: np.ndarray) -> np.ndarray:
    """``A = [[0, I], [−M⁻¹K, −M⁻¹C]]`` of ``M q̈ + C q̇ + K q = 0``."""
    n = M.shape[0]
    Minv_K = np.linalg.solve(M, K)
    Minv_C = np.linalg.solve(M, C)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv_K
    A[n:, n:] = -Minv_C
    return A


def pair_modes(reduced: np.ndarray, full: np.ndarray) -> list[tuple[int, int]]:
    """Reduced and full eigenvalues paired one to one: ``(i, k)`` pairs minimising ``Σ (|λ_i − μ_k| / |μ_k|)²``.

    An assignment (``scipy.optimize.linear_sum_assignment``), so no full
    eigenvalue serves two reduced ones (pairing each with its nearest did, and
    under-reported the error of the one whose own partner is farther). Squared,
    so that two reduced modes below two full ones pair in order (the sums of
    plain distances tie).
    """
    from scipy.optimize import linear_sum_assignment

    reduced, full = np.asarray(reduced), np.asarray(full)
    if reduced.size == 0 or full.size == 0:
        return []
    cost = (np.abs(reduced[:, None] - full[None, :]) / np.maximum(np.abs(full[None, :]), 1e-300)) ** 2
    rows, cols = linear_sum_assignment(cost)
    return sorted(zip(rows.tolist(), cols.tolist()))


def eigen_comparison(reduced: np.ndarray, full: np.ndarray) -> list[dict]:
    """Each eigenvalue of ``reduced`` with positive imaginary part beside its partner in ``full`` (both in rad/s).

    Partners are one to one (:func:`pair_modes`). Returns per kept eigenvalue
    ``{"frequency", "full_frequency", "error", "damping_ratio", "full_damping_ratio"}``:
    damped natural frequencies ``|Im λ|`` [rad/s], the relative error of the
    reduced one, and the damping ratios ``−Re λ/|λ|``; in increasing frequency.
    """
    red = np.asarray(sorted((lam for lam in np.asarray(reduced) if lam.imag > 0), key=lambda z: z.imag))
    fu = np.asarray([lam for lam in np.asarray(full) if lam.imag > 0])
    partner = dict(pair_modes(red, fu))
    rows = []
    for i, lam in enumerate(red):
        k = partner.get(i, -1)
        ref = fu[k] if k >= 0 else np.nan
        rows.append({
            "frequency": float(lam.imag),
            "full_frequency": float(np.imag(ref)),
            "error": float((lam.imag - np.imag(ref)) / np.imag(ref)) if k >= 0 else float("nan"),
            "damping_ratio": float(-lam.real / abs(lam)),
            "full_damping_ratio": float(-np.real(ref) / abs(ref)) if k >= 0 else float("nan"),
        })
    return rows


def full_eigenvalues(M: np.ndarray, C: np.ndarray, K: np.ndarray, G: np.ndarray, speed: float, drop=()) -> np.ndarray:
    """Eigenvalues [rad/s] of the full ``M q̈ + (C + Ω G) q̇ + K q = 0`` on the dofs the basis spans (``drop``: the
    exactly decoupled dofs left out of it, whose modes no basis of the others has)."""
    keep = np.setdiff1d(np.arange(M.shape[0]), np.asarray(sorted(set(int(d) for d in drop)), dtype=int))
    ix = np.ix_(keep, keep)
    return np.linalg.eigvals(state_matrix(M[ix], C[ix] + speed * G[ix], K[ix]))


def projected_eigenvalues(shapes: np.ndarray, C: np.ndarray, K: np.ndarray, G: np.ndarray, speed: float) -> np.ndarray:
    """Eigenvalues [rad/s] of ``M q̈ + (C + Ω G) q̇ + K q = 0`` projected on mass-normalised ``shapes`` (``n × m``)."""
    with one_blas_thread():
        Kr = shapes.T @ K @ shapes
        Dr = shapes.T @ (C + speed * G) @ shapes
    m = shapes.shape[1]
    A = np.zeros((2 * m, 2 * m))
    A[:m, m:] = np.eye(m)
    A[m:, :m] = -Kr
    A[m:, m:] = -Dr
    return np.linalg.eigvals(A)


def band_misses(reduced: np.ndarray, full: np.ndarray, band: float, tol: float) -> dict:
    """How the reduced eigenvalues miss the full ones in the band ``|μ| <= band`` [rad/s].

    A mode is in the band when its natural frequency ``|μ|`` is (a heavily damped high mode, whose damped
    frequency ``Im μ`` may be low, is not); the error is that of the damped natural frequency ``Im λ``.
    ``{"worst": largest relative error of a kept mode in the band, "off": how many are more than ``tol`` off,
    "missing": full modes in the band with no reduced partner}``.
    """
    red = np.asarray(sorted((lam for lam in np.asarray(reduced) if lam.imag > 0), key=lambda z: z.imag))
    fu = np.asarray([lam for lam in np.asarray(full) if lam.imag > 0])
    partner = dict(pair_modes(red, fu))
    errors, paired = [], set()
    for i, lam in enumerate(red):
        k = partner.get(i, -1)
        if k < 0:
            continue
        if abs(lam) <= band or abs(fu[k]) <= band:
            errors.append(abs(lam.imag - fu[k].imag) / fu[k].imag)
            paired.add(k)
    in_band = {k for k, mu in enumerate(fu) if abs(mu) <= band}
    return {"worst": max(errors, default=0.0), "off": sum(e > tol for e in errors),
            "missing": len(in_band - paired)}


def modes_needed(shapes_all: np.ndarray, start: int, matrices: list[tuple[np.ndarray, np.ndarray, np.ndarray, float]],
                 full: list[np.ndarray], band: float, tol: float) -> int | None:
    """The fewest kept modes ``>= start`` with every mode in the band within ``tol`` at every case.

    ``matrices``: per case ``(C, K, G, speed)`` (SI); ``full``: the full model's
    eigenvalues per case. Searched by doubling then bisection (the error falls
    as modes are added); ``None`` when even every mode of ``shapes_all`` misses.
    """
    n = shapes_all.shape[1]

    def ok(m: int) -> bool:
        for (C, K, G, w), mu in zip(matrices, full):
            miss = band_misses(projected_eigenvalues(shapes_all[:, :m], C, K, G, w), mu, band, tol)
            if miss["off"] or miss["missing"]:
                return False
        return True

    lo, hi = max(1, start) - 1, max(1, start)
    while hi < n and not ok(hi):
        lo, hi = hi, min(n, 2 * hi)
    if hi >= n and not ok(n):
        return None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ok(mid):
            hi = mid
        else:
            lo = mid
    return hi


__all__ = ["ModalBasis", "band_misses", "coupling", "eigen_comparison", "full_eigenvalues", "modal_basis", "modes_needed", "one_blas_thread",
           "pair_modes", "projected_eigenvalues", "state_matrix"]
