"""The page: one HTML file that opens offline (plotly.js inline, once, at
the end: the text shows before it is read), with every scene group's
flights in 3D and its box plots, then the report's text and tables.

A group's figures are drawn when its section is opened and dropped when it
is closed: a browser keeps few WebGL contexts alive (Chromium 16), and a
suite has scores of groups. The first section is open, so the page shows
flights as it loads; `body[data-drawn]` says when its figures are drawn."""

from __future__ import annotations

import html
import re
from pathlib import Path

import plotly.io as pio
from plotly.offline import get_plotlyjs, get_plotlyjs_version

from sarpath.bench.html.markdown import to_html
from sarpath.bench.html.views import box_plots, flight_view
from sarpath.bench.report import Group, map_heading, scene_groups
from sarpath.bench.store import Store

#: what makes the page's WebGL draw in a headless Chromium (the tests, the benchmark, the README's
#: picture): SwiftShader, software GL through ANGLE, which current versions refuse for WebGL unless
#: told that it is unsafe (it runs a page's shaders on the CPU, outside the GPU sandbox). With GL in
#: software, a "GPU" 2D canvas is one too, and plotly's 3D text (each label drawn on a canvas, then
#: read back) pays a readback through it per label: Skia's own CPU canvas draws them without one
HEADLESS_CHROMIUM_ARGS = ["--enable-unsafe-swiftshader", "--use-gl=angle", "--use-angle=swiftshader",
                          "--disable-accelerated-2d-canvas"]

#: plotly.js with only the traces the page draws (`tools/plotly-bundle`, `make plotly-bundle`)
REPORT_BUNDLE = Path(__file__).with_name("plotly-report.min.js")


def plotly_js() -> str:
    """plotly.js to inline: the report's bundle when it is the version
    plotly.py writes figures for, else plotly.py's own full bundle."""
    bundle = REPORT_BUNDLE.read_text(encoding="utf-8")
    built = re.match(r"/\* plotly\.js v(\S+) ", bundle)
    return bundle if built and built.group(1) == get_plotlyjs_version() else get_plotlyjs()


_STYLE = """
body { font: 14px/1.45 system-ui, sans-serif; margin: 0 auto; max-width: 1400px; padding: 0 16px 40px; color: #222; }
h1 { font-size: 22px; } h2 { font-size: 18px; margin-top: 28px; } h3 { font-size: 16px; }
details.scene-group { border: 1px solid #ccd; border-radius: 4px; margin: 8px 0; padding: 4px 8px; }
details.scene-group > summary { cursor: pointer; font-weight: 600; padding: 4px 0; }
.view { height: 640px; } .boxes { height: 380px; }
table { border-collapse: collapse; margin: 8px 0 16px; font-size: 13px; }
th, td { border: 1px solid #dde; padding: 2px 6px; vertical-align: top; }
thead th { background: #f2f3f7; } td.right, th.right { text-align: right; } td.center, th.center { text-align: center; }
code { background: #f4f4f6; padding: 0 3px; border-radius: 2px; font-size: 12px; }
p.figure { color: #555; font-size: 12px; } p.help { color: #555; }
"""

_SCRIPT = """
const plotConfig = {responsive: true, displaylogo: false};
function draw(section) {
  return Promise.all([...section.querySelectorAll(".plot")].map(div => {
    if (div.dataset.drawn) return Promise.resolve();
    div.dataset.drawn = "yes";
    const figure = JSON.parse(document.getElementById(div.id + "-figure").textContent);
    return Plotly.newPlot(div, figure.data, figure.layout, plotConfig);
  }));
}
function drop(section) {
  for (const div of section.querySelectorAll(".plot[data-drawn]")) {
    Plotly.purge(div);
    delete div.dataset.drawn;
  }
}
for (const section of document.querySelectorAll("details.scene-group")) {
  section.addEventListener("toggle", () => section.open ? draw(section) : drop(section));
}
Promise.all([...document.querySelectorAll("details.scene-group[open]")].map(draw))
  .then(() => requestAnimationFrame(() => { document.body.dataset.drawn = "yes"; }));
"""

_HELP = ("Drag to turn a view, scroll to zoom, hover a curve for its flight; a click on a legend entry hides it. "
         "A red cross marks where a failed flight ended. The menu at the top left picks whose map built in flight "
         "is shown (the occupied cells, coloured by height, coarsened to at most {cells} per flight). "
         "Open a section to draw it; closing it frees the browser's 3D context.")


def _figure_script(element_id: str, figure_json: str) -> str:
    # "</" would end the script element early; "<\\/" is the same JSON string
    body = figure_json.replace("</", "<\\/")
    return f'<script type="application/json" id="{element_id}-figure">{body}</script>'


def _section(store: Store, key: tuple[str, str, str], groups: list[Group], n: int) -> str:
    scene_name, digest, mode = key
    runs = [r for g in groups for r in g.runs]
    title = (f"{scene_name} ({map_heading(mode)}): {len(runs)} flights, {sum(r.success for r in runs)} reached, "
             f"scene version {digest[:8]}")
    parts = [f'<details class="scene-group"{" open" if n == 0 else ""}>', f"<summary>{html.escape(title)}</summary>"]
    try:
        scene = store.scene(digest)
    except KeyError:
        parts.append("<p>The scene is not in the store: no 3D view.</p>")
    else:
        view = flight_view(store, scene, groups, f"{scene_name}: every flight, the true obstacles and a map built "
                                                 f"in flight")
        parts += [f'<div class="plot view" id="view-{n}"></div>', _figure_script(f"view-{n}", pio.to_json(view))]
    boxes = box_plots(groups, scene_name, f"{scene_name}: across seeds ({map_heading(mode)})")
    parts += [f'<div class="plot boxes" id="boxes-{n}"></div>', _figure_script(f"boxes-{n}", pio.to_json(boxes)),
              "</details>"]
    return "\n".join(parts)


def write_html_report(store: Store, report: Path, out: Path) -> Path:
    """The page `out` of the store's flights and of the Markdown report
    `report` written from the same store; its path."""
    from sarpath.bench.html.views import MAP_CELLS

    title, _, body = report.read_text().partition("\n")
    title = title.lstrip("# ").strip() or "Benchmark report"
    sections = [_section(store, key, groups, n) for n, (key, groups) in enumerate(scene_groups(store).items())]
    page = "\n".join([
        "<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
        f"<title>{html.escape(title)}</title>", f"<style>{_STYLE}</style>", "</head>", "<body>",
        f"<h1>{html.escape(title)}</h1>",
        '<section id="flights">', "<h2>Flights in 3D</h2>", f'<p class="help">{_HELP.format(cells=MAP_CELLS)}</p>',
        *sections, "</section>",
        '<section id="report">', to_html(body, report, out), "</section>",
        # last, so that the text and the tables show while plotly.js is read
        f'<script type="text/javascript">{plotly_js()}</script>', f"<script>{_SCRIPT}</script>", "</body>", "</html>"])
    out.write_text(page, encoding="utf-8")
    return out
