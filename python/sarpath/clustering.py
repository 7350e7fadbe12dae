"""Clustering of occupied voxel centres into obstacle faces (thesis ch. 5).

``cluster(points, method="thesis", **params)`` groups the centres of the
occupied voxels ``^W O`` into clusters, one per visible face of each obstacle,
and gives per cluster its centroid and extreme points (the corners of its
axis-aligned and of its oriented bounding box):

* ``"thesis"``: the thesis' algorithms 2-3 (Rust, ``_core.cluster_thesis``)
  on the points in scan-line order of their voxel keys (z, then y, then x);
  ``order="given"`` keeps the caller's order.
* ``"components"``: connected components (26-connectivity) of the voxel set,
  each split into planar faces by region growing on per-voxel normals.

``cluster_boxes(clusters)`` turns the oriented boxes into the arrays of
``_core.Obstacles``; ``cluster_rectangles`` cuts each cluster into boxes
that cover only its voxels. ``score_faces`` compares clusters with a scene's
ground-truth ``faces``; :func:`sarpath.mapping.survey_map` builds the map
those are computed on by flying the scene's ``survey`` path with the
simulated laser. See ``docs/clustering.md``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from sarpath import _core

METHODS = ("thesis", "components")


class ClusterParamError(ValueError):
    """A clustering parameter that cannot be used; the message names the
    field and the value."""


class ThesisClusterParams(BaseModel):
    """Parameters of the thesis method (algorithms 2-3)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    dist_thresh: float = Field(0.15, gt=0, allow_inf_nan=False,
                               description="m; consecutive points of one cluster are closer than this")
    angle_thresh: float = Field(45.0, gt=0, lt=90, description="degrees; eq. 5.2")
    min_points: int = Field(10, ge=1, description="smaller clusters are dropped")
    #: the order the points are walked in: scan-line order of their voxel
    #: keys, OctoMap's leaf order (`begin_leafs`, depth first: Morton order
    #: of the keys), or as given
    order: Literal["scanline", "leaf", "given"] = "scanline"
    voxel_size: float | None = Field(None, gt=0, allow_inf_nan=False,
                                     description="m; lattice of the scan-line keys (default dist_thresh / 1.5)")


