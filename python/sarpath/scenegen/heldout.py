"""The held-out worlds (`sarpath bench --suite heldout`, `make
bench-heldout`): the generalization suite's recipes at seeds it does not
hold, the real maps at their native resolution, and Moving AI queries it
does not hold, as solid crops flown on both maps. They exist to be
reported, never tuned on: no default or preset of the project may be chosen
by looking at them.

* every generated recipe of the suite (kind, size, options) at seeds
  HELD_OUT_SEEDS;
* a maze whose corridors are the vehicle's diameter + 0.4 m (1.4 m),
  narrower than any of the suite's (1.6 m), at those seeds;
* every real OctoMap site of the suite at those seeds, on the map's own
  voxels (the suite flies geb079 at 0.05 m, where its fire door stays
  open; here it is 0.08 m, as the file has it);
* for each Moving AI map of the suite, the first CROPS_PER_MAP queries
  after the suite's last one whose optimal path the obstacles deflect
  (ratio >= 1.1) with a cost of 20 to 50 voxels, the suite's own rule, as
  solid cubes a laser sees, flown on the true map and blind.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import ClassVar

from sarpath.scenario import data_root
from sarpath.scenegen.suite import BOTH_MAPS, SUITE, Entry, Generated, MovingAICrop, OctoMapSite

#: seeds none of the project's suites, tests or studies have flown (the
#: suite holds 0-2; session 15's fresh-worlds study flew 7-9)
HELD_OUT_SEEDS = tuple(range(10, 15))
CROPS_PER_MAP = 2
#: the suite's rule for a Moving AI query worth flying
MIN_RATIO, MIN_COST, MAX_COST = 1.1, 20.0, 50.0


@dataclass(frozen=True)
class SolidCrop(MovingAICrop):
    """A solid Moving AI crop flown on both maps: on the true map too, the
    obstacles are the cubes a laser sees, so both maps plan among the same
    obstacles."""

    solid: bool = True
    maps: ClassVar[tuple[str, ...]] = BOTH_MAPS  # type: ignore[misc]


def _recipe(name: str) -> str:
    return name.rsplit("-s", 1)[0]


def held_out_queries(map_path: str, after: int, n: int) -> list[int]:
    """The first `n` queries of the map's `.3dscen` after query `after`
    that the suite's rule would pick."""
    from sarpath.scenegen.movingai import read_3dscen

    path = data_root() / map_path
    _, rows = read_3dscen(path.with_name(path.name + ".3dscen"))
    picked = [q for q in range(after + 1, len(rows))
              if rows[q, 7] >= MIN_RATIO and MIN_COST <= rows[q, 6] <= MAX_COST]
    return picked[:n]


def held_out_entries(seeds: tuple[int, ...] = HELD_OUT_SEEDS, with_crops: bool = True) -> list[Entry]:
    """The held-out worlds, in a fixed order; ValueError for a seed the
    suite holds. `with_crops` False leaves out the Moving AI crops (their
    queries are read from the data root)."""
    held = {(_recipe(e.name), e.seed) for e in SUITE if isinstance(e, (Generated, OctoMapSite))}
    recipes: dict[str, Generated | OctoMapSite] = {}
    for e in SUITE:
        if isinstance(e, (Generated, OctoMapSite)):
            recipes.setdefault(_recipe(e.name), e)
    clash = sorted(f"{r}-s{s}" for r in recipes for s in seeds if (r, s) in held)
    if clash:
        raise ValueError(f"held-out seeds the suite holds: {', '.join(clash)}")
    recipes["maze-tight"] = Generated("maze-tight", "maze", 0, (20.0, 20.0, 3.0), {"corridor": 1.4})
    out: list[Entry] = []
    for r, e in recipes.items():
        native = replace(e, resolution=None) if isinstance(e, OctoMapSite) else e
        out += [replace(native, name=f"heldout-{r}-s{s}", seed=s) for s in seeds]
    if with_crops:
        last: dict[str, int] = {}
        for e in SUITE:
            if isinstance(e, MovingAICrop):
                last[e.map] = max(last.get(e.map, -1), e.query)
        for map_path, after in last.items():
            stem = map_path.rsplit("/", 1)[-1].removesuffix(".3dmap").lower()
            out += [SolidCrop(f"heldout-movingai-{stem}-q{q}", map_path, q)
                    for q in held_out_queries(map_path, after, CROPS_PER_MAP)]
    return out
