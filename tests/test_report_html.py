"""`sarpath report --html`: what the store keeps of each flight for it, the
Markdown it turns into HTML, the page's parts, and the page itself in a
real headless Chromium (software WebGL): it loads with no console error,
its 3D view is drawn, and dragging over it turns the view."""

from __future__ import annotations

import re
import shutil
import sqlite3
from dataclasses import fields, replace
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from sarpath.bench import Store, expand, parse_grid, run_campaign
from sarpath.bench.html import HEADLESS_CHROMIUM_ARGS
from sarpath.bench.html.markdown import inline, to_html
from sarpath.cli import app
from sarpath.scenario import load_scene

from helpers import REQUIRE_DATA, wall_scene

runner = CliRunner()

CHROMIUM = Path("/usr/bin/chromium")


@pytest.fixture(scope="module")
def bench_dir(tmp_path_factory):
    """Window flown blind by PRM: two seeds, and a third stopped after four
    iterations (a failed flight)."""
    folder = tmp_path_factory.mktemp("html")
    specs = expand(["window"], ["prm"], parse_grid([]), [0, 1, 2], "sensor")
    specs = [replace(s, limits={"max_iterations": 4}) if s.seed == 2 else s for s in specs]
    with Store(folder / "bench.db") as store:
        run_campaign(specs, store)
    return folder


def _page(folder: Path, *options: str, name: str = "report.html") -> Path:
    page = folder / name
    result = runner.invoke(app, ["report", str(folder), "--html", str(page), *options])
    assert result.exit_code == 0, result.output
    assert f"wrote {page}" in _words(result.output)
    return page


def _words(output: str) -> str:
    """The command's output with rich's line breaks undone."""
    return " ".join(output.split()).replace("wrote / ", "wrote /")


# ---- what the store keeps --------------------------------------------------------


def test_the_store_keeps_each_flight_s_curve_and_map(bench_dir):
    scene = load_scene("window")
    with Store(bench_dir / "bench.db") as store:
        runs = store.runs()
        assert sorted(r.success for r in runs) == [0, 1, 1]
        for run in runs:
            trace = store.flight(run.run_key)
            path, cells = trace.points(), trace.occupied()
            assert np.allclose(path[0], scene.start, atol=1e-4)
            assert run.success == np.allclose(path[-1], scene.goal, atol=1e-3)
            assert trace.map_resolution == scene.grid.resolution and len(cells) > 1000
            centres = (cells + 0.5) * trace.map_resolution
            assert np.all(centres >= np.asarray(scene.bounds.min) - 0.1)
            assert np.all(centres <= np.asarray(scene.bounds.max) + 0.1)
            # a flight's trace is a few kilobytes: the map compresses to under a byte a cell
            assert len(trace.path) + len(trace.map_cells) < len(cells) + 20_000


def test_a_flight_on_the_true_map_keeps_its_curve_only(tmp_path):
    from sarpath.bench.execute import run_one
    from sarpath.bench.record import FlightTrace

    specs = expand([str(wall_scene().dump(tmp_path / "wall.yaml"))], ["gprm"], parse_grid([]), [0], "ground_truth")
    record = run_one(specs[0])
    with Store(tmp_path / "bench.db") as store:
        store.add(record)
        store.add(record)  # stored again, it replaces itself
        assert store.db.execute("SELECT COUNT(*) FROM flights").fetchone()[0] == 1
        assert [c[1] for c in store.db.execute("PRAGMA table_info(flights)")] == [f.name for f in fields(FlightTrace)]
        trace = store.flight(record.run.run_key)
    assert trace == record.flight
    assert trace.map_resolution is None and trace.map_cells is None and len(trace.occupied()) == 0
    assert len(trace.points()) >= 2


def test_a_store_written_before_flights_were_kept_still_makes_a_page(bench_dir, tmp_path):
    old = tmp_path / "old"
    old.mkdir()
    shutil.copy(bench_dir / "bench.db", old / "bench.db")
    with sqlite3.connect(old / "bench.db") as db:
        db.execute("DROP TABLE flights")
    text = _page(old).read_text()
    # the curves from the stored waypoints, and no map to choose
    assert "view-0-figure" in text and "map of prm" not in text
    with Store(old / "bench.db") as store:
        assert all(store.flight(r.run_key) is None for r in store.runs())


