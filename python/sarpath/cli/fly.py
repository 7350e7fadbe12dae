"""`sarpath run`, `sarpath scenes`, `sarpath planners`: fly a scene, list
what can be flown."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import typer
from rich.table import Table

from sarpath.cli.common import LASERS, console, err_console, fail, writable_folder, writable_folders
from sarpath.cli.outputs import EXPORTS, FORMATS, Flown, check_exports, write_output
from sarpath.export.frames import parse_origin, require_origin
from sarpath.planners import RECOMMENDED, ParameterError, parse_assignments, planner_params
from sarpath.scenario import Scene, SceneError, builtin_scenes, load_scene
from sarpath.scenario.advice import narrow_view, unseen_body, unseen_reach
from sarpath.scenario.sensors import PRESETS as SENSOR_PRESETS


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
        (f"Flight time (s, simulated, {result.loop.get('motion', 'linear')})", f"{result.sim_time_s:.1f}"),
        *_peak_rows(result),
        ("Map", result.map_mode),
        ("Min clearance (m)", "-" if result.min_clearance_m == float("inf") else f"{result.min_clearance_m:.3f}"),
        *_sensing_rows(result),
        ("Wall time (s)", f"{result.total_time_s:.3f}"),
        ("Result", "goal reached" if result.success else f"FAILED: {result.reason}"),
    ]
    for label, value in rows:
        table.add_row(label, value)
    return table


def _peak_rows(result) -> list[tuple[str, str]]:
    if result.motion is None:
        return []
    peaks = result.motion.peaks()
    at_once = "unbounded (at once)"
    return [("Peak speed (m/s)", f"{peaks.speed:.2f}"),
            ("Peak acceleration (m/s^2)", at_once if peaks.accel is None else f"{peaks.accel:.2f}"),
            ("Peak jerk (m/s^3)", at_once if peaks.jerk is None else f"{peaks.jerk:.2f}")]


def _sensing_rows(result) -> list[tuple[str, str]]:
    if result.map_mode != "sensor" or not result.scans:
        return []
    return [
        ("Scans", str(result.scans)),
        ("Sensing per scan (ms)", f"{1e3 * result.sensing_time_s / result.scans:.2f}"),
        ("Mapping per scan (ms)", f"{1e3 * result.mapping_time_s / result.scans:.2f}"),
    ]


def run(
    scene: str = typer.Argument(..., help="built-in scene name or path to a scene file"),
    planner: str = typer.Option(RECOMMENDED, help="planner name (`sarpath planners` lists them; the default is "
                                                  "the one recommended for a site nobody tuned for)"),
    seed: int = typer.Option(0, help="random seed; the run is reproducible from it"),
    set_: list[str] = typer.Option([], "--set", help="planner parameter override key=value (repeatable)"),
    out: Optional[Path] = typer.Option(None, help="folder for result.json, trajectory.png (and map.png)"),
    map_mode: Optional[str] = typer.Option(None, "--map", help="sensor | ground_truth (default: the scene's)"),
    sensor: Optional[str] = typer.Option(None, help=f"override the scene's laser: {LASERS}"),
    unknown: Optional[str] = typer.Option(None, help="free | occupied: how the map built in flight takes space no "
                                                     "scan has reached (default: the scene's mapping.unknown)"),
    clearance: Optional[str] = typer.Option(None, help="centre | exact: when an obstacle blocks a voxel, its "
                                                       "centre within radius + half a diagonal or a point of it "
                                                       "within the radius (default: the scene's grid.clearance)"),
    save_map: Optional[Path] = typer.Option(None, help="write the map built in flight as an OctoMap .bt file"),
    profile: Optional[str] = typer.Option(None, help="loop profile: default | thesis (fly to P(2), no turn, "
                                                     "iterations as the thesis counts them)"),
    motion: Optional[str] = typer.Option(None, help="linear | stop | smooth: the thesis' ideal (cruise speed "
                                                    "at once), rest to rest under the vehicle's limits, or not "
                                                    "stopping at each P(2) (default: the scene's loop.motion)"),
    replan_every: Optional[float] = typer.Option(None, help="smooth: plan on the move every S s (docs/loop.md)"),
    frontier: Optional[str] = typer.Option(None, help="straight | round: the frontier flown to, by the straight "
                                                      "line to the goal or the way round (default: loop.frontier)"),
    rerun: Optional[Path] = typer.Option(None, help="write the flight as a Rerun recording (.rrd: the scene, the "
                                                    "map as it grows, scans, plans, the vehicle in time); "
                                                    "`sarpath view FILE` opens it"),
    quiet: bool = typer.Option(False, "--quiet", help="no live line while the vehicle flies"),
    export: list[Path] = typer.Option([], "--export", help="also write FILE, by its extension (repeatable): " +
                                      "; ".join(f"{k} {e.what} ({e.doc})" for k, e in EXPORTS.items())),
    origin: Optional[str] = typer.Option(None, help="LAT,LON,ALT: where the scene's origin lies on the Earth "
                                                    "(WGS84 deg, deg, m), for the geodetic exports; default: the "
                                                    "scene's origin (docs/frames.md)"),
    mavlink: Optional[str] = typer.Option(None, help="after the flight, stream it in real time as PX4 offboard "
                                                     "setpoints to URL (udpin:0.0.0.0:14540 for PX4 SITL; "
                                                     "docs/px4.md)"),
    mavlink_mission: Optional[str] = typer.Option(None, help="after the flight, upload it as a mission to the "
                                                             "vehicle on URL (needs an origin; docs/px4.md)"),
    preset: Optional[Path] = typer.Option(None, help="a preset file (`sarpath tune --write-preset`): its planner "
                                                     "and parameters over the scene's; --set still overrides"),
) -> None:
    """Fly SCENE with a planner in the receding-horizon loop and print a summary."""
    from sarpath.loop import fly

    try:
        loaded = _as_asked(load_scene(scene), sensor, profile, unknown, clearance, origin,
                           {"motion": motion, "replan_every_s": replan_every, "frontier": frontier})
        planner, tuned = _preset(preset, planner)
        params = planner_params(planner, {**loaded.preset(planner), **tuned}, parse_assignments(set_))
        built_in_flight = (map_mode or loaded.map.mode) == "sensor"
        if save_map is not None and not built_in_flight:
            raise ValueError("--save-map needs a map built in flight: use --map sensor")
        check_exports(export, loaded, built_in_flight)
        if mavlink_mission is not None:
            require_origin(loaded)
        writable_folders(out, *(f.parent for f in (save_map, rerun, *export) if f is not None))
        for risk in (unseen_body(loaded, map_mode), unseen_reach(loaded, map_mode), narrow_view(loaded, map_mode)):
            if risk is not None:
                err_console.print(f"[yellow]warning:[/yellow] {risk}", markup=True, highlight=False)
        flying = f"flying {loaded.name} with {params.title}"
        with console.status(f"{flying}...") as status:
            live = not quiet and console.is_terminal
            # the folder keeps the record of a flight that built its map, for `sarpath export`
            recorded = rerun is not None or any(EXPORTS[f.suffix].recorded for f in export) or \
                (out is not None and built_in_flight)
            result = fly(loaded, planner, params, seed=seed, map_mode=map_mode, record=recorded,
                         progress=(lambda p: status.update(f"{flying}: {p}")) if live else None)
    except (SceneError, ParameterError, ValueError) as e:
        fail(e)
    console.print(summary_table(result, params))
    flown = Flown(result, loaded)
    written = _outputs(flown, f"{loaded.name}: {params.title}, seed {seed}", out, save_map, rerun)
    written += [flown.export(file) for file in export]
    if mavlink_mission is not None:
        written.append(flown.upload(mavlink_mission))
    if mavlink is not None:
        written.append(flown.stream(mavlink))
    if not all(written):
        raise typer.Exit(2)
    if not result.success:
        raise typer.Exit(1)


def _as_asked(scene: Scene, sensor: Optional[str], profile: Optional[str], unknown: Optional[str],
              clearance: Optional[str], origin: Optional[str], loop: dict[str, Any]) -> Scene:
    """The scene with the command line's changes (`loop`: the loop options,
    None where not given): the scene as flown."""
    loop = {k: v for k, v in loop.items() if v is not None}
    if sensor is not None:
        if sensor not in SENSOR_PRESETS:
            raise ParameterError(f"--sensor must be one of {', '.join(SENSOR_PRESETS)}, got {sensor!r}")
        scene = scene.replace(sensor=SENSOR_PRESETS[sensor])
    if profile is not None:
        scene = scene.replace(loop=profile)
    if loop:
        scene = scene.replace(loop={**scene.loop.model_dump(), **loop})
    if unknown is not None:
        scene = scene.replace(mapping={**scene.mapping.model_dump(), "unknown": unknown})
    if clearance is not None:
        scene = scene.replace(grid={**scene.grid.model_dump(), "clearance": clearance})
    if origin is not None:
        scene = scene.replace(origin=parse_origin(origin).model_dump(exclude_none=True))
    return scene


def _preset(path: Optional[Path], planner: str) -> tuple[str, dict]:
    """The planner and parameters of the preset at `path`; without one, `planner` and none."""
    if path is None:
        return planner, {}
    from sarpath.tune.preset import read_preset

    named, params = read_preset(path)
    if planner not in (RECOMMENDED, named):
        raise ValueError(f"--planner {planner} and --preset {path} (a preset for {named}): give one of them")
    return named, params


def _outputs(flown: Flown, title: str, out: Optional[Path], save_map: Optional[Path],
             rerun: Optional[Path]) -> list[bool]:
    """Write the flight's folder, map and replay where asked; whether each was written."""
    from sarpath.export.folder import RECORD, RESULT, SCENE
    from sarpath.replay import write_rrd
    from sarpath.viz import plot_map, plot_trajectory

    result, scene, written = flown.result, flown.scene, []
    if out is not None:
        written += [write_output(out / RESULT, result.save_json), write_output(out / SCENE, scene.dump),
                    write_output(out / "trajectory.png", lambda p: plot_trajectory(scene, result, p, title=title))]
        if result.record is not None:
            written.append(write_output(out / RECORD, result.record.save))
        if result.mapper is not None:
            written.append(write_output(out / "map.png", lambda p: plot_map(
                scene, result.mapper.occupied_centres(), result.trajectory, p)))
    if save_map is not None and result.mapper is not None:
        written.append(write_output(save_map, result.mapper.save))
    if rerun is not None:
        written.append(write_output(rerun, lambda p: write_rrd(result, scene, p)))
    return written


