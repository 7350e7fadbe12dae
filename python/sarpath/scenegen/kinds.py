"""The kinds of generated scenes and :func:`generate`, which draws one."""

from __future__ import annotations

from typing import Any, Callable, Literal

import numpy as np

from sarpath.scenario import Scene, SceneError, parse_scene
from sarpath.scenegen import building, cave, forest, maze, rooms, rubble
from sarpath.scenegen.common import Kind, check_size, rounded, site_data, with_reference

KindName = Literal["forest", "rubble", "rooms", "maze", "building", "cave"]

REGISTRY: dict[str, Kind] = {k.name: k for k in (forest.KIND, rubble.KIND, rooms.KIND, maze.KIND, building.KIND,
                                                  cave.KIND)}
#: default (x, y, z) extent of the site in metres, per kind
DEFAULT_SIZES: dict[str, tuple[float, float, float]] = {k.name: k.size for k in REGISTRY.values()}
KINDS = tuple(REGISTRY)


def _draw(kind: Kind, rng: np.random.Generator, size, seed: int, options: dict[str, Any]) -> Scene:
    X, Y, Z = size
    site = kind.draw(rng, size, options)
    made = f"{X:g} x {Y:g} x {Z:g} m, seed {seed}"
    if kind.options:
        made += f", options {kind.show_options(options)}"
    name = f"{kind.name}-{seed}"
    data = site_data(name, f"Generated {kind.name} site ({made}): {kind.what}", [0.0, 0.0, 0.5],
                     [rounded(X), rounded(Y), rounded(Z - 0.5)], site.start, site.goal, site.obstacles,
                     kind.presets)
    return parse_scene(data, label=name)


def generate(
    kind: KindName,
    seed: int,
    size: tuple[float, float, float] | None = None,
    *,
    options: dict[str, Any] | None = None,
    max_tries: int = 20,
    checker: Callable[[Scene], None] | None = None,
) -> Scene:
    """A random, solvable scene of ``kind`` (one of :data:`KINDS`), its
    ``reference_length`` computed.

    ``size`` is the site's (x, y, z) extent in metres (default
    :data:`DEFAULT_SIZES`); the flight volume for the vehicle centre is
    x 0..X, y 0..Y, z 0.5..Z-0.5.  ``options`` are the kind's options
    (``{"corridor": 2.0}`` or the text ``--option`` gives, ``{"corridor":
    "2"}``).  ``checker(scene)`` may add a check that raises
    :class:`SceneError` for a scene to draw again; without it a scene is
    kept when the reference path's search reaches the goal (on the grid of
    :func:`sarpath.reference.check_solvable`).
    Raises :class:`SceneError` after ``max_tries`` unsolvable draws,
    :class:`ValueError` for a bad kind, seed, size or option.
    """
    if kind not in REGISTRY:
        raise ValueError(f"unknown scene kind {kind!r}; expected one of: {', '.join(KINDS)}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    spec = REGISTRY[kind]
    size = check_size(spec.size if size is None else size, kind)
    values = spec.read_options(options, size)
    rng = np.random.default_rng(int(seed))
    last = ""
    for _ in range(max_tries):
        scene = _draw(spec, rng, size, int(seed), values)
        try:
            if checker is not None:
                checker(scene)
            # the reference path's search fails on an unsolvable scene, as
            # check_solvable does on the same grid, and is needed anyway
            return with_reference(scene)
        except SceneError as e:
            last = str(e)
    raise SceneError(f"could not generate a solvable {kind} scene from seed {seed} in {max_tries} tries "
                     f"(last problem: {last}); try another seed or a larger size")