class ComponentsClusterParams(BaseModel):
    """Parameters of the components method."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    voxel_size: float = Field(0.1, gt=0, allow_inf_nan=False, description="m; voxel lattice")
    angle_thresh: float = Field(25.0, gt=0, lt=90, description="degrees; normal vs the face's seed normal")
    min_points: int = Field(10, ge=1, description="smaller clusters are dropped")
    normal_radius: int = Field(2, ge=1, le=5, description="voxels; neighbourhood of the normals")


ClusterParams = ThesisClusterParams | ComponentsClusterParams
_MODELS = {"thesis": ThesisClusterParams, "components": ComponentsClusterParams}


def cluster_params(method: str = "thesis", **params: Any) -> ClusterParams:
    """Validated parameters of ``method``; errors name the field and value."""
    if method not in _MODELS:
        raise ClusterParamError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    try:
        return _MODELS[method](**params)
    except ValidationError as e:
        problems = []
        for er in e.errors():
            field = ".".join(str(x) for x in er["loc"]) or "value"
            problems.append(f"{field}: {er['msg']}, got {er.get('input')!r}")
        raise ClusterParamError(f"invalid {method} clustering parameters: " + "; ".join(problems)) from None


@dataclass(frozen=True)
class Clusters:
    """Clusters of N points: ``labels`` (N,) int, -1 = dropped; per cluster
    (M of them) ``sizes`` (M,), ``centroids`` (M,3), ``aabb_corners``
    (M,8,3), and the oriented box ``obb_centers`` (M,3), ``obb_axes`` (M,3,3)
    (rows = unit axes, largest spread first, right-handed; the last is the
    face normal), ``obb_half_extents`` (M,3), ``obb_corners`` (M,8,3).
    Boxes span the voxel *centres*; add half a voxel to cover the voxels."""

    method: str
    labels: np.ndarray
    sizes: np.ndarray
    centroids: np.ndarray
    aabb_corners: np.ndarray
    obb_centers: np.ndarray
    obb_axes: np.ndarray
    obb_half_extents: np.ndarray
    obb_corners: np.ndarray
    time_s: float

    @property
    def n_clusters(self) -> int:
        return int(len(self.sizes))

    def members(self, k: int) -> np.ndarray:
        return np.flatnonzero(self.labels == k)


def _points(points: Any) -> np.ndarray:
    p = np.ascontiguousarray(np.asarray(points, dtype=np.float64))
    if p.size == 0:
        return p.reshape(0, 3)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (N, 3), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("points must be finite")
    return p


def cluster(points: Any, method: str = "thesis", **params: Any) -> Clusters:
    """Cluster voxel centres (N,3) into faces; see the module doc."""
    p = _points(points)
    prm = cluster_params(method, **params)
    t0 = time.perf_counter()
    if isinstance(prm, ThesisClusterParams):
        vs = prm.voxel_size if prm.voxel_size is not None else prm.dist_thresh / 1.5
        if prm.order == "scanline":
            order = _core.scanline_order(p, vs)
        elif prm.order == "leaf":
            order = leaf_order(p, vs)
        else:
            order = np.arange(len(p))
        d = _core.cluster_thesis(np.ascontiguousarray(p[order]), prm.dist_thresh, prm.angle_thresh, prm.min_points)
        labels = np.empty(len(p), dtype=np.int64)
        labels[order] = d["labels"]
    else:
        d = _core.cluster_components(p, prm.voxel_size, prm.angle_thresh, prm.min_points, prm.normal_radius)
        labels = np.asarray(d["labels"], dtype=np.int64)
    dt = time.perf_counter() - t0
    return Clusters(method=method, labels=labels, sizes=d["sizes"], centroids=d["centroids"],
                    aabb_corners=d["aabb_corners"], obb_centers=d["obb_centers"], obb_axes=d["obb_axes"],
                    obb_half_extents=d["obb_half_extents"], obb_corners=d["obb_corners"], time_s=dt)


def leaf_order(points: np.ndarray, voxel_size: float) -> np.ndarray:
    """The order OctoMap's leaf iterator visits these voxels in: depth
    first from the root, children 0-7 in turn, i.e. ascending Morton order
    of the 16-bit keys with, at each level, the z bit above the y bit above
    the x bit (checked against `OcTree.begin_leafs` in the tests)."""
    keys = np.floor(np.asarray(points) / voxel_size).astype(np.int64) + _KEY_OFFSET
    code = np.zeros(len(keys), dtype=np.int64)
    for bit in range(15, -1, -1):
        for axis in (2, 1, 0):
            code = (code << 1) | ((keys[:, axis] >> bit) & 1)
    return np.argsort(code, kind="stable")


#: OctoMap's key of coordinate 0 (`tree_max_val` of a 16-level tree)
_KEY_OFFSET = 32768


def cluster_boxes(clusters: Clusters, pad: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """World-frame oriented boxes of the clusters as ``_core.Obstacles``
    takes them: ``(centers (M,3), half_extents (M,3), rotations (M,3,3))``,
    rotation columns = the box axes (local -> world). ``pad`` (m) is added to
    every half extent (e.g. half a voxel, so the boxes cover the voxels and
    face clusters get a thickness)::

        c, h, r = cluster_boxes(cl, pad=0.05)
        obs = _core.Obstacles(c, h, r, [], [], [])
        grid = _core.VoxelGrid.from_obstacles(obs, lo, hi, resolution, radius)
    """
    if pad < 0 or not np.isfinite(pad):
        raise ValueError(f"pad must be a finite number >= 0, got {pad!r}")
    centers = np.ascontiguousarray(clusters.obb_centers, dtype=np.float64).reshape(-1, 3)
    half = np.ascontiguousarray(clusters.obb_half_extents + pad, dtype=np.float64).reshape(-1, 3)
    rot = np.ascontiguousarray(np.transpose(clusters.obb_axes, (0, 2, 1)), dtype=np.float64).reshape(-1, 3, 3)
    return centers, half, rot


def cluster_rectangles(points: Any, clusters: Clusters, cell: float, bridge: int = 0,
                       slack: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each cluster cut into rectangles of its face frame (its oriented
    box's axes), as :func:`cluster_boxes` returns boxes: the points are
    binned on the face plane into cells of side ``cell`` (a voxel); runs of
    occupied cells along the face's first axis (bridging gaps of at most
    ``bridge`` cells) extend the previous row's rectangle when their ends are
    within ``slack`` cells of it. The boxes cover their cells and, across
    the face, its points plus half a cell: an opening in a face (a window)
    stays open. ``points`` are those ``clusters`` was computed on."""
    p = _points(points)
    if len(p) != len(clusters.labels):
        raise ValueError(f"points and clusters differ: {len(p)} points, {len(clusters.labels)} labels")
    return _core.face_rectangles(p, np.ascontiguousarray(clusters.labels, dtype=np.int64),
                                 np.ascontiguousarray(clusters.obb_axes, dtype=np.float64), cell, bridge, slack)


