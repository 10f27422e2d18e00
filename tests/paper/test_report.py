"""The HTML report (rotorrub.paper.report) and its interactive graphs (rotorrub.plots.interactive).

The claims embedded in the page must read back with ``json.loads`` (and
``JSON.parse`` in a real browser) as exactly what was written; the graphs must
keep every point a reader can see while dropping the ones that coincide on
screen; a study name must give one file name, never folders.
"""

import json
import math
import re
import shutil

import numpy as np
import pytest

from rotorrub.paper.report import ReportFigure, safe_filename, script_json, write_report
from rotorrub.plots import interactive

HOSTILE = [
    {"id": "a</script><script>alert(1)</script>", "statement": "<!-- opens a comment", "paper": "x < 1 & y > 2",
     "ours": "&amp; &lt; \"quoted\" 'single'", "note": "unicode: Ω̂ ≈ 6.9, μ0 = 0.1, \u2028 \u2029", "verdict": "agrees"},
    {"id": "b", "statement": "</SCRIPT >", "paper": 1.5, "ours": [1, 2.25, None], "verdict": "differs",
     "reason": "2 % </script>", "depends_on": ["a"], "data": {"nested": "</"}},
]


def _claims_text(html_text):
    m = re.search(r"<script type='application/json' id='claims-data'>(.*?)</script>", html_text, re.S)
    assert m is not None
    return m.group(1)


def test_script_json_round_trips_and_hides_no_end_tag():
    for obj in (HOSTILE, {"k": "</script>"}, "<!--<script>", [np.float64(0.1), np.int64(3), np.arange(3)]):
        text = script_json(obj)
        assert "</" not in text and "<!--" not in text
        expected = json.loads(json.dumps(obj, default=lambda o: o.tolist()))
        assert json.loads(text) == expected
    with pytest.raises(ValueError):
        script_json({"x": math.nan})  # JSON.parse has no NaN


def _tiny_png(path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(1, 1), dpi=20)
    ax.plot([0, 1], [0, 1])
    fig.savefig(path)
    plt.close(fig)
    return path


@pytest.fixture(scope="module")
def small_report(tmp_path_factory):
    import plotly.graph_objects as go

    out = tmp_path_factory.mktemp("report")
    graph = go.Figure(go.Scattergl(x=np.arange(5.0), y=np.arange(5.0) ** 2, mode="markers"))
    figures = [ReportFigure(key="f1", title="a figure", caption="caption", png=_tiny_png(out / "f1.png"),
                            interactive=graph)]
    path = write_report(out / "report.html", title="t", intro="i", figures=figures, claims=HOSTILE,
                        meta={"m": 1}, parameters={"zeta": 0.01}, studies=[])
    return path


def test_embedded_claims_parse_as_written(small_report):
    text = small_report.read_text(encoding="utf-8")
    assert json.loads(_claims_text(text)) == HOSTILE
    assert text.count("<script type='text/javascript'>") == 1  # plotly.js inlined once


def test_embedded_claims_parse_in_chromium(small_report):
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("chromium not installed")
    sync_playwright = pytest.importorskip("playwright.sync_api").sync_playwright
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox", "--disable-gpu"])
        page = browser.new_page()
        errors = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(small_report.as_uri(), wait_until="load", timeout=60_000)
        parsed = page.evaluate("JSON.parse(document.getElementById('claims-data').textContent)")
        scripts = page.evaluate("document.querySelectorAll('script').length")
        page.wait_for_function("document.getElementById('render-status').hasAttribute('data-errors')", timeout=30_000)
        status = page.eval_on_selector("#render-status", "s => Object.assign({}, s.dataset)")
        browser.close()
    assert parsed == HOSTILE
    assert scripts == 4  # the check script, plotly.js, the graph's, the claims: the claims' "</script>" opened none
    assert errors == [] and json.loads(status["errors"]) == []
    assert status["graphsOk"] == status["graphs"] == "1"


@pytest.mark.parametrize(
    "name,expected",
    [("fig5-quick", "fig5-quick"), ("fig5/quick", "fig5_quick"), ("../../etc/passwd", "etc_passwd"),
     ("..", "study"), ("", "study"), (".hidden", "hidden"), ("a\\b:c*d", "a_b_c_d"), ("Ω sweep é", "sweep_e")],
)
def test_safe_filename(name, expected):
    assert safe_filename(name) == expected


