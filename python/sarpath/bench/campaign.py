"""What a benchmark runs: scenes x planner configurations x seeds, expanded
into run specifications, each identified by a key that changes whenever
anything that could change its result changes (scene content, parameters,
seed, map mode), so stored runs are skipped safely on resume."""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, get_args

from sarpath.planners import ParameterError, planner_params
from sarpath.scenario import LOOP_PROFILES, MAP_MODES, Grid, LoopOptions, Scene, load_scene
from sarpath.scenario.schema import OctoMapSettings
from sarpath.scenario.sensors import PRESETS as SENSOR_PRESETS

#: how a map built in flight may see unobserved space (`mapping.unknown`)
UNKNOWN_POLICIES: tuple[str, ...] = get_args(OctoMapSettings.model_fields["unknown"].annotation)
#: how the vehicle moves to P(2) (`loop.motion`)
MOTIONS: tuple[str, ...] = get_args(LoopOptions.model_fields["motion"].annotation)
#: how far a frontier is from the goal (`loop.frontier`)
FRONTIERS: tuple[str, ...] = get_args(LoopOptions.model_fields["frontier"].annotation)
#: when an obstacle blocks a voxel (`grid.clearance`)
CLEARANCES: tuple[str, ...] = get_args(Grid.model_fields["clearance"].annotation)


def apply_changes(scene: Scene, changes: dict[str, Any]) -> dict[str, Any]:
    """`changes` as arguments of `Scene.replace`: mapping and grid fields
    merged into the scene's, other fields replaced."""
    out = dict(changes)
    for section in ("mapping", "grid"):
        if section in changes:
            out[section] = {**getattr(scene, section).model_dump(), **changes[section]}
    return out


@dataclass(frozen=True)
class RunSpec:
    #: how a worker finds the scene: a built-in name or an absolute file path
    scene_ref: str
    scene: str
    scene_hash: str
    planner: str
    #: the planner and its overrides, e.g. `gprm[grid_cells=6x8]`
    config: str
    #: the `--set` values of this configuration, as given
    overrides: dict[str, str] = field(hash=False)
    #: the resolved parameters (defaults + scene preset + overrides)
    params: dict[str, Any] = field(hash=False)
    #: those of them that differ from the planner's defaults: the run's identity, so
    #: a parameter added later (at a default that keeps the old behaviour) keeps stored runs valid
    identity: dict[str, Any] = field(hash=False, default_factory=dict)
    seed: int = 0
    map_mode: str = "sensor"
    #: the loop options flown (the scene's, or the `--profile` given)
    loop: dict[str, Any] = field(hash=False, default_factory=dict)
    #: scene fields changed for this run (merged into mapping fields): the
    #: unknown-space policy (`--unknown`), the laser (`--sensor`)
    changes: dict[str, Any] = field(hash=False, default_factory=dict)
    #: the loop's caps for this run (`LoopLimits` fields), when not its defaults
    limits: dict[str, Any] = field(hash=False, default_factory=dict)
    #: a folder to write the flight's Rerun recording into (`--rerun-dir`); not the run's identity
    rerun_dir: str | None = field(hash=False, compare=False, default=None)

    @property
    def replay_name(self) -> str:
        """The recording's file name: what the run is, readable, and its key."""
        label = re.sub(r"[^A-Za-z0-9_.=+-]+", "_", f"{self.scene}-{self.config}-{self.map_mode}-seed{self.seed}")
        return f"{label}-{self.key[:8]}.rrd"

    @property
    def key(self) -> str:
        ident = {"scene": self.scene_hash, "planner": self.planner, "params": self.identity,
                 "seed": self.seed, "map": self.map_mode}
        # the default loop adds nothing, so runs stored before the options existed stay valid
        changed = {k: v for k, v in self.loop.items() if LOOP_PROFILES["default"].get(k, "default") != v}
        if changed:
            ident["loop"] = changed
        if self.changes:
            ident["changes"] = self.changes
        if self.limits:
            ident["limits"] = self.limits
        return hashlib.sha256(json.dumps(ident, sort_keys=True, default=str).encode()).hexdigest()[:24]


def scene_hash(scene: Scene) -> str:
    """Content hash of a scene: everything its file says, mesh files included."""
    h = hashlib.sha256(scene.model_dump_json(exclude=scene.unwritten_defaults()).encode())
    for ob in scene.obstacles:
        path = getattr(ob, "path", None)
        if path is not None:
            h.update(Path(path).read_bytes())
    return h.hexdigest()[:16]


