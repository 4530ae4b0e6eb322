"""Body meshes: reading a user's OBJ/PLY (metres, Y up) and measuring a mesh by slicing.

A body mesh is a plain (vertices, triangles) pair in metres. Measurements are taken as a
tailor takes them: a circumference is the perimeter of the convex hull of a horizontal
slice (a tape measure bridges the hollows), at the height where the measurement lives.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


class BodyMeshError(Exception):
    """A body mesh file that cannot be used; ``reason`` says why."""

    def __init__(self, path: str, reason: str):
        super().__init__(f"{path}: {reason}")
        self.path = path
        self.reason = reason


@dataclass(frozen=True)
class BodyMesh:
    vertices: np.ndarray  # (n, 3) metres, Y up, front +Z
    triangles: np.ndarray  # (m, 3)
    source: str = "<memory>"

    @property
    def height(self) -> float:
        return float(self.vertices[:, 1].max() - self.vertices[:, 1].min())


def _obj(text: str):
    verts, tris = [], []
    for line in text.splitlines():
        if line.startswith("v "):
            verts.append([float(x) for x in line.split()[1:4]])
        elif line.startswith("f "):
            ids = [int(tok.split("/")[0]) for tok in line.split()[1:]]
            ids = [i - 1 if i > 0 else len(verts) + i for i in ids]
            tris.extend([ids[0], ids[k], ids[k + 1]] for k in range(1, len(ids) - 1))
    return verts, tris


def _ply(text: str):
    lines = text.splitlines()
    if not lines or lines[0].strip() != "ply" or "ascii" not in lines[1]:
        raise ValueError("only ASCII PLY files are read")
    counts, end = {}, 0
    for i, line in enumerate(lines):
        parts = line.split()
        if parts[:1] == ["element"]:
            counts[parts[1]] = int(parts[2])
        if line.strip() == "end_header":
            end = i + 1
            break
    nv, nf = counts.get("vertex", 0), counts.get("face", 0)
    verts = [[float(x) for x in lines[end + i].split()[:3]] for i in range(nv)]
    tris = []
    for line in lines[end + nv:end + nv + nf]:
        ids = [int(x) for x in line.split()]
        ids = ids[1:1 + ids[0]]
        tris.extend([ids[0], ids[k], ids[k + 1]] for k in range(1, len(ids) - 1))
    return verts, tris


_READERS = {".obj": _obj, ".ply": _ply}


def read_body_mesh(path: str | Path) -> BodyMesh:
    """Read an OBJ or ASCII PLY body in metres; raise :class:`BodyMeshError` when unusable."""
    path = Path(path)
    reader = _READERS.get(path.suffix.lower())
    if reader is None:
        raise BodyMeshError(str(path), f"unknown mesh format {path.suffix!r} (OBJ or PLY expected)")
    try:
        verts, tris = reader(path.read_text(encoding="utf-8", errors="replace"))
    except (OSError, ValueError, IndexError) as exc:
        raise BodyMeshError(str(path), f"cannot be read ({exc})") from None
    v = np.asarray(verts, dtype=float).reshape(-1, 3)
    t = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    if len(v) < 4 or len(t) < 4 or t.min() < 0 or t.max() >= len(v) or not np.isfinite(v).all():
        raise BodyMeshError(str(path), "no usable triangle mesh (too few or invalid vertices/faces)")
    height = v[:, 1].max() - v[:, 1].min()
    if not 0.5 < height < 2.6:
        raise BodyMeshError(str(path), f"height {height:.3g} is not a human height in metres, Y up")
    return BodyMesh(v, t, str(path))


def slice_loops(body: BodyMesh, y: float) -> list[np.ndarray]:
    """The closed curves (as (x, z) point sets) where the plane at height y cuts the mesh.

    Each triangle that straddles the plane contributes a segment between its two cut
    edges; segments sharing a cut edge belong to the same curve (union-find over edges).
    """
    v, t = body.vertices, body.triangles
    side = v[:, 1] > y
    tri_edges = np.stack([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]], axis=1)  # (m, 3, 2)
    cut = side[tri_edges[..., 0]] != side[tri_edges[..., 1]]
    crossing = cut.sum(axis=1) == 2
    if not crossing.any():
        return []
    keys = np.sort(tri_edges[crossing][cut[crossing]].reshape(-1, 2), axis=1)  # two cut edges per triangle
    uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1, 2)
    parent = np.arange(len(uniq))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in inverse:
        ra, rb = root(a), root(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    labels = np.array([root(i) for i in range(len(uniq))])
    a, b = v[uniq[:, 0]], v[uniq[:, 1]]
    s = ((y - a[:, 1]) / (b[:, 1] - a[:, 1]))[:, None]
    pts = (a + s * (b - a))[:, [0, 2]]
    return [pts[labels == k] for k in np.unique(labels)]


def hull_perimeter(points: np.ndarray) -> float:
    if len(points) < 3:
        return 0.0
    from scipy.spatial import ConvexHull

    hull = ConvexHull(points)
    ring = points[hull.vertices]
    return float(np.linalg.norm(np.roll(ring, -1, axis=0) - ring, axis=1).sum())


def torso_circumference(body: BodyMesh, y: float) -> float:
    """Girth of the torso at height y (metres): the hull of the slice curve nearest x = 0
    (the arms, cut as separate curves, are left out, as a tape measure leaves them out)."""
    loops = [p for p in slice_loops(body, y) if len(p) >= 3]
    if not loops:
        return 0.0
    centre = min(loops, key=lambda p: abs(float(np.median(p[:, 0]))))
    return hull_perimeter(centre)
