"""Truncation you can trust (rotorrub.model.modal, NDofRotor.modal_report; docs/ndof.md §2).

* Reduced and full modes are paired one to one: on the issue's compressor numbers (reduced 244.57 and
  248.98 Hz, full 250.73 and 255.68 Hz) pairing each with its nearest gave 248.98 Hz 0.7 % from 250.73;
  its own partner is 255.68 Hz, 2.6 % away.
* ``modes_needed`` and ``modes = "auto"`` against a linear scan over every number of modes, on a 30-dof
  chain rotor with a strong damper at one end (non-proportional damping, so truncation moves the modes).
* The run summary's warning names the number of modes that fixes it, and none is given once it is fixed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotorrub.model.modal import (band_misses, eigen_comparison, full_eigenvalues, modal_basis, modes_needed,
                                  pair_modes, projected_eigenvalues)
from rotorrub.model.ndof import ContactSpec, build
from rotorrub.model.parameters import ParameterError

HZ = 2 * math.pi


def test_pairs_are_one_to_one_where_the_nearest_would_serve_twice():
    red = 1j * HZ * np.array([244.57, 248.98])
    full = 1j * HZ * np.array([250.73, 255.68])
    rows = eigen_comparison(red - 0.01, full - 0.01)
    assert [round(r["full_frequency"] / HZ, 2) for r in rows] == [250.73, 255.68]
    assert rows[1]["error"] == pytest.approx(248.98 / 255.68 - 1, rel=1e-4)  # −2.6 %, not −0.7 %
    assert pair_modes(red, full) == [(0, 0), (1, 1)]
    # the nearest of each is 250.73 for both: the old pairing's answer
    assert all(int(np.argmin(np.abs(full - lam))) == 0 for lam in red)


def _chain(n=15):
    """``n`` nodes (x, y each) in a chain, anisotropic end springs, a strong damper at node 0, small gyroscopics."""
    N = 2 * n
    M = np.diag(np.repeat(np.linspace(1.0, 2.0, n), 2))
    K = np.zeros((N, N))
    for a in range(n - 1):
        for d in (0, 1):
            i, j = 2 * a + d, 2 * (a + 1) + d
            K[[i, j], [i, j]] += 1e4
            K[i, j] -= 1e4
            K[j, i] -= 1e4
    K[0, 0] += 2e3
    K[1, 1] += 5e3
    K[N - 2, N - 2] += 3e3
    K[N - 1, N - 1] += 3e3
    C = 1e-5 * K
    C[0, 0] += 40.0
    C[1, 1] += 40.0
    G = np.zeros((N, N))
    for a in range(n):
        G[2 * a, 2 * a + 1], G[2 * a + 1, 2 * a] = 0.02, -0.02
    return M, C, G, K


def _scan(M, C, G, K, speed, band, tol=0.01):
    """The fewest modes with every mode in the band within ``tol``, by trying every count."""
    shapes = modal_basis(M, K, None).shapes
    full = full_eigenvalues(M, C, K, G, speed)
    for m in range(1, shapes.shape[1] + 1):
        miss = band_misses(projected_eigenvalues(shapes[:, :m], C, K, G, speed), full, band, tol)
        if not (miss["off"] or miss["missing"]):
            return m
    return None


def test_modes_needed_is_the_linear_scans_answer():
    M, C, G, K = _chain()
    speed = 20.0
    shapes = modal_basis(M, K, None).shapes
    full = full_eigenvalues(M, C, K, G, speed)
    for band in (3 * speed, 6 * speed, 10 * speed):
        want = _scan(M, C, G, K, speed, band)
        assert want is not None and want > 1
        got = modes_needed(shapes, 1, [(C, K, G, speed)], [full], band, 0.01)
        assert got == want, band
        # one mode fewer misses the band
        miss = band_misses(projected_eigenvalues(shapes[:, :got - 1], C, K, G, speed), full, band, 0.01)
        assert miss["off"] or miss["missing"]


def test_modes_auto_and_the_summary_warning():
    M, C, G, K = _chain()
    speed = 20.0
    contact = ContactSpec(dofs=(28, 29), clearance=1e-3, stiffness=1e5)
    auto = build(M, C, G, K, [contact], modes="auto", speed=speed)
    want = _scan(M, C, G, K, speed, 3 * speed)
    assert auto.n_modes == want
    rep = auto.modal_report()
    assert rep["band"]["ok"] and rep["band"]["worst_error"] <= 0.01
    assert not any(line.startswith("warning") for line in auto.summary_notes())
    few = build(M, C, G, K, [contact], modes=want - 1, speed=speed)
    band = few.modal_report()["band"]
    assert not band["ok"] and band["modes_needed"] == want
    warning = [line for line in few.summary_notes() if line.startswith("warning")]
    assert len(warning) == 1 and f"modes = {want} would bring" in warning[0]
    with pytest.raises(ParameterError, match="model.modes: 'auto' needs model.speed"):
        build(M, C, G, K, [contact], modes="auto")
