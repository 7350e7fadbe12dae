"""Random scene generator: forests, rubble fields and rooms.

Typical use::

    from sarpath.scenegen import generate
    scene = generate("forest", seed=3)                 # default size per kind
    scene = generate("rooms", seed=1, size=(24, 36, 4))
    scene.dump("rooms-1.yaml")

or on the command line ``sarpath scene new --kind rubble --seed 7 -o rubble.yaml``.

Every scene is drawn from ``numpy.random.default_rng(seed)``: the same kind,
seed and size give the same scene (and, through :meth:`Scene.dump`, the same
file byte for byte).  The direction of travel is along the longer horizontal
side (``+y`` when the two are equal), like the thesis' scenes: the start lies
near one end, the goal near the other, both in free space.

A drawn scene is kept only if the goal can be reached from the start by the
vehicle (:func:`sarpath.reference.check_solvable`).
When a draw is not solvable the generator keeps drawing from the same random
stream, at most ``max_tries`` times, then raises :class:`SceneError`.

One module per kind (:mod:`~sarpath.scenegen.forest`,
:mod:`~sarpath.scenegen.rubble`, :mod:`~sarpath.scenegen.rooms`), what they
share in :mod:`~sarpath.scenegen.common`, the registry and :func:`generate`
in :mod:`~sarpath.scenegen.kinds`.
"""

from sarpath.scenegen.common import parse_size, voxel_connected
from sarpath.scenegen.kinds import DEFAULT_SIZES, KINDS, generate

__all__ = ["KINDS", "DEFAULT_SIZES", "generate", "parse_size", "voxel_connected"]
