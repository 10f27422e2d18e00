"""Spectrogram of a run-up / coast-down: short-time full spectra against the instantaneous speed.

The way a run-up waterfall is recorded on a machine: the whirl
``Z = φy − iφx`` (docs/model.md §3) is cut into windows of ``window`` revolutions,
``hop`` revolutions apart, and each window's **full spectrum** is taken
(``+ω`` forward whirl, ``−ω`` backward; :mod:`rotorrub.analysis.spectrum`)::

    S_j(ω) = |Σ_n w_n Z_n e^{−iωτ_n}| / Σ_n w_n

with the periodic Hann window ``w``, so a component ``A e^{iωτ}`` reads ``A``
(:func:`rotorrub.analysis.spectrum.signal_spectrum`, an FFT), and is
interpolated onto one common frequency axis for all windows. A ramp's samples
are equally spaced in spin angle, not in time: the FFT takes the window's mean
spacing, which is off by ``±½·Ω̇·L/Ω̂`` of the speed change over the window
(2 % for 32 revolutions at ``Ω̇ = 5·10⁻³`` near ``Ω̂ = 5``), less than the
smearing the speed change itself causes. The frequency resolution of a window is
about ``2π/L`` (``L`` its duration, ``≈ window·2π/Ω̂``), i.e. ``Ω̂/window``: the
unbalance line sits at ``+Ω̂`` and moves with the speed; a backward full rub
shows near the stiffened backward natural frequency (docs/model.md §4).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis.spectrum import signal_spectrum
from ..model.parameters import ParameterError
from .runup import RampResponse


@dataclass
class Spectrogram:
    """``amplitude`` ``(n_windows, n_frequencies)`` at ``speed`` (window centres) and ``frequency`` (signed)."""

    speed: np.ndarray
    time: np.ndarray
    frequency: np.ndarray
    amplitude: np.ndarray
    window: int
    hop: int

    def peak_frequency(self) -> np.ndarray:
        """The strongest frequency of each window (signed)."""
        return self.frequency[np.argmax(self.amplitude, axis=1)]


def spectrogram(response: RampResponse, window: int = 32, hop: int | None = None,
                max_frequency: float | None = None, n_frequencies: int = 801, contact: int = 0) -> Spectrogram:
    """Short-time full spectra of ``response`` (module docstring).

    ``response``: the built-in's :class:`RampResponse` or a model's
    (:class:`rotorrub.transients.model_ramp.ModelRampResponse`): the signal is its ``whirl(contact)``
    (the disc's ``Z``, or ``x + iy`` at a model's contact), in the response's own units.

    ``window`` and ``hop`` (default ``window // 2``) in revolutions; the
    frequency axis spans ``±max_frequency`` (default ``3·max(speed)``) in
    ``n_frequencies`` points.
    """
    for name, value, low in (("window", window, 4), ("n_frequencies", n_frequencies, 3)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
            raise ParameterError(name, f"got {value!r}; allowed: an integer >= {low}")
    hop = max(1, window // 2) if hop is None else hop
    if isinstance(hop, bool) or not isinstance(hop, (int, np.integer)) or hop < 1:
        raise ParameterError("hop", f"got {hop!r}; allowed: an integer >= 1")
    spp = response.settings.samples_per_period
    n_rev = response.t.shape[0] // spp
    if n_rev < window:
        raise ParameterError("window", f"got {window} revolutions; allowed: at most the {n_rev} of the ramp")
    top = 3.0 * max(response.speed_from, response.speed_to) if max_frequency is None else float(max_frequency)
    freq = np.linspace(-top, top, n_frequencies)
    z = response.whirl(contact)
    starts = np.arange(0, n_rev - window + 1, hop)
    amp = np.empty((starts.shape[0], freq.shape[0]))
    centre = np.empty(starts.shape[0])
    for j, k in enumerate(starts):
        a, b = k * spp, (k + window) * spp
        tau = response.t[a:b]
        spec = signal_spectrum(tau, z[a:b], "hann", one_sided=False, coordinate="Z")
        amp[j] = np.interp(freq, spec.frequency, spec.amplitude, left=np.nan, right=np.nan)
        centre[j] = 0.5 * (tau[0] + tau[-1])
    return Spectrogram(speed=response.instantaneous_speed(centre), time=centre, frequency=freq,
                       amplitude=amp, window=int(window), hop=int(hop))


__all__ = ["Spectrogram", "spectrogram"]