def export(
    folder: Path = typer.Argument(..., help="a flight's folder, as `sarpath run ... --out FOLDER` wrote it"),
    format_: Optional[str] = typer.Option(None, "--format", help=" | ".join(FORMATS) + ": what to write (default: "
                                                                 "by the extension of -o)"),
    output: Path = typer.Option(..., "-o", "--output", help="the file to write"),
    origin: Optional[str] = typer.Option(None, help="LAT,LON,ALT: the scene's origin on the Earth, for plan and "
                                                    "wpl (default: the scene's)"),
) -> None:
    """Write a flown flight (its folder) as a mission, a ROS 2 bag or a Gazebo world."""
    from sarpath.export.folder import load_flight

    try:
        if format_ is not None and format_ not in FORMATS:
            raise ValueError(f"--format must be one of {', '.join(FORMATS)}, got {format_!r}")
        suffix = FORMATS[format_] if format_ is not None else output.suffix
        if suffix not in EXPORTS:
            raise ValueError(f"-o {output}: give --format ({', '.join(FORMATS)}) or an extension of "
                             f"{', '.join(EXPORTS)}")
        result, scene = load_flight(folder)
        if origin is not None:
            scene = scene.replace(origin=parse_origin(origin).model_dump(exclude_none=True))
        if EXPORTS[suffix].recorded and result.record is None:
            raise ValueError(f"{folder} holds no record of what was sensed (a flight on the true map): "
                             f"{EXPORTS[suffix].what} needs one")
        check_exports([output.with_suffix(suffix)], scene, built_in_flight=True)
        writable_folder(output.parent)
    except (SceneError, ValueError) as e:
        fail(e)
    if not Flown(result, scene).export(output, suffix):
        raise typer.Exit(2)


