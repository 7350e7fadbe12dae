"""The scene's obstacles: axis-aligned boxes, oriented boxes and triangle
meshes (read with trimesh), the arrays the Rust core takes of them
(:class:`ObstacleGeometry`), and the ground-truth faces clustering is scored
on (:class:`Face`); with the vector fields the scene model shares.
"""

from __future__ import annotations

import functools
import math
import numbers
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import BaseModel, BeforeValidator, Field, PrivateAttr, ValidationInfo, field_validator, model_validator

from sarpath.scenario.declared import CONFIG as _CONFIG
from sarpath.scenario.fields import (
    err as _err,
    field_name as _field_name,
    fmt as _fmt,
    positive as _positive_float,
    vec3,
)

MESH_SUFFIXES = (".obj", ".stl", ".ply")


def _vec3(v: Any, info: ValidationInfo) -> tuple[float, float, float]:
    return vec3(v, _field_name(info, "vector"), "a list of 3 numbers [x, y, z]")


def _positive_vec3(v: Any, info: ValidationInfo) -> tuple[float, float, float]:
    out = _vec3(v, info)
    if not all(x > 0 for x in out):
        raise _err(f"{_field_name(info, 'size')} must be positive, got {_fmt(list(out))}")
    return out


Vec3 = Annotated[tuple[float, float, float], BeforeValidator(_vec3)]
PositiveVec3 = Annotated[tuple[float, float, float], BeforeValidator(_positive_vec3)]
PositiveFloat = Annotated[float, BeforeValidator(_positive_float)]


def rpy_to_matrix(rpy_deg: Any) -> np.ndarray:
    """Rotation matrix from roll, pitch, yaw in DEGREES.

    ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (intrinsic Z-Y'-X'' / extrinsic
    X-Y-Z), so a body-frame vector ``v`` maps to the world as ``R @ v``.
    """
    roll, pitch, yaw = np.radians(np.asarray(rpy_deg, dtype=np.float64).reshape(3))
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


class BoxObstacle(BaseModel):
    """Axis-aligned box."""

    model_config = _CONFIG
    type: Literal["box"]
    center: Vec3
    size: PositiveVec3


class OrientedBoxObstacle(BaseModel):
    """Box rotated by roll/pitch/yaw (degrees) about its centre."""

    model_config = _CONFIG
    type: Literal["oriented_box"]
    center: Vec3
    size: PositiveVec3
    rpy: Vec3

    def rotation(self) -> np.ndarray:
        return rpy_to_matrix(self.rpy)


def _resolve_mesh_path(file: str, info: ValidationInfo | None) -> Path:
    ctx = getattr(info, "context", None) or {}
    base = Path(ctx.get("base_dir") or os.getcwd())
    return Path(os.path.abspath(base / Path(file).expanduser()))


class MeshObstacle(BaseModel):
    """Triangle mesh (OBJ/STL/PLY) placed by scale, rotation and translation.

    ``file`` is relative to the folder of the scene file.  World vertices are
    ``R(rpy) @ (scale * v) + translation``.
    """

    model_config = _CONFIG
    type: Literal["mesh"]
    file: str
    scale: PositiveFloat = 1.0
    translation: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)
    _resolved: Path | None = PrivateAttr(default=None)

    @field_validator("file", mode="before")
    @classmethod
    def _check_file(cls, v: Any, info: ValidationInfo) -> str:
        if not isinstance(v, (str, os.PathLike)) or not str(v).strip():
            raise _err(f"file must be a path to an .obj, .stl or .ply file, got {_fmt(v)}")
        v = os.fspath(v)
        path = _resolve_mesh_path(v, info)
        if path.suffix.lower() not in MESH_SUFFIXES:
            raise _err(f"unsupported mesh format {path.suffix or '(no extension)'!r} for {path} (use .obj, .stl or .ply)")
        if not path.is_file():
            raise _err(f"mesh file not found: {path}")
        try:
            _load_mesh_file(path)
        except ValueError as e:
            raise _err(str(e)) from None
        return v

    @model_validator(mode="after")
    def _remember_path(self, info: ValidationInfo) -> "MeshObstacle":
        self._resolved = _resolve_mesh_path(self.file, info)
        return self

    @property
    def path(self) -> Path:
        """Absolute path of the mesh file."""
        return self._resolved if self._resolved is not None else _resolve_mesh_path(self.file, None)

    def rotation(self) -> np.ndarray:
        return rpy_to_matrix(self.rpy)

    def world_mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """(vertices (V,3) float64, triangles (F,3) uint32) in the world frame."""
        verts, tris = _load_mesh_file(self.path)
        world = (self.scale * verts) @ self.rotation().T + np.asarray(self.translation)
        return np.ascontiguousarray(world, dtype=np.float64), tris


Obstacle = Annotated[Union[BoxObstacle, OrientedBoxObstacle, MeshObstacle], Field(discriminator="type")]
OBSTACLE_TYPES: dict[str, type[BaseModel]] = {
    "box": BoxObstacle,
    "oriented_box": OrientedBoxObstacle,
    "mesh": MeshObstacle,
}


@functools.lru_cache(maxsize=64)
def _load_mesh_cached(path: str, mtime_ns: int, size: int) -> tuple[np.ndarray, np.ndarray]:
    import trimesh  # imported lazily: it is slow to import

    try:
        mesh = trimesh.load(path, force="mesh")
    except Exception as e:  # trimesh raises many kinds of errors
        raise ValueError(f"could not read mesh file {path}: {e}") from None
    faces = getattr(mesh, "faces", None)
    verts = getattr(mesh, "vertices", None)
    if faces is None or verts is None or len(faces) == 0:
        raise ValueError(f"mesh file {path} contains no triangles")
    verts = np.ascontiguousarray(verts, dtype=np.float64)
    faces = np.ascontiguousarray(faces, dtype=np.uint32)
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise ValueError(f"mesh file {path} is not a triangle mesh")
    if not np.all(np.isfinite(verts)):
        raise ValueError(f"mesh file {path} has non-finite vertex coordinates")
    verts.setflags(write=False)
    faces.setflags(write=False)
    return verts, faces


