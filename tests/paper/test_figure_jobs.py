"""The reproduction's figures drawn on worker processes: the same files as drawn here, the report's PNG with them."""

from __future__ import annotations

import numpy as np

from rotorrub.analysis.campbell import campbell
from rotorrub.model.parameters import RotorParameters
from rotorrub.paper.figure_jobs import FigureJob, render, render_all
from rotorrub.paper.report import web_png
from rotorrub.plots.campbell import plot_campbell
from rotorrub.plots.paper import friction_law_figure


def _jobs():
    result = campbell(np.linspace(0.0, 8.0, 41), RotorParameters(speed=1.0))
    return [FigureJob("friction", friction_law_figure),
            FigureJob("campbell", plot_campbell, (result,), {"title": "Campbell"})]


def test_figures_drawn_on_workers_are_the_files_drawn_here(tmp_path):
    here, there = tmp_path / "here", tmp_path / "there"
    here.mkdir()
    there.mkdir()
    serial = render_all(_jobs(), here, workers=0)
    parallel = render_all(_jobs(), there, workers=2)
    assert list(parallel) == ["friction", "campbell"]  # in the jobs' order
    for key in serial:
        assert serial[key].png.read_bytes() == parallel[key].png.read_bytes()
        assert serial[key].svg.stat().st_size > 1000 and parallel[key].svg.stat().st_size > 1000
        assert parallel[key].web_png == web_png(parallel[key].png)


def test_a_rendered_png_is_the_figure_saved_directly(tmp_path):
    """Freezing the layout for the SVG happens after the PNG: the PNG is what savefig alone writes."""
    job = _jobs()[1]
    done = render(job, tmp_path)
    fig = job.build(*job.args, **job.kwargs)
    fig.savefig(tmp_path / "direct.png", dpi=job.dpi)
    assert done.png.read_bytes() == (tmp_path / "direct.png").read_bytes()
    assert b"<svg" in done.svg.read_bytes()[:2000]