def scenes() -> None:
    """List the built-in scenes."""
    table = Table(show_header=True)
    table.add_column("scene")
    table.add_column("description")
    for name, description in builtin_scenes():
        table.add_row(name, description)
    from sarpath.scenegen import KINDS

    table.add_row(" | ".join(KINDS),
                  "Generated: `sarpath scene new --kind KIND --seed N [--size XxYxZ] [--option key=value] -o FILE` "
                  "writes a solvable random scene, the same file for the same seed; `sarpath scene suite -o FOLDER` "
                  "writes the generalization suite")
    console.print(table)


def planners(
    name: Optional[str] = typer.Argument(None, help="one planner: its parameters in full"),
) -> None:
    """List every planner (the thesis', baselines, variants, peers and
    plug-ins) with its parameters and defaults."""
    from sarpath.planners import PlannerParams, planner_class
    from sarpath.planners import planners as registered

    try:
        chosen = {name: planner_class(name)} if name else registered()
    except ParameterError as e:
        fail(e)
    common = set(PlannerParams.model_fields)
    table = Table(show_header=True, show_lines=name is None)
    table.add_column("planner")
    table.add_column("kind")
    table.add_column("idea")
    table.add_column("parameters (default)")
    for key, cls in chosen.items():
        fields = [(f, info) for f, info in cls.model_fields.items() if name or f not in common]
        shown = "\n".join(f"{f} = {_default(info)}" + (f": {info.description}" if name and info.description else "")
                           for f, info in fields)
        table.add_row(key, cls.kind, cls.summary or (cls.__doc__ or "").strip().split("\n")[0], shown)
    console.print(table)


def _default(info) -> str:
    if info.is_required():
        return "(required)"
    v = info.default
    if isinstance(v, (tuple, list)):
        return "x".join(str(x) for x in v)
    return "none" if v is None else str(v)