def scene_reference(text: str) -> str:
    """A built-in name stays a name (every worker has it); a file becomes an absolute path."""
    p = Path(text).expanduser()
    if p.suffix.lower() in (".yaml", ".yml") or os.sep in text:
        return os.path.abspath(p)
    return text


#: seeds per campaign at most (a campaign is stored run by run)
MAX_SEEDS = 100_000


def parse_seeds(text: str | int) -> list[int]:
    """`30` -> seeds 0..29; `5-9` -> 5..9; `1,4,7` -> those."""
    s = str(text).strip()

    def number(x: str) -> int:
        try:
            return int(x)
        except ValueError:
            raise ParameterError(f"--seeds expects a count (30), a range (5-9) or a list (1,4,7), "
                                 f"got {s!r}") from None

    if "," in s:
        items = [x.strip() for x in s.split(",")]
        if not all(items):
            raise ParameterError(f"--seeds {s!r} has an empty item")
        seeds = [number(x) for x in items]
    elif "-" in s.lstrip("-"):
        lo, hi = (number(x) for x in s.split("-", 1))
        if hi < lo:
            raise ParameterError(f"--seeds range {s!r} is empty (end before start)")
        _count_fits(hi - lo + 1, s)
        seeds = list(range(lo, hi + 1))
    else:
        n = number(s)
        if n < 1:
            raise ParameterError(f"--seeds must be at least 1, got {n}")
        _count_fits(n, s)
        seeds = list(range(n))
    if any(x < 0 or x >= 2**64 for x in seeds):
        raise ParameterError(f"--seeds must be in [0, 2^64), got {s!r}")
    _count_fits(len(seeds), s)
    return sorted(set(seeds))


def _count_fits(n: int, text: str) -> None:
    if n > MAX_SEEDS:
        raise ParameterError(f"--seeds {text} asks for {n:,} seeds, over the limit of {MAX_SEEDS:,}")


@dataclass(frozen=True)
class Assignment:
    #: the planner it is scoped to (`gprm.k_neighbours=...`), or None for every planner that has the key
    planner: str | None
    key: str
    #: one value, or several for a parameter grid
    values: tuple[str, ...]


def parse_grid(items: list[str]) -> list[Assignment]:
    """`--set` items: `key=value`, `planner.key=value`, `key=v1,v2` (a grid)."""
    out = []
    for item in items:
        lhs, sep, rhs = item.partition("=")
        if not sep or not lhs.strip():
            raise ParameterError(f"--set expects key=value or planner.key=v1,v2, got {item!r}")
        scope, dot, key = lhs.strip().rpartition(".")
        values = tuple(v.strip() for v in rhs.split(","))
        if not all(values):
            raise ParameterError(f"--set {item!r}: empty value in the list")
        out.append(Assignment(scope if dot else None, key, values))
    return out


def _configs(planner: str, grid: list[Assignment]) -> list[dict[str, str]]:
    fields = type(planner_params(planner)).model_fields
    mine = [a for a in grid if a.planner == planner or (a.planner is None and a.key in fields)]
    for a in mine:
        if a.key not in fields:
            raise ParameterError(f"--set {a.planner}.{a.key}: {planner} has no parameter {a.key!r} "
                                 f"(known: {', '.join(fields)})")
    keys = [a.key for a in mine]
    return [dict(zip(keys, combo)) for combo in itertools.product(*(a.values for a in mine))]


def config_label(planner: str, overrides: dict[str, str]) -> str:
    if not overrides:
        return planner
    return f"{planner}[{','.join(f'{k}={v}' for k, v in overrides.items())}]"


def parse_config_label(label: str) -> tuple[str, dict[str, str]]:
    """`planner` or `planner[key=value,...]` (as `config_label` writes it)
    to the planner and its overrides."""
    planner, bracket, rest = label.partition("[")
    if not bracket:
        return label, {}
    if not rest.endswith("]"):
        raise ParameterError(f"planner {label!r}: expected planner[key=value,...]")
    overrides = {}
    for item in filter(None, (x.strip() for x in rest[:-1].split(","))):
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise ParameterError(f"planner {label!r}: expected key=value, got {item!r}")
        overrides[key.strip()] = value.strip()
    return planner.strip(), overrides


