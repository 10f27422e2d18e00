"""A self-contained HTML report: every figure, the claims table, parameters, grids, timings.

One file, no network needed to open it: PNG figures are embedded as base64
data (in a 256-colour palette, :func:`web_png`), interactive figures are plotly graphs with plotly.js inlined once (their
data as plotly's typed arrays: :mod:`rotorrub.plots.interactive` keeps them
small). The claims are embedded as JSON (``<script type="application/json"
id="claims-data">``) that ``JSON.parse`` reads back as ``claims.json``'s
``claims``. The page checks itself after loading (``#render-status``: how many
figures and graphs rendered, and any script errors), which the browser test
reads.
"""

from __future__ import annotations

import base64
import html
import io
import json
import re
import unicodedata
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


def _json_default(obj):
    """NumPy scalars and arrays as plain JSON values (as ``claims.json`` writes them)."""
    import numpy as np

    if isinstance(obj, (np.floating, np.integer, np.bool_)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return str(obj)


def script_json(obj) -> str:
    """``obj`` as JSON text safe inside ``<script type="application/json">``.

    The content of a script element is raw text: nothing is HTML-unescaped, so
    the JSON is written as is, except that ``</`` becomes ``<\\/`` (``\\/`` is
    JSON's escape of ``/``), which no end tag can hide in, and ``<!--`` becomes
    ``\\u003c!--`` (it would open the script data's escaped state). Non-finite
    numbers are refused (``JSON.parse`` has none).
    """
    text = json.dumps(obj, allow_nan=False, default=_json_default, ensure_ascii=False)
    return text.replace("</", "<\\/").replace("<!--", "\\u003c!--")


_UNSAFE = re.compile(r"[^A-Za-z0-9._+-]+")


def safe_filename(name: str, max_length: int = 120) -> str:
    """``name`` as one path component: no folders, no hidden file, portable characters only.

    Runs of anything but letters, digits, ``. _ + -`` (a ``/`` or ``\\`` included)
    become ``_``; accents are dropped (NFKD); dots and ``_`` at the ends are removed; the result
    is at most ``max_length`` characters and never empty (``"study"``). The map
    is not one to one (``a/b`` and ``a_b`` both give ``a_b``).

        >>> safe_filename("fig5/quick run")
        'fig5_quick_run'
    """
    text = unicodedata.normalize("NFKD", str(name)).encode("ascii", "ignore").decode("ascii")
    return _UNSAFE.sub("_", text)[:max_length].strip("._") or "study"


def web_png(path: Path) -> bytes:
    """The PNG at ``path`` as the report embeds it: on white, in a 256-colour palette, if that is smaller.

    Plots have few colours; the palette (median cut, no dithering) keeps the
    page's figures within a few levels of the originals at their anti-aliased
    edges and makes them 2–3 times smaller. The files on disk keep full colour.
    """
    from PIL import Image

    raw = Path(path).read_bytes()
    with Image.open(io.BytesIO(raw)) as im:
        rgba = im.convert("RGBA")
    flat = Image.alpha_composite(Image.new("RGBA", rgba.size, (255, 255, 255, 255)), rgba).convert("RGB")
    palette = flat.quantize(colors=256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    buf = io.BytesIO()
    palette.save(buf, format="PNG", optimize=True)
    return buf.getvalue() if buf.tell() < len(raw) else raw


def _img_tag(path: Path, alt: str) -> str:
    data = base64.b64encode(web_png(path)).decode("ascii")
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
        "<h2>Model parameters (defaults, docs/model.md §2)</h2>",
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
            div = pio.to_html(fig.interactive, full_html=False, include_plotlyjs=False,  # plotly.js is in <head>
                              div_id=f"graph-{fig.key}", default_width="100%", default_height="520px")
            parts.append(f"<div class='graph-wrap'><div class='graph'>{div}</div></div>")
    parts.append(f"<script type='application/json' id='claims-data'>{script_json(claims)}</script>")
    parts.append("</body></html>")
    path = Path(path)
    path.write_text("\n".join(parts), encoding="utf-8")
    return path
