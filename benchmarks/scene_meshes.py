"""Meshes and ground-truth faces of the built-in scenes (`make_builtin_scenes.py`):
a triangular prism, a polygon extruded (ear clipping of its footprint),
and the planar faces of a box or of a closed mesh, as
the scenes' `faces` entries write them."""

from __future__ import annotations

import numpy as np


def prism_mesh(base: float = 2.0, depth: float = 1.6, height: float = 2.4):
    """Triangular prism: a triangle in x-z (base on the floor) extruded along y. Closed, outward."""
    tri = [(-base / 2, 0.0), (base / 2, 0.0), (0.0, height)]
    v = [(x, -depth / 2, z) for x, z in tri] + [(x, depth / 2, z) for x, z in tri]
    # faces ccw seen from outside
    f = [(0, 1, 2), (3, 5, 4),                   # y = -d/2 (normal -y), y = +d/2 (normal +y)
         (0, 4, 1), (0, 3, 4),                   # bottom (normal -z)
         (1, 5, 2), (1, 4, 5),                   # right slope
         (2, 3, 0), (2, 5, 3)]                   # left slope
    return np.array(v, float), np.array(f, int)


def extrude_mesh(poly, height: float):
    """Closed, outward mesh of a simple polygon (x, y, ccw) extruded from z = 0 to ``height``.

    The caps are triangulated by ear clipping."""
    poly = [tuple(map(float, p)) for p in poly]
    n = len(poly)
    verts = [(x, y, 0.0) for x, y in poly] + [(x, y, height) for x, y in poly]
    caps = _ear_clip(poly)
    faces = []
    for a, b, c in caps:
        faces.append((c, b, a))               # bottom, normal -z
        faces.append((a + n, b + n, c + n))   # top, normal +z
    for i in range(n):
        j = (i + 1) % n
        faces.append((i, j, j + n))
        faces.append((i, j + n, i + n))
    return np.array(verts, float), np.array(faces, int)


def _ear_clip(poly):
    idx = list(range(len(poly)))
    tris = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    while len(idx) > 3:
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = poly[i0], poly[i1], poly[i2]
            if cross(a, b, c) <= 1e-12:
                continue
            if any(cross(a, b, poly[j]) >= 0 and cross(b, c, poly[j]) >= 0 and cross(c, a, poly[j]) >= 0
                   for j in idx if j not in (i0, i1, i2)):
                continue
            tris.append((i0, i1, i2))
            idx.pop(k)
            break
        else:  # pragma: no cover
            raise ValueError("ear clipping failed")
    tris.append(tuple(idx))
    return tris


def box_faces(center, size, rot) -> list[list[np.ndarray]]:
    """The 6 faces of a box, each 4 world corners ccw seen from outside; order -x, +x, -y, +y, -z, +z."""
    c, h, R = np.asarray(center, float), np.asarray(size, float) / 2, np.asarray(rot, float)
    out = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            u, v = (axis + 1) % 3, (axis + 2) % 3
            quad = []
            for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = np.zeros(3)
                p[axis], p[u], p[v] = sign * h[axis], su * h[u], sv * h[v]
                quad.append(p)
            if sign < 0:
                quad = quad[::-1]
            out.append([R @ p + c for p in quad])
    return out


def mesh_faces(verts, faces, tol: float = 1e-9) -> list[list[np.ndarray]]:
    """Group coplanar triangles (same plane, same outward normal) into polygons.

    Each group's boundary (the edges used by one triangle of the group only) is
    walked into a loop; vertices where the boundary runs straight on are dropped."""
    v = np.asarray(verts, float)
    groups: list[tuple[np.ndarray, float, list]] = []
    for t in faces:
        a, b, c = v[t[0]], v[t[1]], v[t[2]]
        n = np.cross(b - a, c - a)
        n = n / np.linalg.norm(n)
        d = float(n @ a)
        for gn, gd, members in groups:
            if np.allclose(gn, n, atol=1e-7) and abs(gd - d) < 1e-7:
                members.append(t)
                break
        else:
            groups.append((n, d, [t]))
    polys = []
    for n, _, members in groups:
        edges = {}
        for t in members:
            for i in range(3):
                e = (int(t[i]), int(t[(i + 1) % 3]))
                if (e[1], e[0]) in edges:
                    del edges[(e[1], e[0])]
                else:
                    edges[e] = True
        nxt = {a: b for a, b in edges}
        assert len(nxt) == len(edges), "boundary is not a single simple loop"
        start = min(nxt)
        loop = [start]
        while nxt[loop[-1]] != start:
            loop.append(nxt[loop[-1]])
        assert len(loop) == len(edges), "boundary is not a single loop"
        pts = [v[i] for i in loop]
        keep = []
        for i, p in enumerate(pts):
            prev, nxt_p = pts[i - 1], pts[(i + 1) % len(pts)]
            if np.linalg.norm(np.cross(p - prev, nxt_p - p)) > tol:
                keep.append(p)
        polys.append((n, keep))
    return polys
