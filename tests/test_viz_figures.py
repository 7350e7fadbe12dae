"""Figures that read: a building's storeys as slices, no figure taller than
2,000 px, a colour bar for height, an OctoMap's voxels drawn, failed
flights marked where they ended and named in the legend."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib import image
from matplotlib.image import AxesImage

from sarpath.scenario import load_scene, parse_scene
from sarpath.scenegen import generate
from sarpath.viz import PathLayer, map_figure, paths_figure, plot_paths, plot_trajectory
from sarpath.viz.common import MAX_HEIGHT_PX


def _line(a, b, n=20):
    t = np.linspace(0.0, 1.0, n)[:, None]
    return (1 - t) * np.asarray(a, dtype=float) + t * np.asarray(b, dtype=float)


def _height(path) -> int:
    return image.imread(path).shape[0]


def test_a_building_gets_one_top_view_per_storey_with_its_own_part_of_the_path():
    scene = generate("building", 5077)  # two storeys, 20 x 30 x 7 m
    climb = np.vstack([_line(scene.start, [10, 12, 1.5]), _line([10, 12, 5.0], scene.goal)])
    fig = paths_figure(scene, [PathLayer((climb,), "flown path", "tab:blue")])
    titles = [ax.get_title(loc="left") for ax in fig.axes]
    assert [t.split(",")[0] for t in titles[:2]] == ["storey 2 of 2", "storey 1 of 2"]
    assert titles[2].startswith("side view")
    upper, lower = fig.axes[:2]
    # each storey draws bold only the part of the path inside it, cut where the path climbs through the slab
    bold = [ln for ln in lower.get_lines() if ln.get_color() == "tab:blue" and ln.get_alpha() in (None, 1.0)]
    assert bold and all(ln.get_linewidth() >= 1.5 for ln in bold)
    lower_x = np.concatenate([ln.get_xdata() for ln in bold])
    assert lower_x.max() <= 12.0 + 1e-9  # the lower storey's bold part ends where the path climbs (y to the right)
    upper_x = np.concatenate([ln.get_xdata() for ln in upper.get_lines()
                              if ln.get_color() == "tab:blue" and ln.get_alpha() in (None, 1.0)])
    assert upper_x.min() >= 12.0 - 1e-9


def test_the_floor_slab_does_not_grey_the_top_view(tmp_path):
    """The old top view of a two-storey building was one grey block: now
    most of each storey's view is near white."""
    scene = generate("building", 5077)
    out = plot_paths(scene, [], tmp_path / "b.png")
    img = image.imread(out)[..., :3]
    h = img.shape[0]
    storey = img[int(0.1 * h): int(0.35 * h), int(0.15 * img.shape[1]): int(0.85 * img.shape[1])]
    assert (storey.mean(axis=2) > 0.85).mean() > 0.6


@pytest.mark.parametrize("name", ["window", "rescue"])
def test_a_long_scene_is_drawn_along_its_length_and_not_taller_than_the_limit(tmp_path, name):
    scene = load_scene(name)  # 2,866 and 3,551 px tall before
    out = plot_trajectory(scene, _line(scene.start, scene.goal), tmp_path / "t.png")
    assert _height(out) <= MAX_HEIGHT_PX
    fig = paths_figure(scene, [])
    assert fig.axes[0].get_xlabel() == "y [m]" and fig.axes[0].yaxis_inverted()


def test_many_storeys_and_many_layers_stay_under_the_limit(tmp_path):
    scene = generate("building", 3, size=[20, 20, 16], options={"storeys": 5})
    layers = [PathLayer((_line(scene.start, scene.goal) + [0, 0.1 * k, 0],), f"planner {k}", f"C{k % 10}")
              for k in range(14)]
    layers += [PathLayer((_line(scene.start, [5, 5, 3]),), f"planner {k}: 1 failed", f"C{k}", ":", end="X")
               for k in range(6)]
    out = plot_paths(scene, layers, tmp_path / "many.png")
    assert _height(out) <= MAX_HEIGHT_PX
    assert len(paths_figure(scene, layers).axes) == 6  # five storeys and the side view


def test_long_legend_entries_are_not_cut_at_the_edges():
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    scene = load_scene("window")
    layers = [PathLayer((_line(scene.start, [5, 17, 3]),), f"pprm[n_samples={k}]: 5 failed (seeds 5, 6, 13, 17, 18)",
                        f"C{k}", ":", end="X") for k in range(4)]
    fig = paths_figure(scene, layers)
    renderer = FigureCanvasAgg(fig).get_renderer()
    fig.draw(renderer)
    box = fig.legends[0].get_window_extent(renderer)
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width