def _load_mesh_file(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Load (vertices, faces) once per file version (cached on path, mtime, size)."""
    st = Path(path).stat()
    return _load_mesh_cached(str(path), st.st_mtime_ns, st.st_size)


@dataclass(frozen=True)
class ObstacleGeometry:
    """All obstacles in the world frame, as arrays ready for the Rust core.

    Boxes (axis-aligned and oriented) are in ``box_*``: centre, half extents
    and rotation (body to world; identity for axis-aligned boxes).  Meshes are
    one entry per mesh obstacle in ``mesh_vertices`` / ``mesh_triangles``.
    ``box_obstacle_index`` / ``mesh_obstacle_index`` give, for each entry, its
    index in ``Scene.obstacles`` (for error messages).  Arrays are read-only.
    """

    box_centers: np.ndarray
    box_half_extents: np.ndarray
    box_rotations: np.ndarray
    mesh_vertices: list[np.ndarray] = field(default_factory=list)
    mesh_triangles: list[np.ndarray] = field(default_factory=list)
    box_obstacle_index: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    mesh_obstacle_index: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    @property
    def n_boxes(self) -> int:
        return int(self.box_centers.shape[0])

    @property
    def n_meshes(self) -> int:
        return len(self.mesh_vertices)

    def box_corners(self) -> np.ndarray:
        """(N, 8, 3) world-frame corners of every box."""
        signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=np.float64)
        local = signs[None, :, :] * self.box_half_extents[:, None, :]  # (N,8,3)
        return np.einsum("nij,nkj->nki", self.box_rotations, local) + self.box_centers[:, None, :]


_PLANAR_TOL = 1e-3  # metres: largest distance of a face vertex from the face's plane


class Face(BaseModel):
    """A ground-truth face of an obstacle: a planar polygon in the world frame.

    ``obstacle`` is the index of the obstacle in ``Scene.obstacles``;
    ``vertices`` are at least three points, in order around the face.
    """

    model_config = _CONFIG
    obstacle: int
    vertices: list[Vec3]

    @field_validator("obstacle", mode="before")
    @classmethod
    def _check_index(cls, v: Any) -> int:
        if not isinstance(v, numbers.Integral) or isinstance(v, (bool, np.bool_)) or v < 0:
            raise _err(f"obstacle must be an index (0, 1, ...) into obstacles, got {_fmt(v)}")
        return int(v)

    @field_validator("vertices", mode="before")
    @classmethod
    def _check_count(cls, v: Any) -> Any:
        if isinstance(v, np.ndarray):
            v = v.tolist()
        if not isinstance(v, (list, tuple)) or len(v) < 3:
            raise _err(f"a face needs at least 3 vertices [[x, y, z], ...], got {_fmt(v)}")
        return list(v)

    @model_validator(mode="after")
    def _check_planar(self) -> "Face":
        p = np.asarray(self.vertices, dtype=np.float64)
        centred = p - p.mean(axis=0)
        s, vt = np.linalg.svd(centred, full_matrices=False)[1:]
        scale = float(np.abs(centred).max())
        if scale == 0.0 or s[1] <= 1e-9 * max(scale, 1.0):
            raise _err(f"face vertices are collinear or coincide, got {_fmt(self.vertices)}")
        off = float(np.abs(centred @ vt[2]).max())
        if off > _PLANAR_TOL:
            raise _err(f"face vertices are not planar (a vertex is {off:.4f} m off the face's plane), "
                       f"got {_fmt(self.vertices)}")
        return self

    def normal(self) -> np.ndarray:
        """Unit normal of the face's plane (sign from the vertex order, right-hand rule)."""
        p = np.asarray(self.vertices, dtype=np.float64)
        n = np.zeros(3)
        for a, b in zip(p, np.roll(p, -1, axis=0)):  # Newell's method
            n += np.cross(a, b)
        return n / np.linalg.norm(n)


def build_geometry(obstacles: list[Any]) -> ObstacleGeometry:
    centers, halves, rots, box_idx = [], [], [], []
    mverts, mtris, mesh_idx = [], [], []
    for i, o in enumerate(obstacles):
        if isinstance(o, (BoxObstacle, OrientedBoxObstacle)):
            centers.append(o.center)
            halves.append([s / 2.0 for s in o.size])
            rots.append(o.rotation() if isinstance(o, OrientedBoxObstacle) else np.eye(3))
            box_idx.append(i)
        elif isinstance(o, MeshObstacle):
            v, t = o.world_mesh()
            v.setflags(write=False)
            mverts.append(v)
            mtris.append(t)
            mesh_idx.append(i)

    def ro(a: np.ndarray) -> np.ndarray:
        a = np.ascontiguousarray(a)
        a.setflags(write=False)
        return a

    return ObstacleGeometry(
        box_centers=ro(np.asarray(centers, dtype=np.float64).reshape(-1, 3)),
        box_half_extents=ro(np.asarray(halves, dtype=np.float64).reshape(-1, 3)),
        box_rotations=ro(np.asarray(rots, dtype=np.float64).reshape(-1, 3, 3)),
        mesh_vertices=mverts,
        mesh_triangles=mtris,
        box_obstacle_index=ro(np.asarray(box_idx, dtype=np.int64)),
        mesh_obstacle_index=ro(np.asarray(mesh_idx, dtype=np.int64)),
    )
