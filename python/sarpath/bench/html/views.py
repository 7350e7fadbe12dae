"""The page's figures of one scene as flown one way (a report's scene
group): every flight in 3D with the true obstacles and the map each built
in flight, and box plots across seeds. Plotly figures, from the store alone.

What keeps the page small: numbers go as base64 typed arrays (plotly's JSON),
every map built in flight is coarsened to at most `MAP_CELLS` cells, and a
scene of more than `MAX_BOXES` boxes (an OctoMap site's leaves) is drawn as
the same kind of coarsened cloud of its boxes' centres, `OBSTACLE_CELLS` at
most."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from sarpath.bench.report import Group
from sarpath.bench.store import Store
from sarpath.bench.thesis import thesis_result

if TYPE_CHECKING:
    from sarpath.bench.record import RunRow
    from sarpath.scenario import Scene

#: the most cells of one flight's map the page draws; a map of more is coarsened by a whole factor
MAP_CELLS = 5000
#: the most boxes drawn as solids; beyond, their centres as a cloud of at most `OBSTACLE_CELLS`
MAX_BOXES = 4000
OBSTACLE_CELLS = 10_000
#: plotly's qualitative colours, one per configuration
COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf", "#d62728",
           "#7f7f7f")
_F32 = npt.NDArray[np.float32]

# the 12 triangles of a box over its 8 corners, numbered as `ObstacleGeometry.box_corners` (x slowest, z fastest)
_BOX_TRIANGLES = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                           [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]], dtype=np.int32)


def coarsened(cells: npt.NDArray[np.integer], most: int) -> tuple[npt.NDArray[np.int64], int]:
    """Lattice cells merged into cells `factor` times larger, the least whole
    factor that leaves at most `most`; the merged cells and the factor."""
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    # a map is surfaces: merging by a factor f leaves about 1 / f^2 of its cells
    factor = max(1, int(np.sqrt(len(cells) / most)))
    while True:
        merged = np.unique(np.floor_divide(cells, factor), axis=0)
        if len(merged) <= most:
            return merged, factor
        factor += 1


def _waypoints(store: Store, run: RunRow) -> _F32:
    """Where a run stored before its curve was flew: its waypoints."""
    its = store.iterations(run.run_key)
    points: list[tuple[float | None, ...]] = [(its[0].px, its[0].py, its[0].pz)] if its else []
    points += [(i.wx, i.wy, i.wz) for i in its if i.planned and i.wx is not None]
    return np.asarray(points, dtype=np.float32).reshape(-1, 3)


def _xyz(points: npt.ArrayLike) -> dict[str, _F32]:
    p = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    return {"x": p[:, 0], "y": p[:, 1], "z": p[:, 2]}


def obstacle_traces(scene: Scene) -> list[go.Mesh3d | go.Scatter3d]:
    """The true obstacles: boxes and meshes as translucent solids, an
    OctoMap site's many leaves as a cloud of their centres."""
    from sarpath.sim import scene_geometry

    geometry = scene_geometry(scene)
    style = {"color": "#8a8f98", "opacity": 0.3, "flatshading": True, "hoverinfo": "skip", "showlegend": True,
             "legendgroup": "obstacles"}
    traces: list[go.Mesh3d | go.Scatter3d] = []
    if 0 < geometry.n_boxes <= MAX_BOXES:
        corners = geometry.box_corners().reshape(-1, 3)
        triangles = (_BOX_TRIANGLES[None] + 8 * np.arange(geometry.n_boxes)[:, None, None]).reshape(-1, 3)
        traces.append(go.Mesh3d(**_xyz(corners), i=triangles[:, 0], j=triangles[:, 1], k=triangles[:, 2],
                                name="obstacles", **style))
    elif geometry.n_boxes:
        step = float(np.min(geometry.box_half_extents)) * 2
        cells, factor = coarsened(np.floor(geometry.box_centers / step), OBSTACLE_CELLS)
        traces.append(go.Scatter3d(**_xyz((cells + 0.5) * factor * step), mode="markers", name="obstacles",
                                   marker={"size": 2, "color": "#8a8f98", "symbol": "square"},
                                   hoverinfo="skip", legendgroup="obstacles"))
    for vertices, triangles in zip(geometry.mesh_vertices, geometry.mesh_triangles):
        t = np.asarray(triangles, dtype=np.int32)
        traces.append(go.Mesh3d(**_xyz(vertices), i=t[:, 0], j=t[:, 1], k=t[:, 2], name="obstacles",
                                **{**style, "showlegend": not traces}))
    return traces


def _label(run: RunRow) -> str:
    return f"{run.config}, seed {run.seed}"


def _outcome(run: RunRow) -> str:
    return "reached the goal" if run.success else f"failed: {run.reason}"