def test_an_octomap_scene_is_drawn_with_its_occupied_voxels():
    scene = load_scene("fr079")
    try:
        scene.octomap_path()
    except Exception as e:  # the shared data folder is not there
        pytest.skip(str(e))
    fig = paths_figure(scene, [PathLayer((_line(scene.start, scene.goal),), "flown path", "tab:blue")])
    top, side = fig.axes
    for ax in (top, side):
        (voxels,) = [a for a in ax.get_children() if isinstance(a, AxesImage)]
        alpha = voxels.get_array()[..., 3]
        assert (alpha > 0.3).mean() > 0.02  # walls, doors and lamps, not an empty frame
    # the top view is a section at flight height: the floor and the ceiling do not cover it
    (voxels,) = [a for a in top.get_children() if isinstance(a, AxesImage)]
    assert (voxels.get_array()[..., 3] > 0.3).mean() < 0.5
    assert any("occupied voxels" in t.get_text() for t in fig.legends[0].get_texts())


def test_a_failed_flight_is_marked_where_it_ended_and_named_in_the_legend(tmp_path):
    scene = load_scene("demo")
    stopped = _line(scene.start, [5.0, 4.0, 1.5], 8)
    layers = [PathLayer((_line(scene.start, scene.goal),), "prm (seed 0)", "tab:blue", "-", 1.6, "o"),
              PathLayer((stopped,), "prm: 1 failed (seed 3; X where it ended)", "tab:blue", ":", end="X")]
    fig = paths_figure(scene, layers)
    assert any("1 failed" in t.get_text() for t in fig.legends[0].get_texts())
    ends = [ln for ln in fig.axes[0].get_lines() if ln.get_marker() == "X"]
    assert [(ln.get_xdata()[0], ln.get_ydata()[0]) for ln in ends] == [(5.0, 4.0)]


@pytest.mark.parametrize("collision", [None, [9.4, 3.0, 2.0]])
def test_a_failed_flight_ends_at_its_x(monkeypatch, tmp_path, collision):
    from types import SimpleNamespace

    import sarpath.viz.paths

    figures = []
    monkeypatch.setattr(sarpath.viz.paths, "save", lambda fig, path: figures.append(fig) or path)
    scene = load_scene("demo")
    flight = SimpleNamespace(success=False, reason="collision" if collision else "no path", scene="demo",
                             planner="prm", seed=0, trajectory=_line([2, 3, 2], [18, 3, 2], 5), collision_point=collision)
    plot_trajectory(scene, flight, tmp_path / "f.png")
    top = figures[0].axes[0]
    (end,) = [ln for ln in top.get_lines() if ln.get_marker() == "X"]
    flown = [ln for ln in top.get_lines() if ln.get_color() == "tab:purple" and ln.get_linestyle() == "-"]
    assert flown[0].get_xdata()[-1] == end.get_xdata()[0] == (9.4 if collision else 18.0)
    legend = [t.get_text() for t in figures[0].legends[0].get_texts()]
    assert any(t.startswith("flown path, failed") for t in legend)


def test_the_bench_figure_shows_its_failed_flights(tmp_path, monkeypatch):
    import sarpath.viz
    from sarpath.bench import Store, expand, parse_grid, parse_seeds, run_campaign
    from sarpath.bench.report import write_report

    specs = expand(["demo"], ["prm"], parse_grid(["n_samples=3,400"]), parse_seeds(2), "ground_truth")
    drawn = []

    def plot_paths(scene, layers, path, title="", marks=()):
        drawn.append((scene, layers, title))
        return sarpath.viz.paths.plot_paths(scene, layers, path, title, marks)

    monkeypatch.setattr(sarpath.viz, "plot_paths", plot_paths)
    with Store(tmp_path / "bench.db") as store:
        run_campaign(specs, store)
        failed = [r for r in store.runs() if not r.success]
        assert failed  # three samples find no path in the demo scene
        write_report(store, tmp_path / "report.md")
    (scene, layers, title), = drawn
    fig = paths_figure(scene, layers, title)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    for config in {r.config for r in failed}:
        n = sum(r.config == config for r in failed)
        assert any(t.startswith(f"{config}: {n} failed") for t in legend), legend
    assert sum(ln.get_marker() == "X" for ln in fig.axes[0].get_lines()) == len(failed)


def test_the_map_built_in_flight_has_a_colour_bar_for_height():
    scene = load_scene("demo")
    rng = np.random.default_rng(0)
    occupied = rng.uniform(scene.bounds.min, scene.bounds.max, size=(500, 3))
    fig = map_figure(scene, occupied, _line(scene.start, scene.goal))
    (bar,) = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert "[m]" in bar.get_ylabel()
    lo, hi = bar.get_ylim()
    assert lo <= occupied[:, 2].min() and hi >= occupied[:, 2].max()


def test_an_empty_scene_and_a_single_point_path_still_draw(tmp_path):
    scene = parse_scene({"name": "e", "bounds": {"min": [0, 0, 0], "max": [4, 4, 2]},
                         "start": [1, 1, 1], "goal": [3, 3, 1]})
    out = plot_paths(scene, [PathLayer((np.array([[1.0, 1.0, 1.0]]),), "stayed", "tab:red", end="X")],
                     tmp_path / "e.png")
    assert _height(out) <= MAX_HEIGHT_PX
