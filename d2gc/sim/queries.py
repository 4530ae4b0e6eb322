"""Geometric queries on Warp meshes for the success checks and the tightness map.

* signed distance of every cloth vertex to the body (angle-weighted pseudo-normal sign);
* segments (cloth edges, seam pairs) that pass through the body (any-hit ray queries);
* cloth self-intersection: cloth edges that cross a cloth triangle they do not touch
  (AABB broad phase; an edge crosses when its ends lie on opposite sides of the triangle's plane
  and the crossing point inside it; vertices sewn together count as one).
"""

from __future__ import annotations

import functools

import numpy as np

_FAR = 1.0  # metres: farther than any query distance that matters here
#: An edge crosses a triangle only if its ends lie farther than this (m) on either side of the
#: triangle's plane: 1 micrometre, ten times float32's resolution at a metre from the origin and
#: far below the cloth's 2 mm self-contact distance.
SIDE_EPS = 1.0e-6


@functools.lru_cache(maxsize=None)
def _kernels(wp):
    """The Warp kernels, built once per process (Warp caches their compilation)."""
    side_eps = wp.constant(SIDE_EPS)

    @wp.kernel
    def signed_distance(mesh: wp.uint64, pts: wp.array(dtype=wp.vec3), out: wp.array(dtype=wp.float32)):
        i = wp.tid()
        q = wp.mesh_query_point_sign_normal(mesh, pts[i], 1.0)
        if q.result:
            closest = wp.mesh_eval_position(mesh, q.face, q.u, q.v)
            out[i] = q.sign * wp.length(pts[i] - closest)
        else:
            out[i] = 1.0

    @wp.kernel
    def segment_hits(mesh: wp.uint64, a: wp.array(dtype=wp.vec3), b: wp.array(dtype=wp.vec3),
                     out: wp.array(dtype=wp.int32)):
        i = wp.tid()
        d = b[i] - a[i]
        length = wp.length(d)
        if length > 1.0e-7:
            if wp.mesh_query_ray_anyhit(mesh, a[i], d / length, length):
                out[i] = 1

    @wp.kernel
    def edge_tri_crossings(mesh: wp.uint64, pts: wp.array(dtype=wp.vec3), tris: wp.array(dtype=wp.int32),
                           rep: wp.array(dtype=wp.int32), e0: wp.array(dtype=wp.int32),
                           e1: wp.array(dtype=wp.int32), out: wp.array(dtype=wp.int32)):
        i = wp.tid()
        ia = e0[i]
        ib = e1[i]
        p = pts[ia]
        r = pts[ib]
        lo = wp.min(p, r)
        hi = wp.max(p, r)
        ra = rep[ia]
        rb = rep[ib]
        query = wp.mesh_query_aabb(mesh, lo, hi)
        face = int(0)
        while wp.mesh_query_next(query, face):
            t0 = tris[face * 3]
            t1 = tris[face * 3 + 1]
            t2 = tris[face * 3 + 2]
            r0 = rep[t0]
            r1 = rep[t1]
            r2 = rep[t2]
            touches = r0 == ra or r1 == ra or r2 == ra or r0 == rb or r1 == rb or r2 == rb
            if not touches:
                v0 = pts[t0]
                v1 = pts[t1]
                v2 = pts[t2]
                n = wp.cross(v1 - v0, v2 - v0)
                area2 = wp.length(n)
                if area2 > 0.0:
                    n = n / area2
                    side_p = wp.dot(n, p - v0)
                    side_r = wp.dot(n, r - v0)
                    # the ends strictly on opposite sides of the plane: an edge in (or grazing) the
                    # triangle's plane does not pass through it, and in float32 the intersection
                    # parameters of such an edge are noise (flat cloth gave false crossings)
                    if (side_p > side_eps and side_r < -side_eps) or (side_p < -side_eps and side_r > side_eps):
                        q = p + (r - p) * (side_p / (side_p - side_r))
                        # inside: q on the inner side of all three edges
                        w0 = wp.dot(n, wp.cross(v1 - v0, q - v0))
                        w1 = wp.dot(n, wp.cross(v2 - v1, q - v1))
                        w2 = wp.dot(n, wp.cross(v0 - v2, q - v2))
                        if w0 >= 0.0 and w1 >= 0.0 and w2 >= 0.0:
                            out[i] = 1

    return signed_distance, segment_hits, edge_tri_crossings