# ---- the Markdown -------------------------------------------------------------------


def test_the_report_s_markdown_becomes_html(tmp_path):
    md = ("# Title\n\nSome `code` and **bold**, *italics*, BIT\\* and a<b.\n\n- one\n  more\n- two\n\n"
          "| | **a** | b |\n|---|---:|---|\n| Success | 2/2 | x |\n| Time | 1 ± 2 | |\n\n"
          "![fig_paths](figures/fig_paths.png)\n")
    text = to_html(md, tmp_path / "report.md", tmp_path / "html" / "page.html")
    assert "<h1>Title</h1>" in text
    assert ("<p>Some <code>code</code> and <strong>bold</strong>, <em>italics</em>, BIT* and a&lt;b.</p>"
            in text)
    assert "<ul>\n<li>one more</li>\n<li>two</li>\n</ul>" in text
    assert '<th class="right"><strong>a</strong></th>' in text
    assert '<tr><td>Success</td><td class="right">2/2</td><td>x</td></tr>' in text
    assert '<tr><td>Time</td><td class="right">1 ± 2</td><td></td></tr>' in text
    assert '<a href="../figures/fig_paths.png">fig_paths</a>' in text
    assert inline("[docs](docs/loop.md)") == '<a href="docs/loop.md">docs</a>'


# ---- the page's parts ----------------------------------------------------------------


def test_the_page_is_one_file_with_plotly_inline_once(bench_dir):
    from sarpath.bench.html.page import plotly_js

    text = _page(bench_dir).read_text()
    assert text.count(plotly_js()) == 1
    assert not re.search(r"<(script|link|img)[^>]+(src|href)=", text)  # nothing fetched
    # every flight drawn, the failed one marked where it ended, each map one menu entry
    for seed in (0, 1, 2):
        assert f'"name":"prm, seed {seed}"' in text
        assert f'"label":"map of prm, seed {seed}"' in text
    assert text.count(": ended here") == 1
    assert '"type":"box"' in text and '"type":"mesh3d"' in text
    # the report's tables, as tables
    assert "<td>Success</td>" in text and "<h2>window (sensor map, 3 seeds" in text


def test_a_map_is_coarsened_to_the_page_s_budget():
    from sarpath.bench.html.views import MAP_CELLS, coarsened

    rng = np.random.default_rng(0)
    cells = np.unique(rng.integers(0, 400, size=(60_000, 3)), axis=0)
    merged, factor = coarsened(cells, MAP_CELLS)
    assert len(merged) <= MAP_CELLS and factor > 1
    assert coarsened(cells[:100], MAP_CELLS)[1] == 1


def test_html_errors_name_the_path(bench_dir, tmp_path):
    missing = tmp_path / "nowhere" / "report.html"
    result = runner.invoke(app, ["report", str(bench_dir), "--html", str(missing)])
    assert result.exit_code == 2 and f"there is no folder {missing.parent}" in _words(result.output)
    result = runner.invoke(app, ["report", str(bench_dir), "--html", str(tmp_path)])
    assert result.exit_code == 2 and f"--html {tmp_path} is a folder" in _words(result.output)


def test_the_suites_reports_make_pages(bench_dir, tmp_path):
    from sarpath.bench.generalization import suite_specs

    scenes = [str(wall_scene(name="maze-narrow-s0").dump(tmp_path / "a.yaml"))]
    with Store(tmp_path / "bench.db") as store:
        run_campaign(suite_specs(scenes, [0], ground_truth=("gprm_route",), sensor=()), store)
    text = _page(tmp_path, "--suite", "generalization").read_text()
    assert "maze-narrow-s0 (ground_truth map): 1 flights" in text and "<td>maze</td>" in text
    # window flown blind by sarpath's loop is one of the thesis comparison's set-ups
    text = _page(bench_dir, "--suite", "thesis", name="thesis.html").read_text()
    assert "The thesis&#x27; conclusions, tested</h2>" in text and "<td>sarpath</td>" in text
    assert '"label":"map of prm, seed 0"' in text


