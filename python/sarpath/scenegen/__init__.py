"""Scenes made, never edited by hand: random sites of six kinds, crops of
the Moving AI 3D benchmark, real OctoMaps with start and goal picked, and
the generalization suite made of them.

Typical use::

    from sarpath.scenegen import generate
    scene = generate("forest", seed=3)                 # default size per kind
    scene = generate("rooms", seed=1, size=(24, 36, 4))
    scene = generate("maze", 2, (20, 20, 8), options={"levels": 2, "corridor": 1.6})
    scene.dump("maze-2.yaml")

or on the command line ``sarpath scene new --kind rubble --seed 7 -o rubble.yaml``.

Every scene is drawn from ``numpy.random.default_rng(seed)``: the same kind,
options, seed and size give the same scene (and, through :meth:`Scene.dump`,
the same file byte for byte).  The direction of travel is along the longer
horizontal side (``+y`` when the two are equal), like the thesis' scenes:
the start lies near one end, the goal near the other, both in free space.

A drawn scene is kept only if the goal can be reached from the start by the
vehicle (the reference path's search, on the grid of
:func:`sarpath.reference.check_solvable`), and carries its reference length.
When a draw is not solvable the generator keeps drawing from the same random
stream, at most ``max_tries`` times, then raises :class:`SceneError`.

One module per kind (:mod:`~sarpath.scenegen.forest`,
:mod:`~sarpath.scenegen.rubble`, :mod:`~sarpath.scenegen.rooms`,
:mod:`~sarpath.scenegen.maze`, :mod:`~sarpath.scenegen.building`,
:mod:`~sarpath.scenegen.cave`), what they share in
:mod:`~sarpath.scenegen.common`, the registry and :func:`generate` in
:mod:`~sarpath.scenegen.kinds`; :mod:`~sarpath.scenegen.movingai`,
:mod:`~sarpath.scenegen.octomap_site` and :mod:`~sarpath.scenegen.suite`
for the rest.
"""

from sarpath.scenegen.common import parse_size, voxel_connected
from sarpath.scenegen.kinds import DEFAULT_SIZES, KINDS, generate

__all__ = ["KINDS", "DEFAULT_SIZES", "generate", "parse_size", "voxel_connected"]
