#!/usr/bin/env python3
"""Generate the benchmark scene ``scenarios/cluttered.yaml``.

A 30 x 30 x 6 m site with about 100 random boxes (footprint 0.5-3 m, height
1-6 m, standing on the ground, a quarter of them rotated) and start / goal in
opposite corners with at least 1.5 m of clear space around them (plus the
vehicle radius).  The output is deterministic: the same seed gives the same
file byte for byte.

Before writing, the script checks that the scene is solvable for the vehicle
with a conservative voxel flood fill (a voxel counts as free only if its
centre has clearance > radius + half a voxel, so every segment between two
free neighbours is collision-free).

The ``reference_length:`` line (a near-optimal path length, computed by
``sarpath reference cluttered --write``) is emitted the way that command
writes it: for the default scene from ``REFERENCE_LENGTHS``, for any other
from the file being overwritten when it holds the same scene (else left out).

Usage::

    python benchmarks/make_cluttered_scene.py            # writes scenarios/cluttered.yaml
    python benchmarks/make_cluttered_scene.py --seed 3 --out /tmp/c3.yaml

Only numpy is needed (it does not import sarpath).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
DEFAULT_OUT = REPO / "scenarios" / "cluttered.yaml"

SITE = 30.0                    # metres, x and y
Z_MIN, Z_MAX = 0.5, 5.5        # vehicle-centre flight volume in z (site is 6 m high)
RADIUS = 0.5
START = (2.0, 2.0, 1.5)
GOAL = (28.0, 28.0, 1.5)
CLEAR = 1.5                    # free space around start and goal, beyond the vehicle radius
FOOTPRINT = (0.5, 3.0)
HEIGHT = (1.0, 6.0)
ORIENTED_FRACTION = 0.25
#: (seed, number of boxes) -> reference length (m) found by `sarpath reference --write`
REFERENCE_LENGTHS = {(7, 100): 39.60}
REFERENCE_PREFIX = "reference_length:"


def rpy_to_matrix(rpy_deg) -> np.ndarray:
    """R = Rz(yaw) @ Ry(pitch) @ Rx(roll), angles in degrees (same as sarpath.scenario)."""
    r, p, y = np.radians(np.asarray(rpy_deg, dtype=float))
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def box_distance(points: np.ndarray, box: dict) -> np.ndarray:
    """Exact Euclidean distance from points (..., 3) to a (possibly rotated) solid box."""
    rot = rpy_to_matrix(box.get("rpy", (0.0, 0.0, 0.0)))
    local = (points - np.asarray(box["center"])) @ rot      # = R^T (p - c)
    q = np.maximum(np.abs(local) - np.asarray(box["size"]) / 2.0, 0.0)
    return np.sqrt((q * q).sum(axis=-1))


def _r(v: float, nd: int = 2) -> float:
    return float(round(float(v), nd)) + 0.0  # + 0.0 turns -0.0 into 0.0


def generate(seed: int = 7, n_boxes: int = 100) -> list[dict]:
    rng = np.random.default_rng(seed)
    start, goal = np.array(START), np.array(GOAL)
    boxes: list[dict] = []
    attempts = 0
    while len(boxes) < n_boxes:
        attempts += 1
        if attempts > 100 * n_boxes:
            raise RuntimeError("could not place the boxes; lower --n-boxes")
        x, y = rng.uniform(0.0, SITE, size=2)
        sx, sy = rng.uniform(*FOOTPRINT, size=2)
        h = rng.uniform(*HEIGHT)
        oriented = rng.uniform() < ORIENTED_FRACTION
        box = {
            "type": "oriented_box" if oriented else "box",
            "center": [_r(x), _r(y), _r(h / 2.0)],
            "size": [_r(sx), _r(sy), _r(h)],
        }
        if oriented:
            yaw = rng.uniform(0.0, 180.0)
            roll, pitch = rng.uniform(-10.0, 10.0, size=2)
            box["rpy"] = [_r(roll, 1), _r(pitch, 1), _r(yaw, 1)]
        d = box_distance(np.stack([start, goal]), box)
        if d.min() < CLEAR + RADIUS:
            continue
        boxes.append(box)
    return boxes


def solvable(boxes: list[dict], h: float = 0.25) -> bool:
    """Conservative check: is the goal reachable from the start through free voxels?"""
    xs = np.arange(0.0, SITE + 1e-9, h)
    zs = np.arange(Z_MIN, Z_MAX + 1e-9, h)
    grid = np.stack(np.meshgrid(xs, xs, zs, indexing="ij"), axis=-1)
    clearance = np.full(grid.shape[:3], np.inf)
    for b in boxes:
        np.minimum(clearance, box_distance(grid, b), out=clearance)
    free = clearance > RADIUS + h / 2.0

    def idx(p):
        return (int(round(p[0] / h)), int(round(p[1] / h)), int(round((p[2] - Z_MIN) / h)))

    s, g = idx(START), idx(GOAL)
    if not (free[s] and free[g]):
        return False
    reached = np.zeros_like(free)
    reached[s] = True
    frontier = reached.copy()
    while frontier.any():
        grown = np.zeros_like(frontier)
        for axis in range(3):
            n = frontier.shape[axis]
            lo = [slice(None)] * 3
            hi = [slice(None)] * 3
            lo[axis], hi[axis] = slice(0, n - 1), slice(1, n)
            grown[tuple(hi)] |= frontier[tuple(lo)]
            grown[tuple(lo)] |= frontier[tuple(hi)]
        frontier = grown & free & ~reached
        reached |= frontier
        if reached[g]:
            return True
    return False


def _num(v: float) -> str:
    return repr(float(v))


def _vec(v) -> str:
    return "[" + ", ".join(_num(x) for x in v) + "]"


def reference_line(length: float) -> str:
    """The line `sarpath reference --write` puts after ``goal_tolerance:``."""
    return f"{REFERENCE_PREFIX} {round(float(length), 2):.2f}   # m, by `sarpath reference --write`"


def to_yaml(boxes: list[dict], seed: int, reference_length: float | None = None) -> str:
    n_or = sum(b["type"] == "oriented_box" for b in boxes)
    lines = [
        f"# Generated by benchmarks/make_cluttered_scene.py --seed {seed} -- do not edit by hand, re-run the script.",
        "# Boxes stand on the ground (z = 0); the flight volume below is for the vehicle centre.",
        "name: cluttered",
        f'description: "Benchmark: {len(boxes)} random boxes ({n_or} rotated) on a 30 x 30 x 6 m site, '
        f'start and goal in opposite corners (seed {seed})"',
        f"bounds: {{min: {_vec((0.0, 0.0, Z_MIN))}, max: {_vec((SITE, SITE, Z_MAX))}}}",
        f"vehicle: {{radius: {_num(RADIUS)}}}",
        f"start: {_vec(START)}",
        f"goal: {_vec(GOAL)}",
        "goal_tolerance: 0.5",
        *([reference_line(reference_length)] if reference_length is not None else []),
        "grid: {resolution: 0.1}",
        "obstacles:",
    ]
    for b in boxes:
        extra = f", rpy: {_vec(b['rpy'])}" if "rpy" in b else ""
        lines.append(f"  - {{type: {b['type']}, center: {_vec(b['center'])}, size: {_vec(b['size'])}{extra}}}")
    lines += ["planners:", "  prm: {n_samples: 400, k_neighbours: 15}", ""]
    return "\n".join(lines)


def keep_reference_length(text: str, old: Path) -> str:
    """Carry over the ``reference_length:`` line of the file being overwritten
    if ``text`` has none and the old file is the same scene otherwise."""
    if REFERENCE_PREFIX in text or not old.is_file():
        return text
    lines = old.read_text(encoding="utf-8").split("\n")
    ref = [s for s in lines if s.startswith(REFERENCE_PREFIX)]
    if len(ref) != 1 or [s for s in lines if not s.startswith(REFERENCE_PREFIX)] != text.split("\n"):
        return text
    return text.replace("goal_tolerance: 0.5\n", f"goal_tolerance: 0.5\n{ref[0]}\n", 1)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--n-boxes", type=int, default=100)
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--no-check", action="store_true", help="skip the solvability check")
    args = ap.parse_args(argv)

    boxes = generate(args.seed, args.n_boxes)
    if not args.no_check and not solvable(boxes):
        print(f"seed {args.seed}: the scene is not solvable (conservative check); try another seed",
              file=sys.stderr)
        return 1
    text = to_yaml(boxes, args.seed, REFERENCE_LENGTHS.get((args.seed, args.n_boxes)))
    text = keep_reference_length(text, args.out)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    print(f"wrote {args.out} ({len(boxes)} boxes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
