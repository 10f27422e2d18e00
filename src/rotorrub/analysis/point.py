"""Everything known about one operating point: response, analyses, figure.

The single library call behind ``rotorrub run``: it validates the options,
simulates (:func:`rotorrub.solver.simulate.simulate`), analyses the kept window
(:func:`rotorrub.analysis.pipeline.analyse`), optionally computes the Lyapunov
spectrum, and optionally draws the paper's Fig. 6/9 panel.
"""

from __future__ import annotations

from typing import Any

from ..model.parameters import RotorParameters, SimulationSettings
from ..solver.simulate import simulate, split_options


def run_operating_point(options: dict[str, Any], *, lyapunov: bool = False, plot_path=None) -> dict[str, Any]:
    """Simulate, analyse and (optionally) plot one point; return the JSON-ready report."""
    model_opts, settings_opts = split_options(options)
    params = RotorParameters(**model_opts)  # validate everything before any work
    settings = SimulationSettings(**settings_opts)
    response = simulate(params, settings)
    report = response.to_dict()
    lyap = None
    if lyapunov and response.ok:
        from .lyapunov import lyapunov_spectrum

        lyap = lyapunov_spectrum(params, settings)
    if response.ok:
        from .pipeline import analyse

        report.update(analyse(response, lyapunov=lyap))
    else:
        report.update({"motion": None, "periodicity": None, "peaks": [], "lyapunov": None})
    if not lyapunov:
        report["lyapunov"] = None
    if plot_path is not None and response.ok:
        from ..plots.point import save_point_figure

        save_point_figure(response, plot_path)
        report["plot"] = str(plot_path)
    return report
