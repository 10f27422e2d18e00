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


__all__ = ["run_ramp"]
