"""A flight's folder, as `sarpath run --out DIR` leaves it: the result
(`result.json`), the scene as flown (`scene.yaml`, the command line's
changes in it) and, for a flight that built its map, its record
(`record.npz`). `sarpath export DIR` writes every export from it alone."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from sarpath.flight import FlightResult
from sarpath.recorder import FlightRecord

if TYPE_CHECKING:
    from sarpath.scenario import Scene

RESULT, SCENE, RECORD = "result.json", "scene.yaml", "record.npz"


def load_flight(folder: str | Path) -> tuple[FlightResult, Scene]:
    """The result and scene of the flight in `folder`, with its record when
    the folder holds one; a ValueError of one line when it is no such
    folder."""
    from sarpath.scenario import load_scene

    folder = Path(folder)
    if not (folder / RESULT).is_file():
        raise ValueError(f"{folder} holds no {RESULT}: it is not a folder that `sarpath run --out` wrote")
    if not (folder / SCENE).is_file():
        raise ValueError(f"{folder} holds no {SCENE} (written by sarpath before it kept the scene flown): fly it "
                         "again with `sarpath run ... --out`")
    result = FlightResult.load_json(folder / RESULT)
    if (folder / RECORD).is_file():
        result.record = FlightRecord.load(folder / RECORD)
    return result, load_scene(folder / SCENE)
