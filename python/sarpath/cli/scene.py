"""`sarpath scene ...`: make scene files."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from sarpath.cli.common import console, fail
from sarpath.scenario import SceneError

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Make scene files (random forests, rubble fields and rooms).")


@app.command("new")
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
        fail(e)
    console.print(f"wrote {path} ({scene.name}: {len(scene.obstacles)} obstacles)", highlight=False)


