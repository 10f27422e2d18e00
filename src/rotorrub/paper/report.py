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
    web_png: bytes | None = None  # ``png`` as embedded (:func:`web_png`), if already made


_CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 0 auto; max-width: 1180px;
       padding: 0 1.2em 3em; color: #222; line-height: 1.45; overflow-wrap: anywhere; }
h1 { margin-top: 1em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table { border-collapse: collapse; margin: .6em 0; font-size: .92em; max-width: 100%; }
table.claims { table-layout: fixed; width: 100%; }
table.claims col.id { width: 9%; } table.claims col.verdict { width: 18%; }
th, td { border: 1px solid #ccc; padding: .3em .55em; text-align: left; vertical-align: top; overflow-wrap: anywhere; }
th { background: #f3f3f3; }
.v-agrees { background: #dcefd9; border-left: 5px solid #1b7837; }
.v-depends { background: #fde8c4; border-left: 5px solid #e08214; }
.v-differs { background: #f6d5d7; border-left: 5px solid #b2182b; }
.legend span { display: inline-block; padding: .15em .6em; margin-right: .6em; }
ul.conclusions { list-style: none; padding: 0; }
ul.conclusions li { margin: .25em 0; padding: .25em .6em; }
ul.conclusions summary { cursor: pointer; }
ul.conclusions .badge { font-weight: 600; display: inline-block; min-width: 8.5em; }
ul.conclusions details table { width: 100%; table-layout: fixed; background: #fff; }
figure { margin: 1.2em 0; } figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: .9em; color: #444; margin-top: .3em; }
.graph { width: 100%; height: 520px; border: 1px solid #ddd; margin-top: .6em; overflow: hidden; }
code { background: #f5f5f5; padding: 0 .2em; } .meta td:first-child { font-weight: 600; }
nav { display: flex; flex-wrap: wrap; gap: .3em .9em; }
"""

#: the three colours of a verdict, their symbol and what the legend says (a symbol too: not colour alone)
VERDICT_CLASSES = {
    "agrees": ("✓", "agrees"),
    "depends": ("◐", "depends on the start or a model choice, or agrees in part"),
    "differs": ("✗", "differs"),
}


def verdict_class(claim: dict) -> str:
    """``"agrees"``, ``"depends"`` or ``"differs"``: the colour of a claim's verdict.

    ``differs`` is red whatever it depends on; an agreement in part, or one
    qualified by the start or model choice that reached it (``depends_on`` with a
    reason), is amber; a plain agreement green.
    """
    from ..vocabulary import Verdict

    verdict = Verdict(claim["verdict"])
    if verdict is Verdict.DIFFERS:
        return "differs"
    if verdict is Verdict.AGREES_IN_PART or (claim.get("depends_on") and claim.get("reason")):
        return "depends"
    return "agrees"


def one_line(text: str, limit: int = 160) -> str:
    """The first sentence of ``text`` (up to ``limit`` characters, cut at a word with "…")."""
    text = " ".join(str(text).split())
    for stop in (". ", "; "):
        if stop in text:
            text = text.split(stop, 1)[0]
    if len(text) <= limit:
        return text
    return text[:limit].rsplit(" ", 1)[0] + "…"


def legend_html() -> str:
    return "<p class='legend'>" + "".join(
        f"<span class='v-{cls}'>{sym} {html.escape(text)}</span>" for cls, (sym, text) in VERDICT_CLASSES.items()) + "</p>"


def conclusions_html(claims: list[dict]) -> str:
    """One line per claim (verdict, statement, one-line reason), the details expandable."""
    from .claims import verdict_text

    items = []
    for c in claims:
        cls = verdict_class(c)
        sym = VERDICT_CLASSES[cls][0]
        reason = c.get("reason") or ""
        line = f" — {html.escape(one_line(reason))}" if reason else ""
        details = _table([["paper", c["paper"]], ["ours", c["ours"]], ["how measured / note", c.get("note", "")],
                          ["verdict", verdict_text(c)]]
                         + ([["depends on", c["depends_on"]]] if c.get("depends_on") else []), ["", ""])
        items.append(f"<li class='v-{cls}' data-claim='{html.escape(str(c['id']), quote=True)}'><details><summary>"
                     f"<span class='badge'>{sym} {html.escape(c['verdict'])}</span> "
                     f"<b>{html.escape(str(c['statement']))}</b>{line}</summary>{details}</details></li>")
    return "<ul class='conclusions'>" + "".join(items) + "</ul>"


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


def _img_tag(path: Path, alt: str, embedded: bytes | None = None) -> str:
    data = base64.b64encode(web_png(path) if embedded is None else embedded).decode("ascii")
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
        classes.append(f"v-{verdict_class(c)} verdict")
    cols = "<colgroup><col class='id'><col><col><col><col><col class='verdict'></colgroup>"
    table = _table(rows, ["claim", "statement (paper)", "paper", "ours", "how measured / note", "verdict"], classes)
    return table.replace("<table>", f"<table class='claims'>{cols}", 1)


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
        "<nav>" + "".join(f"<a href='#{f.key}'>{html.escape(f.key)}</a>" for f in figures)
        + "<a href='#conclusions'>conclusions</a><a href='#claims'>claims</a></nav>",
        "<h2 id='conclusions'>Conclusions: the paper's claims at a glance</h2>",
        legend_html(),
        conclusions_html(claims),
        "<h2>Run</h2>",
        _table([[k, v] for k, v in meta.items()], ["item", "value"]).replace("<table>", "<table class='meta'>", 1),
        "<h2 id='claims'>The paper's quantitative claims in full</h2>",
        legend_html(),
        claims_table_html(claims),
        "<h2>Model parameters (defaults, docs/model.md §2)</h2>",
        _table([[k, v] for k, v in parameters.items()], ["parameter", "value"]),
        "<h2>Studies: grids, strategies, tolerances</h2>",
        _table([[s["name"], s["figure"], s["grid"], s["points"], s["strategy"], s["settings"], s["elapsed"]] for s in studies],
               ["study", "figure", "grid", "points", "initial state", "settings", "time"]),
    ]
    for fig in figures:
        parts.append(f"<h2 id='{fig.key}'>{html.escape(fig.title)}</h2><figure>")
        parts.append(_img_tag(fig.png, fig.title, fig.web_png))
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
