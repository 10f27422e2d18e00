"""Spectra of the kept window: full (complex) spectrum of the whirl and one-coordinate FFT.

**Full spectrum** (docs/model.md §3). The disc-centre displacement is
``(X, Y) = (φy, −φx)``, so ``Z = X + iY = φy − iφx``. With the time
dependence ``e^{+iωτ}`` a component ``A e^{iωτ}`` of ``Z`` is a circular orbit
run with the spin (forward whirl) when ``ω > 0`` and against it (backward
whirl) when ``ω < 0``. The unbalance forcing ``m e Ω² e^{iθ}`` therefore sits
at ``+Ω``. The spectrum is the windowed DFT of ``Z``::

    S(ω_k) = |Σ_n w_n Z_n e^{−iω_k τ_n}| / Σ_n w_n,     ω_k = 2π k / (N Δτ)

normalised by the coherent gain ``Σ w_n`` so that a pure component
``A e^{iωτ}`` on a bin reads ``A``. Frequencies are **angular** (rad per unit
of the nondimensional time τ, the paper's FFT axis: the spin peak at 6.9 for
Ω = 6.9), signed, and sorted ascending.

**Coordinate spectrum.** The one-sided FFT of one real coordinate (the paper's
plots), normalised so that ``A cos(ωτ + φ)`` reads ``A`` at ``ω``.

**Peaks.** :func:`find_peaks` lists the strongest components with sub-bin
frequency and amplitude. The bin width of a window of length ``L`` is
``2π/L`` (0.035 for 200 periods at Ω = 6.9, docs/model.md §5); each peak is located
in two stages:

1. the exact Hann-window interpolation of an isolated complex tone from the
   magnitudes of the peak bin and its larger neighbour, ``α = |X_{k±1}|/|X_k|``,
   ``δ = ±(2α − 1)/(α + 1)`` bins (the periodic Hann window's DFT is the
   three-tap kernel ``(−¼, ½, −¼)`` on the Dirichlet kernel); for the boxcar
   window a parabola through the log magnitudes;
2. a bounded maximisation of the windowed DTFT magnitude ``|Σ w_n s_n e^{−iωτ_n}|``
   within ±½ bin of that estimate, which is the maximum-likelihood estimate
   for an isolated tone and returns the scalloping-free amplitude.

For a clean tone over 200 periods at 64 samples a period the frequency error is
far below 1e-3 (``tests/test_spectrum.py``).

The samples of :func:`rotorrub.solver.simulate.simulate` are equally spaced in the
spin angle; at constant speed that is equal spacing in τ. For a speed ramp the
mean spacing is used and the spectrum is only an approximation (an order
spectrum would be the right tool).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

WINDOWS = ("hann", "boxcar")
COORDINATES = ("phi_x", "phi_y", "X", "Y", "r")

# Leakage: a local maximum weaker than this many times the window's leakage
# envelope of the stronger peaks around it is leakage, not a component.
_LEAKAGE_MARGIN = 3.0


def leakage_envelope(d, window: str):
    """Upper envelope of the normalised window kernel ``|W(δ)|/W(0)`` at ``d`` bins from a tone.

    Hann: ``|sinc(δ)/(1 − δ²)|`` ≤ ``1/(π|δ||δ² − 1|)`` (first sidelobe 0.027 at
    2.4 bins, −18 dB/octave); boxcar: ``1/(π|δ|)``. Inside the main lobe
    (``|δ| < 2`` Hann, ``< 1`` boxcar) it is 1.
    """
    d = np.abs(np.asarray(d, dtype=float))
    if window == "hann":
        with np.errstate(divide="ignore"):
            env = 1.0 / (np.pi * d * np.abs(d * d - 1.0))
        return np.where(d < 2.0, 1.0, np.minimum(env, 1.0))
    with np.errstate(divide="ignore"):
        env = 1.0 / (np.pi * d)
    return np.where(d < 1.0, 1.0, np.minimum(env, 1.0))


@dataclass
class Spectrum:
    """An amplitude spectrum and what is needed to refine its peaks.

    ``frequency`` (rad per unit τ, ascending; signed for the full spectrum,
    ``≥ 0`` one-sided) and ``amplitude`` (same units as the signal) are the
    bins. ``resolution`` is the bin width ``2π/(N Δτ)``. ``signal`` is the
    (complex or real) sampled signal, ``dt`` its spacing, ``one_sided`` whether
    the amplitude was doubled for a real signal, ``coordinate`` what was
    transformed (``"Z"`` for the full spectrum).
    """

    frequency: np.ndarray
    amplitude: np.ndarray
    resolution: float
    window: str
    coordinate: str
    one_sided: bool
    signal: np.ndarray
    dt: float

    def peaks(self, n: int = 8, **kwargs) -> list[dict]:
        """Shorthand for :func:`find_peaks`."""
        return find_peaks(self, n=n, **kwargs)


def window_weights(n: int, window: str) -> np.ndarray:
    """Periodic (DFT-even) window of length ``n``: ``hann`` ``w = ½ − ½cos(2πk/n)`` or ``boxcar``.

    The last few windows are kept (a study's points all have the same length); a copy is returned.
    """
    if window not in WINDOWS:
        raise ValueError(f"window: got {window!r}; allowed: {', '.join(WINDOWS)}")
    return _window(int(n), window).copy()


@functools.lru_cache(maxsize=8)
def _window(n: int, window: str) -> np.ndarray:
    if window == "hann":
        return 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)
    return np.ones(n)


def _check_window(window):
    if window is None:
        window = "boxcar"
    window = str(window).lower()
    if window in ("rect", "rectangular", "none"):
        window = "boxcar"
    window_weights(1, window)  # validates
    return window


def _spacing(t: np.ndarray) -> float:
    if t.shape[0] < 4:
        raise ValueError(f"response: got {t.shape[0]} samples; allowed: at least 4 (a kept window)")
    return float(t[-1] - t[0]) / (t.shape[0] - 1)


def signal_spectrum(t, signal, window: str = "hann", one_sided: bool | None = None,
                    coordinate: str = "signal", detrend: bool = False) -> Spectrum:
    """Spectrum of samples ``signal`` at equally spaced times ``t`` (the core of the two below).

    A complex signal gives the full two-sided spectrum; a real one the
    one-sided spectrum (``one_sided=None`` chooses by dtype).
    """
    t = np.asarray(t, dtype=float)
    s = np.asarray(signal)
    if one_sided is None:
        one_sided = not np.iscomplexobj(s)
    s = s.astype(float if one_sided else complex)
    if detrend:
        s = s - s.mean()
    window = _check_window(window)
    n = s.shape[0]
    dt = _spacing(t)
    w = window_weights(n, window)
    gain = w.sum()
    if one_sided:
        values = np.fft.rfft(w * s) / gain
        freq = 2.0 * np.pi * np.fft.rfftfreq(n, dt)
        amp = np.abs(values)
        amp[1:] *= 2.0
        if n % 2 == 0:
            amp[-1] *= 0.5  # the Nyquist bin has no mirror
    else:
        values = np.fft.fftshift(np.fft.fft(w * s)) / gain
        freq = 2.0 * np.pi * np.fft.fftshift(np.fft.fftfreq(n, dt))
        amp = np.abs(values)
    return Spectrum(
        frequency=freq,
        amplitude=amp,
        resolution=2.0 * np.pi / (n * dt),
        window=window,
        coordinate=coordinate,
        one_sided=bool(one_sided),
        signal=s,
        dt=dt,
    )


def whirl_signal(response, contact: int = 0) -> np.ndarray:
    """``Z = X + iY = φy − iφx`` of the kept samples (docs/model.md §3); another model: ``x + iy`` at contact ``contact``."""
    from .motion import contact_signals

    return contact_signals(response, contact)[1]


def full_spectrum(response, window: str = "hann", detrend: bool = False, contact: int = 0) -> Spectrum:
    """Full spectrum of the disc-centre whirl ``Z = φy − iφx``: ``+ω`` forward, ``−ω`` backward.

    ``response`` is a :class:`~rotorrub.solver.simulate.Response` (uses ``.t`` and
    ``.y``). The unbalance response sits at ``+Ω``; a backward full annular rub
    shows its whirl at a negative frequency near the stiffened backward natural
    frequency (docs/model.md §4–5). ``contact``: which contact's whirl, for a model with several.
    """
    return signal_spectrum(response.t, whirl_signal(response, contact), window, one_sided=False,
                           coordinate="Z", detrend=detrend)


def coordinate_signal(response, coordinate="phi_y") -> tuple[str, np.ndarray]:
    """``(name, samples)`` of one real coordinate of the kept window.

    ``phi_x``, ``phi_y``, ``X`` (= φy), ``Y`` (= −φx), ``r``, or a state index 0–3.
    """
    y = np.asarray(response.y)
    if isinstance(coordinate, (int, np.integer)) and not isinstance(coordinate, bool):
        if not 0 <= coordinate < y.shape[1]:
            raise ValueError(f"coordinate: got {coordinate!r}; allowed: {', '.join(COORDINATES)} or 0-3")
        return f"y[{coordinate}]", y[:, coordinate]
    table = {
        "phi_x": lambda: y[:, 0],
        "phi_y": lambda: y[:, 1],
        "X": lambda: y[:, 1],
        "Y": lambda: -y[:, 0],
        "r": lambda: np.hypot(y[:, 0], y[:, 1]),
    }
    if coordinate not in table:
        raise ValueError(f"coordinate: got {coordinate!r}; allowed: {', '.join(COORDINATES)} or 0-3")
    return str(coordinate), table[coordinate]()


def coordinate_spectrum(response, coordinate="phi_y", window: str = "hann",
                        detrend: bool | None = None) -> Spectrum:
    """One-sided FFT of one coordinate (the paper's FFT plots, Figs. 6 and 9).

    ``detrend`` (default: only for ``r``) removes the mean first so that the
    static part does not dominate the peak list.
    """
    name, s = coordinate_signal(response, coordinate)
    if detrend is None:
        detrend = name == "r"
    return signal_spectrum(response.t, s, window, one_sided=True, coordinate=name, detrend=detrend)


# ---------------------------------------------------------------- peaks


#: samples per block of :func:`dtft_magnitude`: each block's first phase is exact, the others rotate from it
DTFT_BLOCK = 64


@njit(cache=True, error_model="numpy")
def dtft_magnitude(weighted, dt, omega):
    """``|Σ_n weighted_n e^{−iω n Δτ}|``: the windowed DTFT magnitude at ``ω`` (peak refinement, stage 2).

    ``weighted`` is ``w_n s_n`` (complex). With blocks of :data:`DTFT_BLOCK`
    samples, ``n = b·B + j``: ``Σ_b e^{−iω bBΔτ} Σ_j weighted_{bB+j} ρ_j``,
    where the block phase is ``cos``/``sin`` of ``ω·(bB Δτ)`` and the powers
    ``ρ_j = e^{−iω jΔτ}`` are one table of ``B`` rotations for all blocks
    (rounding about 1e-14, instead of two transcendental calls per sample).
    Each block is summed alone and the block sums added one by one.
    """
    n = weighted.shape[0]
    rot_re = math.cos(omega * dt)
    rot_im = -math.sin(omega * dt)
    pow_re = np.empty(DTFT_BLOCK)
    pow_im = np.empty(DTFT_BLOCK)
    pow_re[0] = 1.0
    pow_im[0] = 0.0
    for j in range(1, DTFT_BLOCK):
        pow_re[j] = pow_re[j - 1] * rot_re - pow_im[j - 1] * rot_im
        pow_im[j] = pow_re[j - 1] * rot_im + pow_im[j - 1] * rot_re
    total_re = 0.0
    total_im = 0.0
    for start in range(0, n, DTFT_BLOCK):
        acc_re = 0.0
        acc_im = 0.0
        for j in range(min(DTFT_BLOCK, n - start)):
            z = weighted[start + j]
            acc_re += z.real * pow_re[j] - z.imag * pow_im[j]
            acc_im += z.real * pow_im[j] + z.imag * pow_re[j]
        arg = omega * (start * dt)
        ph_re = math.cos(arg)
        ph_im = -math.sin(arg)
        total_re += acc_re * ph_re - acc_im * ph_im
        total_im += acc_re * ph_im + acc_im * ph_re
    return math.sqrt(total_re * total_re + total_im * total_im)


def weighted_signal(spectrum: Spectrum) -> tuple[np.ndarray, float]:
    """``(w_n s_n, Σ w_n)`` of ``spectrum``'s samples: what :func:`dtft_magnitude` transforms, and its gain."""
    w = window_weights(spectrum.signal.shape[0], spectrum.window)
    return np.ascontiguousarray(w * spectrum.signal, dtype=np.complex128), float(w.sum())


def _bin_offset(amp: np.ndarray, k: int, window: str) -> float:
    """Sub-bin offset of the peak at bin ``k`` from its neighbours (stage 1)."""
    a0 = amp[k]
    am = amp[k - 1] if k > 0 else 0.0
    ap = amp[k + 1] if k + 1 < amp.shape[0] else 0.0
    if a0 <= 0.0:
        return 0.0
    if window == "hann":
        if ap >= am:
            alpha = ap / a0
            return (2.0 * alpha - 1.0) / (alpha + 1.0)
        alpha = am / a0
        return -(2.0 * alpha - 1.0) / (alpha + 1.0)
    # boxcar: parabola through log magnitudes
    tiny = 1e-300
    lm, l0, lp = math.log(max(am, tiny)), math.log(a0), math.log(max(ap, tiny))
    den = lm - 2.0 * l0 + lp
    if den >= 0.0:
        return 0.0
    return float(np.clip(0.5 * (lm - lp) / den, -0.5, 0.5))


def refine_peak(spectrum: Spectrum, k: int, weighted: tuple[np.ndarray, float] | None = None) -> tuple[float, float]:
    """Sub-bin ``(frequency, amplitude)`` of the local maximum at bin ``k``.

    ``weighted``: :func:`weighted_signal` of ``spectrum`` if already at hand
    (:func:`find_peaks` computes it once for all its peaks).
    """
    from scipy.optimize import minimize_scalar

    amp = spectrum.amplitude
    df = spectrum.resolution
    delta = float(np.clip(_bin_offset(amp, k, spectrum.window), -0.75, 0.75))
    samples, gain = weighted_signal(spectrum) if weighted is None else weighted
    f0 = spectrum.frequency[k] + delta * df
    lo, hi = f0 - 0.5 * df, f0 + 0.5 * df
    if spectrum.one_sided:
        lo = max(lo, 0.0)
    if hi <= lo:
        return float(spectrum.frequency[k]), float(amp[k])
    dt = float(spectrum.dt)
    res = minimize_scalar(
        lambda om: -dtft_magnitude(samples, dt, om),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-7 * df},
    )
    f = float(res.x)
    a = -float(res.fun) / gain
    if spectrum.one_sided and f > 0.5 * df:
        a *= 2.0
    if a < amp[k]:  # the refinement never loses the bin value (a ragged neighbourhood)
        return float(spectrum.frequency[k]), float(amp[k])
    return f, a


def find_peaks(spectrum: Spectrum, n: int = 8, threshold: float = 1e-6) -> list[dict]:
    """The ``n`` strongest components, strongest first: ``[{"frequency", "amplitude"}, ...]``.

    A component is a local maximum of the amplitude that is at least
    ``threshold`` times the strongest and stands out of the leakage of the
    stronger components (more than 3 times the window's leakage envelope
    :func:`leakage_envelope` summed over them). Frequency and
    amplitude are sub-bin estimates (see the module docstring); the frequency
    is signed for the full spectrum (``+`` forward, ``−`` backward whirl).
    """
    if n < 1:
        raise ValueError(f"n: got {n!r}; allowed: an integer >= 1")
    amp = spectrum.amplitude
    if amp.size < 3 or not np.all(np.isfinite(amp)):
        return []
    top = float(amp.max())
    if top <= 0.0:
        return []
    inner = (amp[1:-1] > amp[:-2]) & (amp[1:-1] >= amp[2:])
    cand = np.nonzero(inner)[0] + 1
    if spectrum.one_sided and amp[0] > amp[1]:
        cand = np.append(cand, 0)  # a static part
    cand = cand[amp[cand] >= threshold * top]
    cand = cand[np.argsort(-amp[cand], kind="stable")].tolist()  # strongest first; equal ones in the order above
    accepted: list[int] = []
    for k in cand:
        if accepted:
            idx = np.asarray(accepted)
            dist = np.maximum(np.abs(k - idx) - 0.5, 0.0)  # the tone may sit half a bin closer
            leak = float(np.sum(amp[idx] * leakage_envelope(dist, spectrum.window)))
            if amp[k] <= _LEAKAGE_MARGIN * leak:
                continue
        accepted.append(k)
        if len(accepted) >= 3 * n:
            break
    peaks = []
    weighted = weighted_signal(spectrum) if accepted else None
    for k in accepted:
        if k == 0 and spectrum.one_sided:
            f, a = 0.0, float(amp[0])
        else:
            f, a = refine_peak(spectrum, k, weighted)
        peaks.append({"frequency": f, "amplitude": a})
    peaks.sort(key=lambda d: -d["amplitude"])
    return peaks[:n]



def _warm_kernels() -> None:
    """The spectrum's compiled kernel (the peak refinement's DTFT), for the ``trajectory`` family."""
    dtft_magnitude(np.zeros(1, dtype=np.complex128), 1.0, 1.0)


def _declare_kernels() -> None:
    from ..solver.warmup import register_family

    register_family("trajectory", "", "rotorrub.analysis.spectrum:_warm_kernels", weight=1.0)


_declare_kernels()  # every run's report refines its peaks: part of the trajectory family (rotorrub.solver.warmup)

__all__ = [
    "Spectrum",
    "full_spectrum",
    "coordinate_spectrum",
    "signal_spectrum",
    "find_peaks",
    "leakage_envelope",
    "dtft_magnitude",
    "refine_peak",
    "whirl_signal",
    "window_weights",
]
