"""The kinds of generated scenes and :func:`generate`, which draws one."""

from __future__ import annotations

from typing import Callable, Literal

import numpy as np

from sarpath.reference import check_solvable
from sarpath.scenario import Scene, SceneError, parse_scene
from sarpath.scenegen import forest, rooms, rubble
from sarpath.scenegen.common import RADIUS, Kind, check_size, rounded, rounded_vec

KindName = Literal["forest", "rubble", "rooms"]

REGISTRY: dict[str, Kind] = {k.name: k for k in (forest.KIND, rubble.KIND, rooms.KIND)}
#: default (x, y, z) extent of the site in metres, per kind
DEFAULT_SIZES: dict[str, tuple[float, float, float]] = {k.name: k.size for k in REGISTRY.values()}
KINDS = tuple(REGISTRY)


def _draw(kind: Kind, rng: np.random.Generator, size, seed: int) -> Scene:
    X, Y, Z = size
    site = kind.draw(rng, size, {})
    data = {
        "name": f"{kind.name}-{seed}",
        "description": f"Generated {kind.name} site ({X:g} x {Y:g} x {Z:g} m, seed {seed}): {kind.what}",
        "bounds": {"min": [0.0, 0.0, 0.5], "max": [rounded(X), rounded(Y), rounded(Z - 0.5)]},
        "vehicle": {"radius": RADIUS},
        "start": rounded_vec(site.start),
        "goal": rounded_vec(site.goal),
        "goal_tolerance": 0.5,
        "grid": {"resolution": 0.1},
        "obstacles": site.obstacles,
        "planners": kind.presets,
    }
    return parse_scene(data, label=f"{kind.name}-{seed}")


def generate(
    kind: KindName,
    seed: int,
    size: tuple[float, float, float] | None = None,
    *,
    max_tries: int = 20,
    checker: Callable[[Scene], None] | None = None,
) -> Scene:
    """A random, solvable scene of ``kind`` (``forest``, ``rubble`` or ``rooms``).

    ``size`` is the site's (x, y, z) extent in metres (default
    :data:`DEFAULT_SIZES`); the flight volume for the vehicle centre is
    x 0..X, y 0..Y, z 0.5..Z-0.5.  ``checker(scene)`` must raise
    :class:`SceneError` for an unsolvable scene (default:
    :func:`sarpath.reference.check_solvable`).  Raises :class:`SceneError` after ``max_tries``
    unsolvable draws, :class:`ValueError` for a bad kind, seed or size.
    """
    if kind not in REGISTRY:
        raise ValueError(f"unknown scene kind {kind!r}; expected one of: {', '.join(KINDS)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    spec = REGISTRY[kind]
    size = check_size(spec.size if size is None else size, kind)
    check = checker or check_solvable
    rng = np.random.default_rng(int(seed))
    last = ""
    for _ in range(max_tries):
        scene = _draw(spec, rng, size, int(seed))
        try:
            check(scene)
        except SceneError as e:
            last = str(e)
            continue
        return scene
    raise SceneError(f"could not generate a solvable {kind} scene from seed {seed} in {max_tries} tries "
                     f"(last problem: {last}); try another seed or a larger size")