def test_safe_filename_is_one_path_component(tmp_path):
    rng = np.random.default_rng(0)
    alphabet = list("ab./\\:*?\"<>| \t\n.._-+Ωé\x00")
    for _ in range(300):
        name = "".join(rng.choice(alphabet, size=rng.integers(0, 40)))
        safe = safe_filename(name)
        assert safe and "/" not in safe and "\\" not in safe and not safe.startswith(".") and len(safe) <= 120
        target = tmp_path / f"{safe}.zarr"
        target.mkdir(exist_ok=True)
        assert target.parent == tmp_path
    assert len(safe_filename("x" * 1000)) == 120


# ------------------------------------------------------------ interactive graphs


def _bifurcation_dataset(keep=200):
    """Two families × 6 speeds: periodic points (all 200 Poincaré points on 1 or 3 spots) and quasi-periodic rings."""
    import xarray as xr

    rng = np.random.default_rng(3)
    speeds = np.round(np.arange(1.0, 4.0, 0.5), 2)
    mus = np.array([0.0, 0.1])
    pc = np.empty((2, speeds.size, keep, 4))
    motion = np.empty((2, speeds.size), dtype=np.int64)
    periodicity = np.empty((2, speeds.size), dtype=object)
    for i in range(2):
        for j, sp in enumerate(speeds):
            k = np.arange(keep)
            if j < 2:  # period-1: one spot
                r = np.full(keep, 0.5 + 0.1 * j)
                periodicity[i, j], motion[i, j] = "period-1", 1
            elif j < 4:  # period-3: three spots
                r = 1.2 + 0.05 * (k % 3)
                periodicity[i, j], motion[i, j] = "period-3", 2
            else:  # quasi-periodic: a ring of distinct radii
                r = 1.5 + 0.2 * np.sin(0.7 * k + i) + 1e-3 * rng.normal(size=keep)
                periodicity[i, j], motion[i, j] = "quasi-periodic", 4
            theta = 0.37 * k
            pc[i, j, :, 0] = r * np.cos(theta)
            pc[i, j, :, 1] = r * np.sin(theta)
            pc[i, j, :, 2:] = 0.0
    ds = xr.Dataset(
        {
            "poincare": (("mu", "speed", "section", "state"), pc),
            "r_max": (("mu", "speed"), np.hypot(pc[..., 0], pc[..., 1]).max(axis=-1)),
            "motion": (("mu", "speed"), motion,
                       {"flag_meanings": "not_analysed no_contact bouncing full_rub_forward full_rub_backward"}),
            "periodicity": (("mu", "speed"), periodicity),
        },
        coords={"mu": mus, "speed": speeds},
    )
    return ds, pc


def test_bifurcation_graph_keeps_what_a_reader_sees():
    from rotorrub.plots.interactive import SCREEN_LEVELS, bifurcation_graph

    ds, pc = _bifurcation_dataset()
    fig = bifurcation_graph(ds, x="speed", family="mu")
    radius = np.hypot(pc[..., 0], pc[..., 1])
    resolution = (radius.max() - radius.min()) / SCREEN_LEVELS
    drawn = {}
    for trace in fig.data:
        assert trace.name in ("mu = 0", "mu = 0.1")
        mu = 0.0 if trace.name == "mu = 0" else 0.1
        assert np.asarray(trace.y).dtype == (np.float32 if interactive._TYPED_ARRAYS else np.float64)
        label = trace.hovertemplate.split("<br>")[2].split("<extra>")[0]
        for xv, rv in zip(np.asarray(trace.x, dtype=float), np.asarray(trace.y, dtype=float)):
            drawn.setdefault((mu, round(xv, 6)), []).append((rv, label))
    names = np.array(ds["motion"].attrs["flag_meanings"].split(), dtype=object)
    for i, mu in enumerate(ds["mu"].values):
        for j, sp in enumerate(ds["speed"].values):
            points = drawn[(float(mu), round(float(sp), 6))]
            rs = np.array([p[0] for p in points])
            label = f"{names[ds['motion'].values[i, j]]}, {ds['periodicity'].values[i, j]}"
            assert {p[1] for p in points} == {label}  # the hover says the point's motion
            # every Poincaré point has a drawn point within the screen resolution (and 5 digits)
            gap = np.abs(radius[i, j][:, None] - rs[None, :]).min(axis=1)
            assert gap.max() <= resolution + 1e-5 * radius[i, j].max()
            distinct = np.unique(np.floor(radius[i, j] / resolution)).size
            assert rs.size == distinct  # and no two drawn points share a screen cell
            if j < 2:
                assert rs.size == 1  # a periodic orbit's 200 points: one dot
    # one legend entry per family
    assert sum(1 for t in fig.data if t.showlegend) == 2


