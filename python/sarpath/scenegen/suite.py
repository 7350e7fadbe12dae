"""The generalization suite: a fixed list of scenes, every one made from a
recipe (a generated kind, size, options and seed; a Moving AI query; an
OctoMap and a seed), never edited by hand.

:func:`materialise` writes the scene files into a folder, each with its
reference length. ``suite.json`` beside them records each file's recipe
and content hash, so that a second run makes only what is missing, was
changed or comes from another recipe; a scene made again is written only
when its content differs.

The real maps are read from the data root (:func:`sarpath.scenario.data_root`).
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, ClassVar, Iterable

from sarpath.scenario import Scene, data_root

MANIFEST = "suite.json"
#: the maps a scene is flown on: the true map and the map built in flight
BOTH_MAPS = ("ground_truth", "sensor")


@dataclass(frozen=True)
class Generated:
    """A scene of a generated kind (:func:`sarpath.scenegen.generate`)."""

    name: str
    kind: str
    seed: int
    size: tuple[float, float, float]
    options: dict[str, Any] = field(default_factory=dict)
    maps: ClassVar[tuple[str, ...]] = BOTH_MAPS

    def make(self) -> Scene:
        from sarpath.scenegen.kinds import generate

        return generate(self.kind, self.seed, self.size, options=self.options)  # type: ignore[arg-type]


@dataclass(frozen=True)
class MovingAICrop:
    """A crop of a Moving AI 3D map around one query (:func:`sarpath.scenegen.movingai.crop_scene`):
    flown on the true map, where it reproduces the benchmark's cost, or,
    ``solid``, blind, where the laser must see its walls."""

    name: str
    #: the map, relative to the data root
    map: str
    query: int
    solid: bool = False

    @property
    def maps(self) -> tuple[str, ...]:
        return ("sensor",) if self.solid else ("ground_truth",)

    def make(self) -> Scene:
        from sarpath.scenegen.movingai import crop_scene

        return crop_scene(data_root() / self.map, query=self.query, solid=self.solid).scene


@dataclass(frozen=True)
class OctoMapSite:
    """A real OctoMap with start and goal picked from a seed (:func:`sarpath.scenegen.octomap_site.octomap_site`)."""

    name: str
    #: the map, relative to the data root
    map: str
    seed: int
    bounds: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None
    radius: float = 0.3
    resolution: float | None = None
    maps: ClassVar[tuple[str, ...]] = BOTH_MAPS

    def make(self) -> Scene:
        from sarpath.scenegen.octomap_site import octomap_site

        return octomap_site(data_root() / self.map, self.bounds, self.seed, self.radius, self.resolution)


Entry = Generated | MovingAICrop | OctoMapSite


def _seeds(name: str, kind: str, size, seeds: Iterable[int], **options) -> list[Generated]:
    return [Generated(f"{name}-s{seed}", kind, seed, size, options) for seed in seeds]


def _crops(*queries: tuple[str, str, int]) -> list[MovingAICrop]:
    """Each query's crop for the true map, and its solid twin for blind flights."""
    return [MovingAICrop(name + suffix, path, query, solid) for name, path, query in queries
            for suffix, solid in (("", False), ("-solid", True))]


