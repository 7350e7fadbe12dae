"""`sarpath scene ...`: make scene files."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any, Callable, Optional

import typer
from rich.table import Table

from sarpath.cli.common import console, fail
from sarpath.scenario import Scene, SceneError, data_path, load_scene

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Make scene files: generated sites, crops of the Moving AI 3D maps, real OctoMaps, "
                       "the generalization suite.")


def _write(make: Callable[[], Any], output: Path, scene_of: Callable[[Any], Scene] = lambda s: s) -> tuple[Any, Path]:
    """What ``make()`` returns, and the file its scene was written to; bad
    input or an unsolvable scene is the one-line error exit."""
    try:
        made = make()
        return made, scene_of(made).dump(output)
    except (SceneError, ValueError, OSError) as e:
        fail(e)


@app.command("kinds")
def scene_kinds() -> None:
    """List the kinds of generated sites with their default size and options."""
    from sarpath.scenegen.kinds import REGISTRY

    table = Table(show_header=True, show_lines=True)
    table.add_column("kind")
    table.add_column("default size (m)")
    table.add_column("site")
    table.add_column("options (default)")
    for k in REGISTRY.values():
        options = "\n".join(f"{o.name} = {o.show(o.default)}: {o.help}" for o in k.options) or "none"
        table.add_row(k.name, " x ".join(f"{v:g}" for v in k.size), k.what, options)
    console.print(table)


@app.command("new")
def scene_new(
    kind: str = typer.Option(..., "--kind", help="forest, rubble, rooms, maze, building or cave "
                             "(`sarpath scene kinds` lists them with their options)"),
    seed: int = typer.Option(0, "--seed", help="random seed; the same seed gives the same file"),
    size: Optional[str] = typer.Option(None, "--size", help="site size XxYxZ in metres, e.g. 40x20x6 "
                                       "(default per kind)"),
    option: list[str] = typer.Option([], "--option", "--set", help="an option of the kind, key=value "
                                     "(repeatable), e.g. --option corridor=2 --option cells=8x8; --set, as "
                                     "`sarpath run` spells it, says the same"),
    output: Path = typer.Option(..., "-o", "--output", help="scene file to write (.yaml)"),
) -> None:
    """Generate a random, solvable scene and write it as a scene file (with
    its reference length)."""
    from sarpath.planners.registry import parse_assignments
    from sarpath.scenegen import generate, parse_size

    def make():
        dims = parse_size(size) if size is not None else None
        return generate(kind, seed, dims, options=parse_assignments(option, "--option"))  # type: ignore[arg-type]

    scene, path = _write(make, output)
    console.print(f"wrote {path} ({scene.name}: {len(scene.obstacles)} obstacles, "
                  f"reference length {scene.reference_length:.2f} m)", highlight=False)


@app.command("from-movingai")
def scene_from_movingai(
    map_file: str = typer.Argument(..., metavar="MAP.3dmap", help="a Moving AI 3D voxel map (data:... is relative "
                                   "to the data root, $SARPATH_DATA)"),
    scen: Optional[Path] = typer.Option(None, "--scen", help="its queries (default: MAP.3dmap.3dscen beside it)"),
    query: int = typer.Option(..., "--query", help="the query: 0 is the first line after the map name"),
    margin: Optional[int] = typer.Option(None, "--margin", help="voxels kept around start and goal on every axis "
                                         "(default: per axis, as many as an optimal path can use)"),
    voxel: float = typer.Option(1.0, "--voxel", help="voxel size in metres"),
    solid: bool = typer.Option(False, "--solid", help="blocked voxels as solid cubes a laser sees, for flying blind "
                               "(default: the benchmark's voxels exactly, for the true map)"),
    output: Path = typer.Option(..., "-o", "--output", help="scene file to write (.yaml)"),
) -> None:
    """A scene cropped from a Moving AI 3D map around one query, whose
    reference A* reproduces the benchmark's optimal cost (or, --solid, a
    crop to fly blind)."""
    from sarpath.scenegen.movingai import crop_scene

    crop, path = _write(lambda: crop_scene(data_path(map_file), scen, query, margin, voxel, solid), output,
                        lambda c: c.scene)
    if solid:
        cost = f"optimal {crop.optimal_cost:.6f} voxels on the benchmark's grid"
    else:
        same = "=" if abs(crop.astar_cost - crop.optimal_cost) <= 1e-6 else "!="
        cost = f"A* cost {crop.astar_cost:.6f} {same} optimal {crop.optimal_cost:.6f} voxels"
    console.print(f"wrote {path} ({crop.scene.name}: {len(crop.scene.obstacles)} boxes, crop {list(crop.lo)} to "
                  f"{list(crop.hi)}; {cost}, reference length {crop.scene.reference_length:.2f} m)", highlight=False)


@app.command("from-octomap")
def scene_from_octomap(
    map_file: str = typer.Argument(..., metavar="MAP.bt", help="an OctoMap file (binary .bt; data:... is relative "
                                   "to the data root, $SARPATH_DATA)"),
    bounds: Optional[str] = typer.Option(None, "--bounds", help="flight volume x0,y0,z0,x1,y1,z1 in metres "
                                         "(default: the box of the map's known free space, a radius inside)"),
    seed: int = typer.Option(0, "--seed", help="random seed of the start and goal; the same seed gives the same file"),
    radius: float = typer.Option(0.3, "--radius", help="vehicle radius in metres"),
    resolution: Optional[float] = typer.Option(None, "--resolution", help="planners' voxel in metres "
                                               "(default: the map's)"),
    output: Path = typer.Option(..., "-o", "--output", help="scene file to write (.yaml)"),
) -> None:
    """A scene over a real OctoMap, start and goal picked in known free space,
    far apart, out of each other's sight and joined through free space."""
    from sarpath.scenegen.octomap_site import octomap_site, parse_bounds

    scene, path = _write(lambda: octomap_site(data_path(map_file), parse_bounds(bounds) if bounds is not None else None, seed,
                                              radius, resolution), output)
    console.print(f"wrote {path} ({scene.name}: start {list(scene.start)}, goal {list(scene.goal)}, reference "
                  f"length {scene.reference_length:.2f} m)", highlight=False)