def test_bifurcation_graph_html_is_small():
    import plotly.graph_objects as go
    import plotly.io as pio

    from rotorrub.plots.interactive import bifurcation_graph

    ds, pc = _bifurcation_dataset(keep=2000)
    html_text = pio.to_html(bifurcation_graph(ds, x="speed", family="mu"), full_html=False, include_plotlyjs=False)
    # 24 000 Poincaré points; the periodic ones collapse to 1 or 3 dots, the rings keep one point per screen cell
    every_point = go.Figure(go.Scattergl(x=np.repeat(np.tile(ds["speed"].values, 2), 2000),
                                         y=np.hypot(pc[..., 0], pc[..., 1]).ravel(), mode="markers"))
    full = pio.to_html(every_point, full_html=False, include_plotlyjs=False)
    assert len(html_text) < 0.5 * len(full)


def test_round_significant():
    from rotorrub.plots.interactive import round_significant

    v = np.array([6.637123456, 0.0001234567, -12345.678, 0.0, np.nan])
    out = round_significant(v, 5)
    assert out[0] == 6.6371 and out[1] == 0.00012346 and out[2] == -12346.0 and out[3] == 0.0 and np.isnan(out[4])


def test_web_png_is_smaller_and_looks_the_same(tmp_path):
    import io

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image

    from rotorrub.paper.report import web_png

    fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
    x = np.linspace(0, 10, 2000)
    for k in range(6):
        ax.plot(x, np.sin(x + k), lw=1.2)
    ax.scatter(np.random.default_rng(0).uniform(0, 10, 3000), np.random.default_rng(1).normal(size=3000), s=2,
               c=np.arange(3000), cmap="viridis")
    fig.savefig(tmp_path / "f.png")
    plt.close(fig)
    raw = (tmp_path / "f.png").read_bytes()
    small = web_png(tmp_path / "f.png")
    assert len(small) < 0.7 * len(raw)
    a = np.asarray(Image.open(io.BytesIO(raw)).convert("RGB"), dtype=float)
    b = np.asarray(Image.open(io.BytesIO(small)).convert("RGB"), dtype=float)
    assert a.shape == b.shape
    assert np.abs(a - b).mean() < 1.0  # of 255 levels: the same picture


def test_bifurcation_graph_uses_typed_arrays():
    from rotorrub.plots import interactive
    from rotorrub.plots.interactive import bifurcation_graph

    if not interactive._TYPED_ARRAYS:
        pytest.skip("plotly < 6 (the ROSS extra) writes JSON lists: test_graph_values_are_short covers it")

    ds, _ = _bifurcation_dataset()
    text = bifurcation_graph(ds, x="speed", family="mu").to_json()
    assert '"bdata"' in text and '"dtype":"f4"' in text.replace(" ", "")


def test_graph_values_are_short():
    """Whatever plotly writes, a drawn r carries DIGITS significant digits, not a 17-digit double."""
    import json

    from rotorrub.plots.interactive import DIGITS, graph_values

    values = graph_values(np.array([1.234567891, 0.000123456789, 6.6371234, 0.0]))
    for v, expect in zip(values.tolist(), [1.2346, 0.00012346, 6.6371, 0.0]):
        assert abs(v - expect) <= 1e-7 * max(abs(expect), 1e-30)
    if values.dtype == np.float64:
        assert max(len(json.dumps(v)) for v in values.tolist()) <= DIGITS + 6


