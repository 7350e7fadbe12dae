"""Loading scene files: a built-in scene by name, or a YAML file."""

from __future__ import annotations

import os
from pathlib import Path

from sarpath.scenario.errors import SceneError
from sarpath.scenario.paths import DATA_PREFIX, builtin_dir, data_path
from sarpath.scenario.schema import Scene, parse_scene
from sarpath.scenario.yaml_io import MAX_FILE_BYTES, load_yaml

SCENE_SUFFIXES = (".yaml", ".yml")

#: Files people reach for where a scene is asked, and how a scene is made of each.
NOT_A_SCENE = {
    ".bt": "an OctoMap map, not a scene: make a scene over it with `sarpath scene from-octomap {file} -o SCENE.yaml`",
    ".ot": "an OctoMap map, not a scene: save it as binary .bt and make a scene over it with "
           "`sarpath scene from-octomap MAP.bt -o SCENE.yaml`",
    ".3dmap": "a Moving AI 3D map, not a scene: make a scene of one of its queries with "
              "`sarpath scene from-movingai {file} --query N -o SCENE.yaml`",
    ".3dscen": "a Moving AI query list, not a scene: make a scene of one query with "
               "`sarpath scene from-movingai MAP.3dmap --scen {file} --query N -o SCENE.yaml`",
    **{suffix: "a mesh, not a scene: a scene takes it as an obstacle (`- {{type: mesh, file: {file}}}` under "
               "`obstacles:`, docs/scenes.md)" for suffix in (".stl", ".obj", ".ply", ".off", ".glb", ".gltf")},
}

# --------------------------------------------------------------------------
# loading
# --------------------------------------------------------------------------


def _builtin_files() -> dict[str, Path]:
    d = builtin_dir()
    if not d.is_dir():
        return {}
    files: dict[str, Path] = {}
    for p in sorted(d.iterdir()):
        if p.suffix.lower() in SCENE_SUFFIXES and p.is_file():
            files.setdefault(p.stem, p)
    return files


def builtin_scenes() -> list[tuple[str, str]]:
    """(name, description) of every built-in scene, sorted by name."""
    out = []
    for name, p in _builtin_files().items():
        try:
            data = load_yaml(p.read_text(encoding="utf-8"), p.name)
            desc = data.get("description", "") if isinstance(data, dict) else ""
        except (OSError, SceneError):
            desc = ""
        out.append((name, str(desc or "").strip()))
    return sorted(out)


def load_scene(source: str | Path) -> Scene:
    """Load a scene from a .yaml/.yml file, or a built-in scene by name.

    Raises :class:`SceneError` with a plain-words message on any problem.
    """
    text = os.fspath(source)
    p = data_path(text) if text.startswith(DATA_PREFIX) else Path(text).expanduser()
    builtins = _builtin_files()
    looks_like_path = (
        isinstance(source, Path) or p.suffix.lower() in SCENE_SUFFIXES or "/" in text or os.sep in text
        or p.suffix.lower() in NOT_A_SCENE
    )
    if not looks_like_path:
        if text in builtins:
            p, label = builtins[text], builtins[text].name
        elif p.is_file():
            label = text
        else:
            names = ", ".join(builtins) or "(none found in " + str(builtin_dir()) + ")"
            raise SceneError(
                f"unknown scene {text!r}: it is not a .yaml file and not a built-in scene "
                f"(built-in scenes: {names})"
            )
    else:
        label = text
    if p.suffix.lower() in NOT_A_SCENE:
        raise SceneError("this is " + NOT_A_SCENE[p.suffix.lower()].format(file=text), file=label)
    if not p.exists():
        raise SceneError(f"scene file not found: {Path(os.path.abspath(p))}", file=label)
    if p.is_dir():
        raise SceneError(f"{Path(os.path.abspath(p))} is a folder, not a scene file", file=label)
    if not p.is_file():
        raise SceneError(f"{Path(os.path.abspath(p))} is not a regular file", file=label)
    if p.stat().st_size > MAX_FILE_BYTES:
        raise SceneError(f"the file is {p.stat().st_size:,} bytes, over the limit of {MAX_FILE_BYTES:,}", file=label)
    try:
        raw = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise SceneError(f"could not read the file: {e}", file=label) from None
    data = load_yaml(raw, label)
    scene = parse_scene(data, base_dir=Path(os.path.abspath(p)).parent, label=label)
    scene._source = Path(os.path.abspath(p))
    return scene