def test_the_page_inlines_the_report_bundle_made_for_plotly_pys_version():
    from sarpath.bench.html.page import REPORT_BUNDLE, plotly_js

    assert plotly_js() == REPORT_BUNDLE.read_text(encoding="utf-8"), \
        "plotly.py writes figures for another plotly.js than the report's bundle: run `make plotly-bundle`"


def test_another_plotly_py_gets_its_own_full_plotly_js(monkeypatch):
    from plotly.offline import get_plotlyjs

    from sarpath.bench.html import page

    monkeypatch.setattr(page, "get_plotlyjs_version", lambda: "0.0.1")
    assert page.plotly_js() == get_plotlyjs()


# ---- in a real browser ----------------------------------------------------------------


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    if sync_playwright is None or not CHROMIUM.exists():
        reason = "playwright is not installed" if sync_playwright is None else f"no Chromium at {CHROMIUM}"
        if REQUIRE_DATA:
            pytest.fail(f"{reason}, and SARPATH_REQUIRE_DATA says the browser test must run (.ci/run installs it)")
        pytest.skip(reason)
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=HEADLESS_CHROMIUM_ARGS)
        yield b
        b.close()


def _open(browser, page_file: Path):
    """The page loaded and its open section drawn, with the console's errors collected."""
    page = browser.new_page(viewport={"width": 1300, "height": 900})
    errors: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(page_file.as_uri())
    page.wait_for_selector("body[data-drawn]", timeout=60_000)
    return page, errors


def _pixels(page, selector: str) -> np.ndarray:
    from io import BytesIO

    from PIL import Image

    return np.asarray(Image.open(BytesIO(page.locator(selector).screenshot())).convert("RGB"), dtype=np.int16)


@pytest.mark.slow
def test_the_page_draws_in_chromium_and_turns_when_dragged(bench_dir, browser):
    page, errors = _open(browser, _page(bench_dir))
    view = _pixels(page, "#view-0 .gl-container > div")
    colours = len(np.unique(view.reshape(-1, 3), axis=0))
    # drawn by WebGL: the map's heights in thousands of colours (without WebGL, plotly's notice: some 250)
    assert colours > 1000 and view.std() > 20, (colours, view.std())
    eye = "document.getElementById('view-0')._fullLayout.scene.camera.eye"
    before = page.evaluate(eye)
    box = page.locator("#view-0 .gl-container > div").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + 200, y + 60, steps=2)
    page.mouse.up()
    page.wait_for_timeout(300)
    turned = _pixels(page, "#view-0 .gl-container > div")
    changed = np.any(turned != view, axis=2).mean()
    assert changed > 0.05, changed
    assert page.evaluate(eye) != before
    assert page.locator("#boxes-0 .boxlayer path").count() >= 2
    # the page inlines a plotly.js of a few traces (tools/plotly-bundle): it has every one the figures use
    used = page.evaluate("[...document.querySelectorAll('script[id$=\"-figure\"]')]"
                         ".flatMap(s => JSON.parse(s.textContent).data.map(t => t.type || 'scatter'))")
    assert set(used) <= set(page.evaluate("Object.keys(Plotly.PlotSchema.get().traces)")), used
    assert not errors, errors
    page.close()


@pytest.mark.slow
def test_a_section_draws_when_opened_and_frees_its_view_when_closed(tmp_path, bench_dir, browser):
    folder = tmp_path / "two"
    folder.mkdir()
    shutil.copy(bench_dir / "bench.db", folder / "bench.db")
    scenes = [str(wall_scene().dump(tmp_path / "wall.yaml"))]
    with Store(folder / "bench.db") as store:
        run_campaign(expand(scenes, ["gprm"], parse_grid([]), [0], "ground_truth"), store)
    page, errors = _open(browser, _page(folder))
    assert page.locator("details.scene-group").count() == 2
    assert page.locator("#view-1[data-drawn]").count() == 0
    page.locator("details.scene-group >> nth=1 >> summary").click()
    page.wait_for_selector("#view-1[data-drawn] .gl-container canvas")
    page.locator("details.scene-group >> nth=0 >> summary").click()
    page.wait_for_selector("#view-0:not([data-drawn])", state="attached")
    assert page.locator("#view-0 canvas").count() == 0
    assert not errors, errors
    page.close()