def flight_traces(store: Store, groups: list[Group]) -> tuple[list[go.Scatter3d], list[tuple[str, go.Scatter3d]]]:
    """Each flight's curve (a failed one marked where it ended) and, for a
    flight on a map built in flight, that map, coarsened, by flight."""
    lines: list[go.Scatter3d] = []
    maps: list[tuple[str, go.Scatter3d]] = []
    for n, g in enumerate(groups):
        colour = COLOURS[n % len(COLOURS)]
        for k, run in enumerate(sorted(g.runs, key=lambda r: r.seed)):
            trace = store.flight(run.run_key)
            path = trace.points() if trace is not None else _waypoints(store, run)
            text = f"{_label(run)}: {_outcome(run)}"
            lines.append(go.Scatter3d(**_xyz(path), mode="lines", name=_label(run), legendgroup=g.config,
                                      legendgrouptitle={"text": g.config} if k == 0 else None,
                                      line={"color": colour, "width": 4}, hovertext=text, hoverinfo="text"))
            if not run.success and len(path):
                lines.append(go.Scatter3d(**_xyz(path[-1:]), mode="markers", name=f"{_label(run)}: ended here",
                                          legendgroup=g.config, showlegend=False, hovertext=text, hoverinfo="text",
                                          marker={"symbol": "x", "size": 7, "color": "#d62728",
                                                  "line": {"color": colour, "width": 2}}))
            if trace is not None and trace.map_resolution is not None:
                cells, factor = coarsened(trace.occupied(), MAP_CELLS)
                size = factor * trace.map_resolution
                centres = (cells + 0.5) * size
                maps.append((_label(run), go.Scatter3d(
                    **_xyz(centres), mode="markers", name=f"map of {_label(run)} ({size:.2g} m cells)",
                    marker={"size": 2.5, "symbol": "square", "color": centres[:, 2].astype(np.float32),
                            "colorscale": "Viridis"},
                    hoverinfo="skip", showlegend=True, legendgroup="map")))
    return lines, maps


def flight_view(store: Store, scene: Scene, groups: list[Group], title: str) -> go.Figure:
    """Every flight of the scene group in 3D over the true obstacles; the
    map built in flight of one flight at a time, chosen in the menu."""
    fig = go.Figure()
    for t in obstacle_traces(scene):
        fig.add_trace(t)
    ends = np.asarray([scene.start, scene.goal], dtype=np.float32)
    fig.add_trace(go.Scatter3d(**_xyz(ends), mode="markers+text", text=["start", "goal"], name="start, goal",
                               marker={"size": 5, "color": ["#2ca02c", "#d62728"], "symbol": "diamond"},
                               hoverinfo="text"))
    lines, maps = flight_traces(store, groups)
    for t in lines:
        fig.add_trace(t)
    first_map = len(fig.data)
    for i, (_, t) in enumerate(maps):
        t.visible = i == 0
        fig.add_trace(t)
    lo, hi = np.asarray(scene.bounds.min), np.asarray(scene.bounds.max)
    axes = {name: {"range": [float(lo[k]), float(hi[k])], "title": f"{name} (m)"} for k, name in enumerate("xyz")}
    fig.update_layout(
        title={"text": title, "font": {"size": 14}}, height=640, margin={"l": 0, "r": 0, "t": 40, "b": 0},
        # true proportions, the longest side of a length that fills the frame from plotly's default eye:
        # plotly's "data" keeps the volume of a unit cube instead, which blows a long flat site out of it
        scene={"xaxis": axes["x"], "yaxis": axes["y"], "zaxis": axes["z"], "aspectmode": "manual",
               "aspectratio": dict(zip("xyz", (float(v) for v in 1.8 * (hi - lo) / np.max(hi - lo))))},
        legend={"groupclick": "toggleitem", "itemsizing": "constant", "font": {"size": 10}},
        uirevision="keep")
    if maps:
        indices = list(range(first_map, first_map + len(maps)))
        buttons = [{"label": f"map of {label}", "method": "restyle",
                    "args": [{"visible": [j == i for j in range(len(maps))]}, indices]}
                   for i, (label, _) in enumerate(maps)]
        buttons.append({"label": "no map", "method": "restyle", "args": [{"visible": [False] * len(maps)}, indices]})
        fig.update_layout(updatemenus=[{"buttons": buttons, "x": 0.0, "y": 1.0, "xanchor": "left", "yanchor": "top",
                                        "bgcolor": "white", "font": {"size": 11}}])
    return fig


def box_plots(groups: list[Group], scene_name: str, title: str) -> go.Figure:
    """Mean planning time per iteration (every run) and distance flown
    (runs that reached the goal) across seeds, the thesis' single run marked."""
    fig = make_subplots(rows=1, cols=2, subplot_titles=("mean planning time per iteration (ms)",
                                                        "distance flown, reached runs (m)"))
    thesis_shown = False
    times: list[float] = []
    for n, g in enumerate(groups):
        colour = COLOURS[n % len(COLOURS)]
        timed = [(r.seed, 1e3 * r.plan_mean_s) for r in g.runs if r.plan_mean_s is not None]
        reached = [(r.seed, r.distance_m) for r in g.successes if r.distance_m is not None]
        times += [ms for _, ms in timed]
        for col, points in ((1, timed), (2, reached)):
            fig.add_trace(go.Box(y=[v for _, v in points], name=g.config, boxpoints="all", jitter=0.4, pointpos=0,
                                 marker={"color": colour, "size": 5}, line={"color": colour}, showlegend=False,
                                 text=[f"seed {seed}" for seed, _ in points], hoverinfo="y+text"), row=1, col=col)
        t = thesis_result(scene_name, g.planner) if g.is_default else None
        if t is not None:
            times.append(1e3 * t.mean_planning_s)
            for col, y in ((1, times[-1]), (2, t.distance_m)):
                fig.add_trace(go.Scatter(x=[g.config], y=[y], mode="markers", name="thesis (1 run)",
                                         marker={"symbol": "x", "size": 11, "color": "#d62728"},
                                         showlegend=not thesis_shown, legendgroup="thesis"), row=1, col=col)
                thesis_shown = True
    positive = [ms for ms in times if ms > 0]
    if positive and max(positive) > 20 * min(positive):
        # the thesis' Matlab times sit hundreds of times above ours
        fig.update_yaxes(type="log", row=1, col=1)
    fig.update_layout(title={"text": title, "font": {"size": 14}}, height=380,
                      margin={"l": 50, "r": 10, "t": 60, "b": 40})
    return fig