def _wp():
    from d2gc.sim.device import load_warp

    return load_warp()


def _mesh(wp, vertices: np.ndarray, triangles: np.ndarray, device: str):
    return wp.Mesh(points=wp.array(vertices.astype(np.float32), dtype=wp.vec3, device=device),
                   indices=wp.array(triangles.flatten().astype(np.int32), dtype=wp.int32, device=device))


class BodyQueries:
    """A body mesh kept on a Warp device for repeated queries."""

    def __init__(self, vertices: np.ndarray, triangles: np.ndarray, device: str = "cpu"):
        self.wp = _wp()
        self.device = device
        self.mesh = _mesh(self.wp, vertices, triangles, device)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        """Metres; negative inside the body."""
        wp = self.wp
        signed_distance, _, _ = _kernels(wp)
        pts = wp.array(points.astype(np.float32), dtype=wp.vec3, device=self.device)
        out = wp.zeros(len(points), dtype=wp.float32, device=self.device)
        wp.launch(signed_distance, dim=len(points), inputs=[self.mesh.id, pts, out], device=self.device)
        return out.numpy().astype(float)

    def segments_through(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """True for every segment a[i]-b[i] that meets the body's surface."""
        wp = self.wp
        _, segment_hits, _ = _kernels(wp)
        if len(a) == 0:
            return np.zeros(0, bool)
        out = wp.zeros(len(a), dtype=wp.int32, device=self.device)
        wa = wp.array(a.astype(np.float32), dtype=wp.vec3, device=self.device)
        wb = wp.array(b.astype(np.float32), dtype=wp.vec3, device=self.device)
        wp.launch(segment_hits, dim=len(a), inputs=[self.mesh.id, wa, wb, out], device=self.device)
        return out.numpy() > 0


def mesh_edges(triangles: np.ndarray) -> np.ndarray:
    """The unique edges (low id, high id), sorted (a 1-D integer sort: np.unique over rows is slow)."""
    e = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    if len(e) == 0:
        return np.zeros((0, 2), dtype=np.asarray(triangles).dtype)
    lo, hi = e.min(axis=1).astype(np.int64), e.max(axis=1).astype(np.int64)
    stride = int(hi.max()) + 1
    key = np.unique(lo * stride + hi)
    return np.stack([key // stride, key % stride], axis=1).astype(e.dtype)


def seam_representatives(n: int, seam_pairs: np.ndarray) -> np.ndarray:
    """Union-find roots: vertices sewn together (directly or through a chain) share one."""
    parent = np.arange(n)

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in seam_pairs:
        ra, rb = root(int(a)), root(int(b))
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    return np.array([root(i) for i in range(n)])


def self_crossing_edges(points: np.ndarray, triangles: np.ndarray, seam_pairs: np.ndarray,
                        device: str = "cpu") -> np.ndarray:
    """Boolean per edge of :func:`mesh_edges`: the edge crosses a cloth triangle it does not touch."""
    wp = _wp()
    _, _, edge_tri_crossings = _kernels(wp)
    edges = mesh_edges(triangles)
    rep = seam_representatives(len(points), seam_pairs)
    mesh = _mesh(wp, points, triangles, device)

    def arr(x):
        return wp.array(np.ascontiguousarray(x).astype(np.int32), dtype=wp.int32, device=device)

    out = wp.zeros(len(edges), dtype=wp.int32, device=device)
    wp.launch(edge_tri_crossings, dim=len(edges),
              inputs=[mesh.id, mesh.points, arr(triangles.flatten()), arr(rep), arr(edges[:, 0]), arr(edges[:, 1]), out],
              device=device)
    return out.numpy() > 0
