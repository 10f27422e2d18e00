"""A self-contained HTML report: every figure, the claims table, parameters, grids, timings.

One file, no network needed to open it: PNG figures are embedded as base64
data, interactive figures are plotly graphs with plotly.js inlined once. The
page checks itself after loading (``#render-status``: how many figures and
graphs rendered, and any script errors), which the browser test reads.
"""

from __future__ import annotations

import base64
import html
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class ReportFigure:
    """One figure of the report: a static image and, optionally, an interactive graph."""

    key: str
    title: str
    caption: str
    png: Path
    vector: Path | None = None
    interactive: Any = None  # a plotly Figure
    extra_png: list[Path] = field(default_factory=list)


_CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 0 auto; max-width: 1180px;
       padding: 0 1.2em 3em; color: #222; line-height: 1.45; }
h1 { margin-top: 1em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .6em 0; font-size: .92em; }
th, td { border: 1px solid #ccc; padding: .3em .55em; text-align: left; vertical-align: top; }
th { background: #f3f3f3; }
td.agrees { background: #e6f4e6; } td.agrees-within-FFT-resolution, td.agrees-in-part { background: #eef6e0; }
td.differs { background: #fbe9e7; } td.depends { background: #fff6df; }
figure { margin: 1.2em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: .9em; color: #444; margin-top: .3em; }
.graph { width: 100%; height: 520px; border: 1px solid #ddd; margin-top: .6em; }
code { background: #f5f5f5; padding: 0 .2em; } .meta td:first-child { font-weight: 600; }
nav a { margin-right: .8em; }
"""

_CHECK_SCRIPT = """
(function () {
  var errors = [];
  window.addEventListener('error', function (e) { errors.push(String(e.message || e)); });
  window.addEventListener('load', function () {
    setTimeout(function () {
      var imgs = Array.prototype.slice.call(document.querySelectorAll('figure img'));
      var okImgs = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
      var graphs = Array.prototype.slice.call(document.querySelectorAll('.graph'));
      var okGraphs = graphs.filter(function (g) { return g.querySelector('.main-svg') !== null; }).length;
      var s = document.getElementById('render-status');
      s.setAttribute('data-images', imgs.length); s.setAttribute('data-images-ok', okImgs);
      s.setAttribute('data-graphs', graphs.length); s.setAttribute('data-graphs-ok', okGraphs);
      s.setAttribute('data-errors', JSON.stringify(errors));
      s.textContent = okImgs + '/' + imgs.length + ' figures and ' + okGraphs + '/' + graphs.length +
        ' interactive graphs rendered' + (errors.length ? '; errors: ' + errors.join('; ') : '');
    }, 300);
  });
})();
"""


def _img_tag(path: Path, alt: str) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


def _table(rows: list[list[Any]], header: list[str], classes: list[str] | None = None) -> str:
    out = ["<table><thead><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr></thead><tbody>"]
    for i, row in enumerate(rows):
        cells = []
        for j, cell in enumerate(row):
            cls = ""
            if classes is not None and j == len(row) - 1 and classes[i]:
                cls = f' class="{classes[i]}"'
            cells.append(f"<td{cls}>{html.escape(str(cell))}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody></table>")
    return "".join(out)


def claims_table_html(claims: list[dict]) -> str:
    from .claims import verdict_text

    rows, classes = [], []
    for c in claims:
        rows.append([c["id"], c["statement"], c["paper"], c["ours"], c.get("note", ""), verdict_text(c)])
        cls = c["verdict"].replace(" ", "-")
        if c.get("depends_on"):
            cls += " depends"
        classes.append(cls)
    return _table(rows, ["claim", "statement (paper)", "paper", "ours", "how measured / note", "verdict"], classes)


def write_report(
    path: Path,
    *,
    title: str,
    intro: str,
    figures: list[ReportFigure],
    claims: list[dict],
    meta: dict[str, Any],
    parameters: dict[str, Any],
    studies: list[dict[str, Any]],
) -> Path:
    """Write the single-file report to ``path`` and return it."""
    import plotly.io as pio
    from plotly.offline import get_plotlyjs

    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title><style>{_CSS}</style>",
        f"<script>{_CHECK_SCRIPT}</script>",
        f"<script type='text/javascript'>{get_plotlyjs()}</script>",
        "</head><body>",
        f"<h1>{html.escape(title)}</h1><p>{intro}</p>",
        "<p id='render-status'>checking figures…</p>",
        "<nav>" + "".join(f"<a href='#{f.key}'>{html.escape(f.key)}</a>" for f in figures) + "<a href='#claims'>claims</a></nav>",
        "<h2>Run</h2>",
        _table([[k, v] for k, v in meta.items()], ["item", "value"]).replace("<table>", "<table class='meta'>", 1),
        "<h2 id='claims'>The paper's quantitative claims</h2>",
        claims_table_html(claims),
        "<h2>Model parameters (defaults, MODEL.md §2)</h2>",
        _table([[k, v] for k, v in parameters.items()], ["parameter", "value"]),
        "<h2>Studies: grids, strategies, tolerances</h2>",
        _table([[s["name"], s["figure"], s["grid"], s["points"], s["strategy"], s["settings"], s["elapsed"]] for s in studies],
               ["study", "figure", "grid", "points", "initial state", "settings", "time"]),
    ]
    for fig in figures:
        parts.append(f"<h2 id='{fig.key}'>{html.escape(fig.title)}</h2><figure>")
        parts.append(_img_tag(fig.png, fig.title))
        for extra in fig.extra_png:
            parts.append(_img_tag(extra, fig.title))
        parts.append(f"<figcaption>{fig.caption}</figcaption></figure>")
        if fig.interactive is not None:
            div = pio.to_html(fig.interactive, full_html=False, include_plotlyjs=False,
                              div_id=f"graph-{fig.key}", default_width="100%", default_height="520px")
            parts.append(f"<div class='graph-wrap'><div class='graph'>{div}</div></div>")
    parts.append(f"<script type='application/json' id='claims-data'>{html.escape(json.dumps(claims))}</script>")
    parts.append("</body></html>")
    path = Path(path)
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