# ---- scoring against ground-truth faces -------------------------------------------


def _face_frames(faces) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    out = []
    for f in faces:
        v = np.asarray(f.vertices, dtype=np.float64)
        n = f.normal()
        u = v[1] - v[0]
        u = u - n * (u @ n)
        u /= np.linalg.norm(u)
        w = np.cross(n, u)
        poly = np.stack([(v - v[0]) @ u, (v - v[0]) @ w], axis=1)
        out.append((v[0], n, np.stack([u, w]), poly))
    return out


def _in_polygon(q: np.ndarray, poly: np.ndarray, tol: float) -> np.ndarray:
    """Points (K,2) inside the polygon or within ``tol`` of its edges."""
    x, y = q[:, 0], q[:, 1]
    inside = np.zeros(len(q), dtype=bool)
    near = np.zeros(len(q), dtype=bool)
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        cond = (a[1] > y) != (b[1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xs = a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
        inside ^= cond & (x < xs)
        e = b - a
        t = np.clip(((q - a) @ e) / max(e @ e, 1e-12), 0.0, 1.0)
        near |= np.linalg.norm(q - (a + t[:, None] * e), axis=1) <= tol
    return inside | near


def face_of_points(points: np.ndarray, faces, tol: float = 0.15) -> np.ndarray:
    """Index of the ground-truth face each point lies on (within ``tol`` of
    its plane and inside its polygon; the nearest plane when several), -1 =
    none."""
    p = _points(points)
    best = np.full(len(p), np.inf)
    lab = np.full(len(p), -1, dtype=np.int64)
    for k, (o, n, uw, poly) in enumerate(_face_frames(faces)):
        d = np.abs((p - o) @ n)
        cand = np.flatnonzero((d <= tol) & (d < best))
        if len(cand) == 0:
            continue
        ok = _in_polygon((p[cand] - o) @ uw.T, poly, tol)
        cand = cand[ok]
        best[cand] = d[cand]
        lab[cand] = k
    return lab


@dataclass(frozen=True)
class FaceScore:
    method: str
    n_points: int
    n_clusters: int
    faces: int
    faces_observed: int
    matched: int
    recall: float           # matched / all faces
    recall_observed: float  # matched / faces with >= min_points map points on them
    purity: float           # mean over clusters of the majority face's share
    time_s: float


def score_faces(points: np.ndarray, clusters: Clusters, faces, tol: float = 0.15,
                min_points: int = 10) -> FaceScore:
    """Face recall (a face is matched by a cluster when >= 50 % of the
    cluster's points are within ``tol`` of its plane and inside its polygon),
    cluster purity, cluster count."""
    pf = face_of_points(points, faces, tol)
    nf = len(faces)
    matched = np.zeros(nf, dtype=bool)
    purities = []
    for k in range(clusters.n_clusters):
        f = pf[clusters.labels == k]
        if len(f) == 0:
            continue
        counts = np.bincount(f[f >= 0], minlength=nf) if np.any(f >= 0) else np.zeros(nf, dtype=int)
        top = int(np.argmax(counts))
        purities.append(counts[top] / len(f))
        if counts[top] >= 0.5 * len(f):
            matched[top] = True
    observed = np.bincount(pf[pf >= 0], minlength=nf) >= min_points
    return FaceScore(
        method=clusters.method, n_points=len(points), n_clusters=clusters.n_clusters, faces=nf,
        faces_observed=int(observed.sum()), matched=int(matched.sum()),
        recall=float(matched.sum() / nf) if nf else float("nan"),
        recall_observed=float((matched & observed).sum() / observed.sum()) if observed.any() else float("nan"),
        purity=float(np.mean(purities)) if purities else float("nan"), time_s=clusters.time_s,
    )
