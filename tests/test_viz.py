"""Tests for sarpath.viz: figures are written as real PNGs."""

from __future__ import annotations

import numpy as np
import pytest

from sarpath.scenario import load_scene, parse_scene
from sarpath.viz import convex_hull_2d, plot_scene, plot_trajectory

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def fake_trajectory(scene, n=12):
    t = np.linspace(0.0, 1.0, n)[:, None]
    line = (1 - t) * np.array(scene.start) + t * np.array(scene.goal)
    line[:, 2] += np.sin(np.pi * t[:, 0])  # some altitude change
    return line


def read_png(path):
    from matplotlib import image

    return image.imread(path)


def test_plot_trajectory_demo_writes_png(tmp_path):
    scene = load_scene("demo")
    traj = fake_trajectory(scene)
    out = plot_trajectory(scene, traj, tmp_path / "figs" / "demo.png", title="demo run",
                          planned=traj + [0.0, 0.3, 0.0])
    assert out == tmp_path / "figs" / "demo.png"
    data = out.read_bytes()
    assert data.startswith(PNG_MAGIC) and len(data) > 10_000
    img = read_png(out)
    h, w = img.shape[:2]
    assert w > 600 and h > 400
    # not a blank image: several distinct colours present
    assert len(np.unique(img.reshape(-1, img.shape[2])[:, :3].round(2), axis=0)) > 10


def test_plot_scene_without_trajectory(tmp_path):
    out = plot_scene(load_scene("cluttered"), str(tmp_path / "c.png"))
    assert out.read_bytes().startswith(PNG_MAGIC)


def test_extra_columns_and_empty_trajectory(tmp_path):
    scene = load_scene("demo")
    traj = np.c_[fake_trajectory(scene), np.arange(12.0)]  # x, y, z, t
    assert plot_trajectory(scene, traj, tmp_path / "a.png").stat().st_size > 0
    assert plot_trajectory(scene, np.zeros((0, 3)), tmp_path / "b.png").stat().st_size > 0


def test_bad_trajectory_shape(tmp_path):
    scene = load_scene("demo")
    with pytest.raises(ValueError, match="trajectory"):
        plot_trajectory(scene, np.zeros((5, 2)), tmp_path / "x.png")
    with pytest.raises(ValueError, match="planned"):
        plot_trajectory(scene, None, tmp_path / "x.png", planned=np.zeros(3))


def test_trajectory_outside_volume_still_plots(tmp_path):
    scene = parse_scene({"name": "e", "bounds": {"min": [0, 0, 0], "max": [4, 4, 2]},
                         "start": [1, 1, 1], "goal": [3, 3, 1]})
    out = plot_trajectory(scene, np.array([[1, 1, 1], [8, 8, 3]]), tmp_path / "e.png")
    assert out.read_bytes().startswith(PNG_MAGIC)


def test_convex_hull_2d():
    pts = np.array([[0, 0], [2, 0], [2, 1], [0, 1], [1, 0.5], [1, 0], [0, 0]], float)
    hull = convex_hull_2d(pts)
    assert {tuple(p) for p in hull} == {(0, 0), (2, 0), (2, 1), (0, 1)}
    # counter-clockwise: positive signed area
    x, y = hull[:, 0], hull[:, 1]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) == pytest.approx(2.0)


def test_plot_scene_3d_with_survey_and_trajectory(tmp_path):
    from sarpath.viz import plot_scene_3d

    scene = load_scene("polygons")
    out = plot_scene_3d(scene, tmp_path / "p3d.png", trajectory=fake_trajectory(scene), elev=20, azim=30)
    img = read_png(out)
    assert out.read_bytes().startswith(PNG_MAGIC) and img.shape[1] > 600
    assert len(np.unique(img.reshape(-1, img.shape[2])[:, :3].round(2), axis=0)) > 10
    with pytest.raises(ValueError, match="trajectory"):
        plot_scene_3d(scene, tmp_path / "x.png", trajectory=np.zeros(4))


@pytest.mark.parametrize("name", ["window", "demo"])
def test_plot_scene_overview_layouts(tmp_path, name):
    from sarpath.viz import plot_scene_overview

    out = plot_scene_overview(load_scene(name), tmp_path / f"{name}.png")
    img = read_png(out)
    h, w = img.shape[:2]
    assert out.read_bytes().startswith(PNG_MAGIC) and w > 800 and h > 400
    if name == "window":  # along y: the three panels are stacked
        assert h > 0.8 * w