#: The suite, in a fixed order. Moving AI queries: the first ones of each
#: file whose optimal path the obstacles deflect (cost ratio >= 1.1) with a
#: cost of 20 to 50 voxels (crops of 20-45 voxels a side), and one more;
#: each flown on the true map as the benchmark's voxels and blind as solid cubes.
SUITE: tuple[Entry, ...] = (
    *_seeds("maze-narrow", "maze", (20.0, 20.0, 3.0), (0, 1, 2), corridor=1.6),
    *_seeds("maze-wide", "maze", (20.0, 20.0, 3.0), (0, 1), corridor=2.4),
    *_seeds("maze-wide-large", "maze", (30.0, 30.0, 3.0), (0,), corridor=2.4),
    *_seeds("maze-levels-narrow", "maze", (20.0, 20.0, 8.0), (0, 1), levels=2, corridor=1.6),
    *_seeds("maze-levels-wide", "maze", (20.0, 20.0, 8.0), (0, 1), levels=2, corridor=2.4),
    *_seeds("maze-levels-tall", "maze", (30.0, 30.0, 12.0), (0,), levels=3, corridor=2.4),
    *_seeds("building", "building", (20.0, 30.0, 7.0), (0, 1, 2)),
    *_seeds("building-small", "building", (12.0, 14.0, 5.0), (0,)),
    *_seeds("building-tall", "building", (30.0, 40.0, 11.0), (0, 1), storeys=3, collapsed=2),
    *_seeds("cave", "cave", (24.0, 40.0, 8.0), (0, 1, 2)),
    *_seeds("cave-small", "cave", (16.0, 24.0, 5.0), (0,), radius=1.6, voxel=0.3),
    *_seeds("cave-large", "cave", (40.0, 40.0, 12.0), (0,), radius=2.5, branches=4),
    *_seeds("forest", "forest", (20.0, 40.0, 6.0), (0, 1)),
    *_seeds("forest-large", "forest", (40.0, 40.0, 8.0), (0,)),
    *_seeds("rubble", "rubble", (20.0, 30.0, 5.0), (0, 1)),
    *_seeds("rubble-large", "rubble", (40.0, 40.0, 6.0), (0,)),
    *_seeds("rooms", "rooms", (18.0, 30.0, 4.0), (0, 1)),
    *_seeds("rooms-large", "rooms", (36.0, 36.0, 4.0), (0,)),
    *_crops(("movingai-simple-q2", "movingai-3d/Simple.3dmap", 2),
            ("movingai-simple-q11", "movingai-3d/Simple.3dmap", 11),
            ("movingai-complex-q9", "movingai-3d/Complex.3dmap", 9),
            ("movingai-complex-q12", "movingai-3d/Complex.3dmap", 12),
            ("movingai-complex-q544", "movingai-3d/Complex.3dmap", 544),
            ("movingai-da1-q48", "movingai-3d/DA1.3dmap", 48),
            ("movingai-a1-q82", "movingai-3d/A1.3dmap", 82),
            ("movingai-bc1-q57", "movingai-3d/BC1.3dmap", 57)),
    # the corridor of building 079 and the rooms beside it, above the floor, on the
    # built-in fr079's 0.05 m grid (on the map's 0.08 m voxels the fire door closes)
    OctoMapSite("octomap-geb079-s0", "octomap/geb079.bt", 0, ((-6.4, -6.8, 0.4), (27.6, 6.8, 2.0)),
                resolution=0.05),
    # the finer map of the same building, its whole known free space
    OctoMapSite("octomap-fr079-s0", "freiburg-octomap/fr_079.bt", 0),
    # outdoors: 40 x 40 m of New College's quad, from the ground up 9.5 m
    OctoMapSite("octomap-new-college-s0", "freiburg-octomap/new_college.bt", 0,
                ((20.0, 170.0, 12.5), (60.0, 210.0, 22.0)), radius=0.5),
)


def entries(names: Iterable[str] | None = None, among: Iterable[Entry] | None = None) -> list[Entry]:
    """The suite's entries (or those `among`), or those named (ValueError
    for an unknown name)."""
    pool = list(SUITE if among is None else among)
    if names is None:
        return pool
    by_name = {e.name: e for e in pool}
    unknown = [n for n in names if n not in by_name]
    if unknown:
        raise ValueError(f"no scene {unknown[0]!r} in the suite (its scenes: {', '.join(by_name)})")
    return [by_name[n] for n in names]


def recipe(entry: Entry) -> dict[str, Any]:
    """What makes the entry, as plain data (the manifest's key to the file)."""
    return {"type": type(entry).__name__, **json.loads(json.dumps(asdict(entry)))}


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


@dataclass(frozen=True)
class Made:
    """One entry after :func:`materialise`: ``kept`` (the file is the
    recipe's, not made again), ``written`` or ``unchanged`` (made, and
    equal to the file there), or ``failed`` with the reason."""

    name: str
    path: Path
    status: str
    seconds: float
    reason: str = ""


def materialise(folder: str | Path, names: Iterable[str] | None = None, force: bool = False,
                progress: Callable[[Made], None] | None = None, among: Iterable[Entry] | None = None) -> list[Made]:
    """Write the suite's scene files (or those ``names``; of the entries
    ``among``, default the suite's) into ``folder`` as ``NAME.yaml``, the
    scene named NAME; see the module docs. ``force`` makes every scene again
    (files are still written only when their content differs). A scene that
    cannot be made (a map missing from the data root) is ``failed`` and the
    others are made."""
    from sarpath.scenario import SceneError

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    manifest_path = folder / MANIFEST
    try:
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        manifest = {}
    out = []
    for entry in entries(names, among):
        t0 = time.perf_counter()
        path = folder / f"{entry.name}.yaml"
        want = recipe(entry)
        known = manifest.get(entry.name, {})
        if (not force and known.get("recipe") == want and path.is_file()
                and known.get("sha256") == _sha256(path.read_bytes())):
            made = Made(entry.name, path, "kept", time.perf_counter() - t0)
        else:
            try:
                scene = entry.make().replace(name=entry.name)
            except (SceneError, ValueError, OSError) as e:
                made = Made(entry.name, path, "failed", time.perf_counter() - t0, str(e))
            else:
                # dumped beside the file, so that relative paths in it are the file's
                draft = scene.dump(folder / f".{entry.name}.yaml.new")
                data = draft.read_bytes()
                same = path.is_file() and path.read_bytes() == data
                if same:
                    draft.unlink()
                else:
                    os.replace(draft, path)
                manifest[entry.name] = {"recipe": want, "sha256": _sha256(data)}
                manifest_path.write_text(json.dumps(manifest, indent=1, sort_keys=True) + "\n", encoding="utf-8")
                made = Made(entry.name, path, "unchanged" if same else "written", time.perf_counter() - t0)
        out.append(made)
        if progress is not None:
            progress(made)
    return out