@app.command("suite")
def scene_suite(
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="folder to write the scene files into"),
    only: list[str] = typer.Option([], "--only", help="make only this scene of the suite (repeatable)"),
    force: bool = typer.Option(False, "--force", help="make every scene again, even when its file is the "
                               "recipe's (files are written only when they change)"),
) -> None:
    """The generalization suite: list its scenes, or (with -o) write them,
    each with its reference length, skipping those already written from the
    same recipe. Exits 1 when a scene could not be made."""
    from sarpath.scenegen.suite import entries, materialise, recipe

    try:
        chosen = entries(only or None)
    except ValueError as e:
        fail(e)
    if output is None:
        table = Table(show_header=True)
        table.add_column("scene")
        table.add_column("recipe")
        for e in chosen:
            r = recipe(e)
            table.add_row(e.name, ", ".join(f"{k}={v}" for k, v in r.items() if k not in ("name", "type")))
        console.print(table)
        console.print(f"{len(chosen)} scenes", highlight=False)
        return

    def show(m) -> None:
        why = f": {m.reason}" if m.reason else ""
        console.print(f"{m.status:9s} {m.path} ({m.seconds:.1f} s){why}", highlight=False)

    t0 = time.perf_counter()
    made = materialise(output, [e.name for e in chosen], force, show)
    failed = [m for m in made if m.status == "failed"]
    counts = {s: sum(m.status == s for m in made) for s in ("written", "unchanged", "kept", "failed")}
    console.print(", ".join(f"{n} {s}" for s, n in counts.items()) + f" in {time.perf_counter() - t0:.1f} s",
                  highlight=False)
    if failed:
        raise typer.Exit(1)


EXPORT_FORMATS = ("sdf",)


@app.command("export")
def scene_export(
    scene: str = typer.Argument(..., metavar="SCENE", help="a built-in scene's name or a scene file (.yaml)"),
    fmt: str = typer.Option(..., "--format", help="sdf: a Gazebo world (SDF 1.9), its meshes as STL files in "
                               "FILE's stem + _meshes/ beside it"),
    output: Path = typer.Option(..., "-o", "--output", help="file to write, e.g. world.sdf; its stem names the "
                                "world, as PX4_GZ_WORLD does"),
) -> None:
    """Write a scene's obstacles for another tool: as a Gazebo world, so that
    a PX4 SITL flight meets the same obstacles."""
    from sarpath.export.sdf import write_sdf

    if fmt not in EXPORT_FORMATS:
        fail(f"--format must be one of {', '.join(EXPORT_FORMATS)}, got {fmt!r}")
    try:
        loaded = load_scene(scene)
    except SceneError as e:
        fail(e)
    try:
        path = write_sdf(loaded, output)
    except SceneError as e:
        fail(e)
    except OSError as e:
        fail(f"-o {output}: cannot write {e.filename or output}: {e.strerror or e}")
    console.print(f"wrote {path} ({loaded.name}: {len(loaded.obstacles)} obstacles"
                  f"{', the OctoMap as one mesh' if loaded.octomap_path() is not None else ''})", highlight=False)
