"""The `sarpath` command line."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table

from sarpath.planners import ParameterError, parse_assignments, planner_params
from sarpath.scenario import SceneError, builtin_scenes, load_scene

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Real-time 3D path planning for UAVs in search-and-rescue sites.")
console = Console()
err_console = Console(stderr=True)


def summary_table(result, params) -> Table:
    """One column laid out like the thesis' tables 6.3-6.5."""
    table = Table(title=f"{result.scene}: {params.title}, seed {result.seed}", show_header=True)
    table.add_column("")
    table.add_column(params.title, justify="right")
    rows = [
        ("Mean planning time (s)", f"{result.mean_planning_time_s:.4f}"),
        ("Total planning time (s)", f"{result.total_planning_time_s:.4f}"),
        ("Iterations", str(result.iterations)),
        *params.table(),
        ("Distance flown (m)", f"{result.distance_m:.2f}"),
        ("Distance / reference", "-" if result.distance_ratio is None else f"{result.distance_ratio:.3f}"),
        ("Map", result.map_mode),
        ("Min clearance (m)", "-" if result.min_clearance_m == float("inf") else f"{result.min_clearance_m:.3f}"),
        *_sensing_rows(result),
        ("Wall time (s)", f"{result.total_time_s:.3f}"),
        ("Result", "goal reached" if result.success else f"FAILED: {result.reason}"),
    ]
    for label, value in rows:
        table.add_row(label, value)
    return table


def _sensing_rows(result) -> list[tuple[str, str]]:
    if result.map_mode != "sensor" or not result.scans:
        return []
    return [
        ("Scans", str(result.scans)),
        ("Sensing per scan (ms)", f"{1e3 * result.sensing_time_s / result.scans:.2f}"),
        ("Mapping per scan (ms)", f"{1e3 * result.mapping_time_s / result.scans:.2f}"),
    ]


@app.command()
def run(
    scene: str = typer.Argument(..., help="built-in scene name or path to a scene file"),
    planner: str = typer.Option("prm", help="planner name (`sarpath planners` lists them)"),
    seed: int = typer.Option(0, help="random seed; the run is reproducible from it"),
    set_: list[str] = typer.Option([], "--set", help="planner parameter override key=value (repeatable)"),
    out: Optional[Path] = typer.Option(None, help="folder for result.json, trajectory.png (and map.png)"),
    map_mode: Optional[str] = typer.Option(None, "--map", help="sensor | ground_truth (default: the scene's)"),
    sensor: Optional[str] = typer.Option(None, help="hokuyo | lidar3d: override the scene's laser"),
    save_map: Optional[Path] = typer.Option(None, help="write the map built in flight as an OctoMap .bt file"),
) -> None:
    """Fly SCENE with a planner in the receding-horizon loop and print a summary."""
    from sarpath.loop import fly
    from sarpath.viz import plot_map, plot_trajectory

    try:
        loaded = load_scene(scene)
        if sensor is not None:
            loaded = loaded.replace(sensor={"type": sensor})
        params = planner_params(planner, loaded.preset(planner), parse_assignments(set_))
        if save_map is not None and (map_mode or loaded.map.mode) != "sensor":
            raise ValueError("--save-map needs a map built in flight: use --map sensor")
        with console.status(f"flying {loaded.name} with {params.title}..."):
            result = fly(loaded, planner, params, seed=seed, map_mode=map_mode)
    except (SceneError, ParameterError, ValueError) as e:
        err_console.print(f"[red]error:[/red] {e}", markup=True, highlight=False)
        raise typer.Exit(2) from None
    console.print(summary_table(result, params))
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        result.save_json(out / "result.json")
        plot_trajectory(loaded, result.trajectory, out / "trajectory.png",
                        title=f"{loaded.name}: {params.title}, seed {seed}, "
                              f"{'reached' if result.success else 'failed'}")
        console.print(f"wrote {out / 'result.json'} and {out / 'trajectory.png'}")
        if result.mapper is not None:
            plot_map(loaded, result.mapper.occupied_centres(), result.trajectory, out / "map.png")
            console.print(f"wrote {out / 'map.png'}")
    if save_map is not None and result.mapper is not None:
        console.print(f"wrote {result.mapper.save(save_map)}")
    if not result.success:
        raise typer.Exit(1)


@app.command()
def scenes() -> None:
    """List the built-in scenes."""
    table = Table(show_header=True)
    table.add_column("scene")
    table.add_column("description")
    for name, description in builtin_scenes():
        table.add_row(name, description)
    from sarpath.scenegen import KINDS

    table.add_row(" | ".join(KINDS),
                  "Generated: `sarpath scene new --kind KIND --seed N [--size XxYxZ] -o FILE` writes a "
                  "solvable random scene, the same file for the same seed")
    console.print(table)


scene_app = typer.Typer(add_completion=False, no_args_is_help=True,
                        help="Make scene files (random forests, rubble fields and rooms).")


@scene_app.command("new")
def scene_new(
    kind: str = typer.Option(..., "--kind", help="forest, rubble or rooms"),
    seed: int = typer.Option(0, "--seed", help="random seed; the same seed gives the same file"),
    size: Optional[str] = typer.Option(None, "--size", help="site size XxYxZ in metres, e.g. 40x20x6 "
                                       "(default per kind)"),
    output: Path = typer.Option(..., "-o", "--output", help="scene file to write (.yaml)"),
) -> None:
    """Generate a random, solvable scene and write it as a scene file."""
    from sarpath.scenegen import generate, parse_size

    try:
        dims = parse_size(size) if size is not None else None
        scene = generate(kind, seed, dims)  # type: ignore[arg-type]
        path = scene.dump(output)
    except (SceneError, ValueError, OSError) as e:
        err_console.print(f"[red]error:[/red] {e}", markup=True, highlight=False)
        raise typer.Exit(2) from None
    console.print(f"wrote {path} ({scene.name}: {len(scene.obstacles)} obstacles)", highlight=False)


app.add_typer(scene_app, name="scene")

from sarpath.bench import cli as _bench_cli  # noqa: E402 - the benchmark's commands live with the benchmark

app.command("bench")(_bench_cli.bench)
app.command("report")(_bench_cli.report)


@app.command()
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
        err_console.print(f"[red]error:[/red] {e}", markup=True, highlight=False)
        raise typer.Exit(2) from None
    console.print(
        f"{loaded.name}: reference length {ref.length:.2f} m (26-connected A* {ref.astar_length:.2f} m, "
        f"{len(ref.path) - 1} legs, {ref.seconds:.2f} s)",
        highlight=False,
    )
    if write:
        if loaded.source is None:
            err_console.print("[red]error:[/red] the scene has no file to write to", markup=True)
            raise typer.Exit(2)
        path = write_reference_length(loaded.source, ref.length)
        console.print(f"wrote reference_length: {round(ref.length, 2):.2f} to {path}", highlight=False)
    if out is not None:
        from sarpath.viz import plot_trajectory

        out.mkdir(parents=True, exist_ok=True)
        fig = plot_trajectory(loaded, ref.path, out / "reference.png",
                              title=f"{loaded.name}: reference path, {ref.length:.2f} m")
        console.print(f"wrote {fig}")


@app.command()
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
        err_console.print(f"[red]error:[/red] {e}", markup=True, highlight=False)
        raise typer.Exit(2) from None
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


if __name__ == "__main__":
    app()
