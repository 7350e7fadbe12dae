"""`sarpath scene ...`: make scene files."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from sarpath.cli.common import console, fail
from sarpath.scenario import SceneError

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Make scene files: generated sites, crops of the Moving AI 3D maps, real OctoMaps, "
                       "the generalization suite.")


def _key_values(pairs: list[str], flag: str) -> dict[str, str]:
    out: dict[str, str] = {}
    for a in pairs:
        key, sep, value = a.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"{flag} expects key=value, got {a!r}")
        out[key.strip()] = value.strip()
    return out


@app.command("new")
def scene_new(
    kind: str = typer.Option(..., "--kind", help="forest, rubble, rooms, maze, building or cave"),
    seed: int = typer.Option(0, "--seed", help="random seed; the same seed gives the same file"),
    size: Optional[str] = typer.Option(None, "--size", help="site size XxYxZ in metres, e.g. 40x20x6 "
                                       "(default per kind)"),
    option: list[str] = typer.Option([], "--option", help="an option of the kind, key=value (repeatable), "
                                     "e.g. --option corridor=2 --option cells=8x8"),
    output: Path = typer.Option(..., "-o", "--output", help="scene file to write (.yaml)"),
) -> None:
    """Generate a random, solvable scene and write it as a scene file (with
    its reference length)."""
    from sarpath.scenegen import generate, parse_size

    try:
        dims = parse_size(size) if size is not None else None
        scene = generate(kind, seed, dims, options=_key_values(option, "--option"))  # type: ignore[arg-type]
        path = scene.dump(output)
    except (SceneError, ValueError, OSError) as e:
        fail(e)
    console.print(f"wrote {path} ({scene.name}: {len(scene.obstacles)} obstacles, "
                  f"reference length {scene.reference_length:.2f} m)", highlight=False)
