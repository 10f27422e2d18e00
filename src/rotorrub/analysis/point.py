"""Everything known about one operating point: response, analyses, figure.

The single library call behind ``rotorrub run``: it validates the options,
computes the point (:func:`rotorrub.analysis.pipeline.compute_point`: the run,
its motion, periodicity and peaks, optionally its Lyapunov spectrum) and
optionally has the paper's Fig. 6/9 panel saved by the function the caller
passes as ``figure`` (:func:`rotorrub.plots.point.save_point_figure`: the plot
layer stands above this one, docs/architecture.md).
"""

from __future__ import annotations

from typing import Any

from ..model.parameters import RotorParameters, SimulationSettings
from ..solver.simulate import split_options


def run_operating_point(options: dict[str, Any], *, lyapunov: bool = False, plot_path=None,
                        figure=None) -> dict[str, Any]:
    """Compute, analyse and (optionally) plot one point; return the JSON-ready report.

    ``plot_path``: where ``figure(response, plot_path)`` saves the point's figure.

    The compiled kernels the point needs are loaded first
    (:func:`rotorrub.solver.warmup.load`: only the Lyapunov family's with
    ``lyapunov``), so that ``report["stats"]["elapsed_s"]`` is the integration
    alone and ``report["kernels"]`` the loading (or compiling) apart.
    """
    from ..solver.warmup import load
    from .pipeline import PointAnalyses, compute_point

    model_opts, settings_opts = split_options(options)
    params = RotorParameters(**model_opts)  # validate everything before any work
    settings = SimulationSettings(**settings_opts)
    if lyapunov:
        from . import lyapunov as _declares_its_family  # noqa: F401 - the room registers "lyapunov" on import
    loaded = load(["trajectory"] + (["lyapunov"] if lyapunov else []))
    point = compute_point(params, settings, analyses=PointAnalyses(lyapunov=lyapunov))
    report = point.to_dict()
    report["kernels"] = {
        "load_s": sum(k.seconds for k in loaded.values()),
        "from_cache": all(k.from_cache for k in loaded.values()),
        "families": {name: k.to_dict() for name, k in loaded.items()},
    }
    _save_figure(point, report, plot_path, figure)
    return report


def run_model_point(model, settings_options: dict[str, Any], x0=None, *, lyapunov: bool = False,
                    plot_path=None, figure=None) -> dict[str, Any]:
    """One point of any :class:`~rotorrub.model.interface.Model` (``rotorrub run --model``): the JSON-ready report."""
    from .pipeline import PointAnalyses, compute_point

    settings = SimulationSettings(**settings_options)
    point = compute_point(model, settings, x0, analyses=PointAnalyses(lyapunov=lyapunov))
    report = point.to_dict()
    _save_figure(point, report, plot_path, figure)
    return report


def _save_figure(point, report: dict[str, Any], plot_path, figure) -> None:
    """Have ``figure`` (the plot layer's saver, given from above) save the point's figure at ``plot_path``."""
    if plot_path is None or not point.response.ok:
        return
    if figure is None:
        raise TypeError("plot_path needs figure=, the function that saves it (rotorrub.plots.point.save_point_figure)")
    figure(point.response, plot_path)
    report["plot"] = str(plot_path)
