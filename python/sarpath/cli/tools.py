"""`sarpath reference` and `sarpath clusters`: the tools around a scene."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from sarpath.cli.common import console, fail
from sarpath.scenario import SceneError, load_scene


def reference(
    scene: str = typer.Argument(..., help="built-in scene name or path to a scene file"),
    write: bool = typer.Option(False, "--write", help="store reference_length (0.01 m) in the scene file"),
    out: Optional[Path] = typer.Option(None, help="folder for reference.png (the path over the scene)"),
) -> None:
    """Shortest collision-free path from start to goal on the ground-truth grid
    (26-connected A*, then shortened); prints its length and the A* length."""
    from sarpath.reference import reference_path, write_reference_length

    try:
        loaded = load_scene(scene)
        ref = reference_path(loaded)
    except (SceneError, ValueError) as e:
        fail(e)
    console.print(
        f"{loaded.name}: reference length {ref.length:.2f} m (26-connected A* {ref.astar_length:.2f} m, "
        f"{len(ref.path) - 1} legs, {ref.seconds:.2f} s)",
        highlight=False,
    )
    if write:
        if loaded.source is None:
            fail("the scene has no file to write to")
        path = write_reference_length(loaded.source, ref.length)
        console.print(f"wrote reference_length: {round(ref.length, 2):.2f} to {path}", highlight=False)
    if out is not None:
        from sarpath.viz import plot_trajectory

        out.mkdir(parents=True, exist_ok=True)
        fig = plot_trajectory(loaded, ref.path, out / "reference.png",
                              title=f"{loaded.name}: reference path, {ref.length:.2f} m")
        console.print(f"wrote {fig}")


def clusters(
    scene: str = typer.Argument(..., help="built-in scene name or path to a scene file (with survey and faces)"),
    method: str = typer.Option("both", help="thesis, components or both"),
    out: Optional[Path] = typer.Option(None, help="folder for clusters_<method>.png"),
    seed: int = typer.Option(0, help="seed of the laser noise"),
    step: float = typer.Option(0.25, help="metres flown between scans along the survey path"),
    set_: list[str] = typer.Option([], "--set", help="clustering parameter key=value (repeatable; both methods)"),
) -> None:
    """Fly the scene's survey path with the laser into OctoMap, cluster the
    occupied voxels into faces (thesis ch. 5), and score the clusters against
    the scene's ground-truth faces."""
    from sarpath.clustering import METHODS, ClusterParamError, cluster, score_faces
    from sarpath.mapping import survey_map

    methods = METHODS if method == "both" else (method,)
    try:
        if method != "both" and method not in METHODS:
            raise ValueError(f"method must be thesis, components or both, got {method!r}")
        extra = {}
        for a in set_:
            key, sep, value = a.partition("=")
            if not sep:
                raise ValueError(f"--set expects key=value, got {a!r}")
            extra[key.strip()] = value.strip()
        loaded = load_scene(scene)
        if not loaded.faces:
            raise ValueError(f"scene {loaded.name!r} has no ground-truth faces")
        with console.status(f"flying the survey of {loaded.name}..."):
            points = survey_map(loaded, step=step, seed=seed)
        results = []
        for m in methods:
            from sarpath.clustering import _MODELS

            fields = _MODELS[m].model_fields
            cl = cluster(points, m, **{k: v for k, v in extra.items() if k in fields})
            results.append((m, cl, score_faces(points, cl, loaded.faces)))
    except (SceneError, ClusterParamError, ValueError) as e:
        fail(e)
    table = Table(title=f"{loaded.name}: clustering {len(points)} occupied voxels (survey flight, Hokuyo)")
    table.add_column("")
    for m, _, _ in results:
        table.add_column(m, justify="right")
    rows = [
        ("Clusters", lambda s: str(s.n_clusters)),
        ("Faces matched / observed", lambda s: f"{s.matched} / {s.faces_observed}"),
        ("Face recall (observed faces)", lambda s: f"{s.recall_observed:.3f}"),
        ("Face recall (all faces)", lambda s: f"{s.recall:.3f} of {s.faces}"),
        ("Cluster purity", lambda s: f"{s.purity:.3f}"),
        ("Time (ms)", lambda s: f"{1e3 * s.time_s:.2f}"),
    ]
    for label, f in rows:
        table.add_row(label, *[f(s) for _, _, s in results])
    console.print(table)
    if out is not None:
        from sarpath.viz import plot_clusters

        for m, cl, s in results:
            fig = plot_clusters(loaded, points, cl, Path(out) / f"clusters_{m}.png",
                                title=f"{loaded.name}: {s.n_clusters} clusters ({m}), "
                                      f"{s.matched}/{s.faces_observed} observed faces matched")
            console.print(f"wrote {fig}")