# ------------------------------------------------------------ verdicts, conclusions, layout (Chromium)

LAYOUT_CLAIMS = [
    {"id": "plain", "statement": "a claim that holds", "paper": "1.10", "ours": "1.1004", "verdict": "agrees",
     "reason": "", "note": "measured"},
    {"id": "start", "statement": "a claim that holds from one start", "paper": "bouncing", "ours": "from x0: bouncing",
     "verdict": "agrees", "reason": "from the start that reaches it; from rest the run lands elsewhere",
     "depends_on": "initial state", "note": "x" * 400},
    {"id": "partly", "statement": "a claim of two parts", "paper": "a and b", "ours": "a", "verdict": "agrees in part",
     "reason": "a agrees; b differs", "note": ""},
    {"id": "wrong", "statement": "a claim that fails " + "with a long paragraph of reasons " * 40,
     "paper": "6.0", "ours": "7.2", "verdict": "differs", "reason": "the onset is at 7.2. More words follow here.",
     "depends_on": "initial state", "note": "an_unbreakable_identifier_" * 30},
]


@pytest.fixture(scope="module")
def layout_report(tmp_path_factory):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    out = tmp_path_factory.mktemp("layout")
    wide = Figure(figsize=(30, 2), dpi=100)  # a 3000 px wide figure must not widen the page
    wide.add_subplot().plot([0, 1], [0, 1])
    wide.savefig(out / "wide.png")
    figures = [ReportFigure(key=f"figure_with_a_long_key_{i}", title=f"figure {i}", caption="c",
                            png=out / "wide.png") for i in range(40)]
    return write_report(out / "report.html", title="t", intro="i", figures=figures, claims=LAYOUT_CLAIMS,
                        meta={"m": "y" * 500}, parameters={"zeta": 0.01}, studies=[])


def test_verdict_classes():
    from rotorrub.paper.report import verdict_class

    assert [verdict_class(c) for c in LAYOUT_CLAIMS] == ["agrees", "depends", "depends", "differs"]


def test_report_verdicts_conclusions_and_layout_in_chromium(layout_report, tmp_path):
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("chromium not installed")
    sync_playwright = pytest.importorskip("playwright.sync_api").sync_playwright
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=["--no-sandbox", "--disable-gpu"])
        page = browser.new_page(viewport={"width": 1400, "height": 900})
        page.goto(layout_report.as_uri(), wait_until="load", timeout=60_000)
        colours = page.evaluate("""() => Array.from(document.querySelectorAll('table.claims td.verdict'))
            .map(td => getComputedStyle(td).backgroundColor)""")
        legend = page.evaluate("""() => Object.fromEntries(Array.from(document.querySelectorAll('.legend span'))
            .slice(0, 3).map(s => [s.className, getComputedStyle(s).backgroundColor]))""")
        listed = page.evaluate("() => Array.from(document.querySelectorAll('ul.conclusions li')).map(l => l.dataset.claim)")
        first = page.evaluate("() => document.querySelector('h2').id")
        widths = page.evaluate("() => [document.documentElement.scrollWidth, document.documentElement.clientWidth]")
        nav_bottom = page.evaluate("() => document.querySelector('nav').getBoundingClientRect().right")
        closed = page.evaluate("() => document.querySelector('ul.conclusions details').open")
        page.click("ul.conclusions li[data-claim='wrong'] summary")
        opened = page.evaluate("() => document.querySelector(\"li[data-claim='wrong'] details\").open")
        page.screenshot(path=str(tmp_path / "top.png"))
        browser.close()
    # three distinct colours, each the legend's
    assert colours == [legend["v-agrees"], legend["v-depends"], legend["v-depends"], legend["v-differs"]]
    assert len(set(legend.values())) == 3
    # the conclusions come first and list every claim, details folded until asked
    assert first == "conclusions" and listed == [c["id"] for c in LAYOUT_CLAIMS]
    assert closed is False and opened is True
    # nothing wider than the window at 1400 px: the figure bar wraps, tables and figures fit
    assert widths[0] <= widths[1] <= 1400 and nav_bottom <= 1400
