"""The `sarpath` command line."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.table import Table

from sarpath.planning import ParameterError, parse_assignments, planner_params, PLANNERS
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
        ("Min clearance (m)", "-" if result.min_clearance_m == float("inf") else f"{result.min_clearance_m:.3f}"),
        ("Wall time (s)", f"{result.total_time_s:.3f}"),
        ("Result", "goal reached" if result.success else f"FAILED: {result.reason}"),
    ]
    for label, value in rows:
        table.add_row(label, value)
    return table


@app.command()
def run(
    scene: str = typer.Argument(..., help="built-in scene name or path to a scene file"),
    planner: str = typer.Option("prm", help=f"planner: {', '.join(PLANNERS)}"),
    seed: int = typer.Option(0, help="random seed; the run is reproducible from it"),
    set_: list[str] = typer.Option([], "--set", help="planner parameter override key=value (repeatable)"),
    out: Optional[Path] = typer.Option(None, help="folder for result.json and trajectory.png"),
) -> None:
    """Fly SCENE with a planner in the receding-horizon loop and print a summary."""
    from sarpath.loop import fly
    from sarpath.viz import plot_trajectory

    try:
        loaded = load_scene(scene)
        params = planner_params(planner, loaded.preset(planner), parse_assignments(set_))
        result = fly(loaded, planner, params, seed=seed)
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
    console.print(table)


if __name__ == "__main__":
    app()
