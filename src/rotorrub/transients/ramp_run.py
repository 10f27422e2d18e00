"""The one library call behind ``rotorrub runup``: validate the options, ramp, write the store (docs/transients.md).

The ramp itself is :func:`rotorrub.transients.runup.ramp`; its store
:mod:`rotorrub.transients.ramp_store`. The figure is drawn by the plot layer,
above this one: the caller passes its saver as ``figure`` (docs/architecture.md).
"""

from __future__ import annotations

from typing import Any

from ..model.parameters import ParameterError, RotorParameters, SimulationSettings
from ..store.identity import builtin_identity
from .ramp_store import save_ramp
from .runup import _integer, _positive, ramp


def run_ramp(options: dict[str, Any], speed_from, speed_to, rate, lead_in=200, plot_path=None,
             out=None, figure=None) -> dict[str, Any]:
    """The one library call behind ``rotorrub runup``: validate, ramp, store; the JSON-ready report.

    ``out``: a new ramp store (:func:`rotorrub.transients.ramp_store.save_ramp`); ``plot_path``: where
    ``figure(response, plot_path)`` — the plot layer's saver, given by the caller above
    (:func:`rotorrub.plots.runup.save_ramp_figure`) — saves the trace and its spectrogram.
    """
    from ..solver.simulate import split_options

    model_opts, settings_opts = split_options(options)
    for key in ("speed", "speed_rate", "periods", "keep"):
        if key in model_opts or key in settings_opts:
            raise ParameterError(key, "not an option of a ramp; allowed: --from, --to, --rate")
    a, b = _positive("from", speed_from), _positive("to", speed_to)
    params = RotorParameters(speed=a, **model_opts)
    settings = SimulationSettings(**settings_opts)
    lead = _integer("lead_in", lead_in)
    response = ramp(params, a, b, rate, settings, lead_in=lead)
    report = response.to_dict()
    if out is not None:  # the samples, for `rotorrub plot RAMP.zarr --kind spectrogram`
        report["out"] = str(save_ramp(response, out, builtin_identity(params.to_dict()).to_attrs()))
    if plot_path is not None and response.speed.size:
        if figure is None:
            raise TypeError("plot_path needs figure=, the function that saves it (rotorrub.plots.runup.save_ramp_figure)")
        figure(response, plot_path)
        report["plot"] = str(plot_path)
    return report


def run_model_ramp(model, speed_from, speed_to, rate, settings_options: dict[str, Any] | None = None, lead_in=200,
                   x0=None, identity: dict | None = None, plot_path=None, out=None, figure=None) -> dict[str, Any]:
    """The one library call behind ``rotorrub runup --model``: any model's ramp, its store and figure; the report.

    ``speed_from``, ``speed_to``, ``rate``: what the user typed (``"500 rpm"``, ``"100 rpm/s"``, or numbers in
    model units; :func:`rotorrub.transients.model_ramp.ramp_speeds`); ``identity``: the model file's identity
    (:func:`rotorrub.model.identity.identify_file`), recorded in the store ``out``
    (:func:`rotorrub.transients.ramp_store.save_model_ramp`); ``figure(response, plot_path)``: the plot layer's
    saver (:func:`rotorrub.plots.runup.save_model_ramp_figure`). The report is :meth:`ModelRampResponse.to_dict`
    with ``si`` (rpm, rpm/s, µm, N, and the spectrogram's strongest line per window in Hz against rpm) where the
    model has scales.
    """
    from .model_ramp import model_ramp, ramp_speeds, si_report
    from .ramp_store import save_model_ramp

    options = dict(settings_options or {})
    for key in ("speed", "speed_rate", "periods", "keep"):
        if key in options:
            raise ParameterError(key, "not an option of a ramp; allowed: --from, --to, --rate")
    a, b, r = ramp_speeds(model, speed_from, speed_to, rate)
    settings = SimulationSettings(**options)
    response = model_ramp(model, a, b, r, settings, lead_in=_integer("lead_in", lead_in), x0=x0)
    report = response.to_dict()
    si = si_report(response)
    if si is not None:
        si["spectrogram"] = _spectrogram_lines(response)
        report["si"] = si
    if out is not None:
        report["out"] = str(save_model_ramp(response, out, identity))
    if plot_path is not None and response.speed.size:
        if figure is None:
            raise TypeError("plot_path needs figure=, the function that saves it "
                            "(rotorrub.plots.runup.save_model_ramp_figure)")
        figure(response, plot_path)
        report["plot"] = str(plot_path)
    return report


def run_model_rate(model, settings_options: dict[str, Any] | None = None, x0=None, plot_path=None,
                   figure=None) -> dict[str, Any]:
    """``rotorrub run --model`` with a ``speed_rate``: the ramp from the model's speed for ``periods`` revolutions.

    ``θ(t) = Ω₀t + Ω̇t²/2`` from ``x0`` with no lead-in: after ``periods`` revolutions (``θ = 2π·periods``) the
    speed is ``sqrt(Ω₀² + 4π Ω̇ periods)``; the report is :func:`run_model_ramp`'s (a transient, summarised per
    revolution, not a steady point). ``keep`` is not used.
    """
    import math

    options = dict(settings_options or {})
    options.pop("keep", None)
    periods = SimulationSettings(**options).periods
    options.pop("periods", None)
    a, rate = float(model.speed), float(model.speed_rate)
    end2 = a * a + 4.0 * math.pi * rate * periods
    if not end2 > 0.0:
        raise ParameterError("speed_rate", f"got {rate!r}: the speed would reach zero within the {periods} periods; "
                                           "allowed: a rate that keeps the speed > 0, or fewer --periods")
    b = math.sqrt(end2) * (1.0 + 1e-12 * (1 if rate > 0 else -1))  # the last revolution is whole
    return run_model_ramp(model.replace(speed_rate=0.0), a, b, abs(rate), options, lead_in=0, x0=x0,
                          plot_path=plot_path, figure=figure)


def _spectrogram_lines(response) -> list[dict[str, Any]]:
    """Per contact, the strongest line of each spectrogram window: ``speed_rpm`` and ``peak_hz`` (signed)."""
    from .spectrogram import spectrogram

    n_rev = response.speed.size
    if n_rev < 8:
        return []
    T = response.model.scales.time_s
    out = []
    for c in range(len(response.contact_names)):
        sg = spectrogram(response, window=min(32, max(4, n_rev // 4)), contact=c)
        out.append({"speed_rpm": [float(v) * 30.0 / 3.141592653589793 / T for v in sg.speed],
                    "peak_hz": [float(v) / (2.0 * 3.141592653589793 * T) for v in sg.peak_frequency()]})
    return out


__all__ = ["run_model_ramp", "run_model_rate", "run_ramp"]