def expand(scenes: list[str], planners: list[str], grid: list[Assignment], seeds: list[int],
           map_mode: str | list[str] | None = None, profile: str | None = None,
           unknown: list[str] | None = None, sensor: str | None = None,
           clearance: list[str] | None = None, motion: list[str] | None = None,
           frontier: list[str] | None = None) -> list[RunSpec]:
    """Every run of the campaign, in a stable order (scene, configuration,
    map mode, seed). All scenes and parameters are validated here, before
    anything flies. `map_mode` is one mode or several; `profile` replaces
    every scene's loop options by a profile's; `unknown` flies the map built
    in flight once per policy for unobserved space (ground-truth runs are
    not repeated); `sensor` replaces every scene's laser by one of
    `scenario.sensors.PRESETS` (`hokuyo`, the thesis' rigid level one;
    `spinning-hokuyo`; `narrow-hokuyo`; `lidar3d`); `clearance`
    flies every map once per grid rule (`centre`, `exact`); `motion` flies
    every run once per motion (`linear`, `stop`, `smooth`) instead of the scene's, and
    `frontier` once per frontier rule (`straight`, `round`)."""
    if sensor is not None and sensor not in SENSOR_PRESETS:
        raise ParameterError(f"--sensor must be one of {', '.join(SENSOR_PRESETS)}, got {sensor!r}")
    if profile is not None and profile not in LOOP_PROFILES:
        raise ParameterError(f"--profile must be one of {', '.join(LOOP_PROFILES)}, got {profile!r}")
    modes = [map_mode] if isinstance(map_mode, str) or map_mode is None else list(map_mode)
    for option, values, allowed in (("--map", [m for m in modes if m is not None], MAP_MODES),
                                    ("--unknown", unknown, UNKNOWN_POLICIES), ("--clearance", clearance, CLEARANCES),
                                    ("--motion", motion, MOTIONS), ("--frontier", frontier, FRONTIERS)):
        for v in values or ():
            if v not in allowed:
                raise ParameterError(f"{option} must be one of {', '.join(allowed)}, got {v!r}")
    if not scenes or not planners:
        raise ParameterError("a benchmark needs at least one scene and one planner")
    # a planner may come with its own overrides: planner[key=value,...]
    named = {label: parse_config_label(label) for label in planners}
    names = [name for name, _ in named.values()]
    unknown_scope = {a.planner for a in grid if a.planner is not None} - set(names)
    if unknown_scope:
        raise ParameterError(f"--set names planner(s) not in --planners: {', '.join(sorted(unknown_scope))}")
    configs = {label: [{**fixed, **c} for c in _configs(name, grid)] for label, (name, fixed) in named.items()}
    unused = [a for a in grid if a.planner is None and not any(a.key in type(planner_params(p)).model_fields
                                                                   for p in names)]
    if unused:
        raise ParameterError(f"--set {unused[0].key}: none of the planners {', '.join(names)} has this parameter")
    specs = []
    for ref in scenes:
        scene = load_scene(ref)
        scene.octomap_path()  # a map file a worker cannot read would fail every run of the scene
        digest = scene_hash(scene)
        loop = (scene.replace(loop=profile) if profile is not None else scene).loop.model_dump()
        loops = [{**loop, "motion": m, "frontier": f} for m in motion or [loop["motion"]]
                 for f in frontier or [loop["frontier"]]]
        flights = []
        for m in modes:
            mode = m or scene.map.mode
            for u in (unknown if unknown and mode == "sensor" else [None]):
                for c in clearance or (None,):
                    changes: dict[str, Any] = {"mapping": {"unknown": u}} if u else {}
                    if sensor is not None and mode == "sensor":
                        changes["sensor"] = SENSOR_PRESETS[sensor]
                    if c is not None:
                        changes["grid"] = {"clearance": c}
                    flights.append((mode, changes))
        for mode, changes in flights:
            scene.replace(**apply_changes(scene, changes))  # a bad combination fails here, before any flight
        for label, (planner, _) in named.items():
            for overrides in configs[label]:
                params = planner_params(planner, scene.preset(planner), overrides)
                params.check_fits(scene)
                dumped = json.loads(params.model_dump_json())
                identity = json.loads(params.model_dump_json(exclude_defaults=True))
                for mode, changes in flights:
                    if params.obstacles == "clusters" and mode != "sensor":
                        raise ParameterError(f"{config_label(planner, overrides)}: obstacles=clusters needs --map "
                                             f"sensor")
                    for flown, seed in itertools.product(loops, seeds):
                        specs.append(RunSpec(scene_reference(ref), scene.name, digest, planner,
                                             config_label(planner, overrides), overrides, dumped, identity, seed, mode,
                                             flown, changes))
    return specs
