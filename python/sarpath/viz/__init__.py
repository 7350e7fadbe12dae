"""Figures of scenes, flights, maps and clusters, drawn with matplotlib's
object API on the Agg canvas (no pyplot, no display needed), so they are
safe in tests, CI and worker threads."""

from sarpath.viz.common import PathLayer, convex_hull_2d
from sarpath.viz.paths import paths_figure, plot_paths, plot_scene, plot_trajectory
from sarpath.viz.maps import map_figure, plot_clusters, plot_map
from sarpath.viz.views import plot_scene_3d, plot_scene_overview

__all__ = ["PathLayer", "paths_figure", "plot_paths", "plot_trajectory", "plot_scene", "plot_scene_3d",
           "plot_scene_overview", "map_figure", "plot_map", "plot_clusters", "convex_hull_2d"]
