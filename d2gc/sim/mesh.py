"""Triangulating the panels of a pattern at a target edge length.

The mesher is our own (numpy + scipy's Delaunay + shapely's point tests; all BSD): every
edge is cut into equal arc-length steps along its true curve, the inside is filled with
a hexagonal lattice (equilateral triangles at the target length), the points are
triangulated by Delaunay, triangles outside the outline are dropped, and interior
points are relaxed. Delaunay of a boundary sampled finer than its feature size contains
every boundary segment; where it does not (a sharp concave corner), the edge and its
stitch partner are sampled finer and the panel is meshed again. ``docs/drape.md`` says
why no packaged mesher was used.

Both sides of a stitch get the same number of segments (the count the longer side
needs), each side at equal steps of its own length, so a gathered side keeps its own,
shorter, rest lengths.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.spatial import Delaunay

from d2gc.pattern.ir import Panel, Pattern
from d2gc.sim.curves import dense_polyline, placement_matrix, polyline_length, resample_by_length

EdgeKey = tuple[str, int]

# Interior lattice points closer than this (in target lengths) to the outline are
# dropped: nearer points make slivers against the boundary samples.
_BOUNDARY_CLEARANCE = 0.6
_RELAX_ITERATIONS = 4
_MAX_REFINEMENTS = 6


class MeshingError(Exception):
    """A panel could not be triangulated; ``panel`` names it, ``reason`` says why."""

    def __init__(self, panel: str, reason: str):
        super().__init__(f"{panel}: {reason}")
        self.panel = panel
        self.reason = reason


@dataclass(frozen=True)
class PanelMesh:
    """One panel's triangles in its own 2D frame (cm) and its 3D placement (cm)."""

    name: str
    uv: np.ndarray  # (n, 2) panel-local pattern coordinates, cm
    triangles: np.ndarray  # (m, 3) counter-clockwise in uv
    edge_vertices: tuple[np.ndarray, ...]  # per edge: local vertex ids from start to end
    positions: np.ndarray  # (n, 3) placed in the world, cm

@dataclass(frozen=True)
class GarmentMesh:
    """All panels, their vertex offsets in the assembled garment, and the seam pairs."""

    panels: tuple[PanelMesh, ...]
    offsets: tuple[int, ...]  # first global vertex id of each panel
    seam_pairs: np.ndarray  # (k, 2) global vertex ids sewn together
    resolution_cm: float
    # (panel, cm) for panels moved along their normal off a coplanar overlap (d2gc.sim.layers)
    layer_shifts_cm: tuple[tuple[str, float], ...] = ()
    # the first row of seam_pairs of each stitch (its pairs follow in order along the stitch);
    # () reads as one stitch, for meshes built without it
    stitch_starts: tuple[int, ...] = ()

    @property
    def vertex_count(self) -> int:
        return int(sum(len(p.uv) for p in self.panels))

    def global_edge_vertices(self, panel_index: int, edge_index: int) -> np.ndarray:
        return self.panels[panel_index].edge_vertices[edge_index] + self.offsets[panel_index]

    def positions(self) -> np.ndarray:
        return np.concatenate([p.positions for p in self.panels])

    def uvs(self) -> np.ndarray:
        return np.concatenate([p.uv for p in self.panels])

    def triangles(self) -> np.ndarray:
        return np.concatenate([p.triangles + o for p, o in zip(self.panels, self.offsets)])

    def triangle_panel(self) -> np.ndarray:
        """Panel index of every triangle of :meth:`triangles`."""
        return np.concatenate([np.full(len(p.triangles), i) for i, p in enumerate(self.panels)])

    def vertex_panel(self) -> np.ndarray:
        """Panel index of every vertex."""
        return np.concatenate([np.full(len(p.uv), i) for i, p in enumerate(self.panels)])

    def stitch_runs(self) -> list[np.ndarray]:
        """The seam pairs of each stitch, in order along it ((k, 2) global vertex ids each)."""
        ends = [*self.stitch_starts, len(self.seam_pairs)] if self.stitch_starts else [0, len(self.seam_pairs)]
        return [self.seam_pairs[a:b] for a, b in zip(ends[:-1], ends[1:]) if b > a]


def triangle_angles_deg(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    p = points[triangles]
    out = []
    for i in range(3):
        u = p[:, (i + 1) % 3] - p[:, i]
        v = p[:, (i + 2) % 3] - p[:, i]
        cos = (u * v).sum(1) / np.maximum(np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1), 1e-12)
        out.append(np.degrees(np.arccos(np.clip(cos, -1, 1))))
    return np.stack(out, axis=1)


def _edge_polylines(pattern: Pattern) -> dict[EdgeKey, np.ndarray]:
    return {
        (panel.name, k): dense_polyline(panel, edge)
        for panel in pattern.panels
        for k, edge in enumerate(panel.edges)
    }


def _stitch_partners(pattern: Pattern) -> dict[EdgeKey, EdgeKey]:
    partners: dict[EdgeKey, EdgeKey] = {}
    for s in pattern.stitches:
        a, b = (s.a.panel, s.a.edge), (s.b.panel, s.b.edge)
        partners[a], partners[b] = b, a
    return partners


def segment_counts(pattern: Pattern, polylines, resolution_cm: float) -> dict[EdgeKey, int]:
    """Segments per edge: ceil(length / h), the larger count for both sides of a stitch."""
    own = {key: max(1, math.ceil(polyline_length(p) / resolution_cm - 1e-6)) for key, p in polylines.items()}
    counts = dict(own)
    for key, partner in _stitch_partners(pattern).items():
        if partner in own:
            counts[key] = max(own[key], own[partner])
    return counts


def _hex_lattice(bounds, h: float) -> np.ndarray:
    x0, y0, x1, y1 = bounds
    dy = h * math.sqrt(3) / 2
    rows = []
    for j, y in enumerate(np.arange(y0 + dy / 2, y1, dy)):
        xs = np.arange(x0 + (h / 2 if j % 2 else 0.0) + h / 4, x1, h)
        rows.append(np.stack([xs, np.full(len(xs), y)], axis=1))
    return np.concatenate(rows) if rows else np.zeros((0, 2))


def _interior_points(outline: shapely.Polygon, h: float) -> np.ndarray:
    pts = _hex_lattice(outline.bounds, h)
    if len(pts) == 0:
        return pts
    inside = shapely.contains_xy(outline, pts[:, 0], pts[:, 1])
    pts = pts[inside]
    clearance = shapely.distance(outline.exterior, shapely.points(pts))
    return pts[clearance >= _BOUNDARY_CLEARANCE * h]


def _triangulate(points: np.ndarray, outline: shapely.Polygon) -> np.ndarray:
    """Delaunay triangles whose centroid is inside the outline, counter-clockwise, degenerate ones dropped."""
    tris = Delaunay(points, qhull_options="QJ Pp" if len(points) < 4 else "Qbb Qc Qz Q12").simplices
    centroids = points[tris].mean(axis=1)
    keep = shapely.contains_xy(outline, centroids[:, 0], centroids[:, 1])
    tris = tris[keep]
    p = points[tris]
    cross = (p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1]) - (p[:, 1, 1] - p[:, 0, 1]) * (p[:, 2, 0] - p[:, 0, 0])
    tris[cross < 0] = tris[cross < 0][:, [0, 2, 1]]
    return tris[np.abs(cross) > 1e-12]


def _relax(points: np.ndarray, tris: np.ndarray, n_boundary: int, outline) -> np.ndarray:
    """One Laplacian step of the interior points towards their neighbours' mean."""
    n = len(points)
    edges = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    # each vertex sums its neighbours over both ends of every triangle side (bincount adds in order)
    ends = np.concatenate([edges[:, 0], edges[:, 1]])
    others = points[np.concatenate([edges[:, 1], edges[:, 0]])]
    acc = np.stack([np.bincount(ends, weights=others[:, k], minlength=n) for k in range(2)], axis=1)
    deg = np.bincount(ends, minlength=n).astype(float)
    moved = points.copy()
    inner = np.arange(n_boundary, n)
    has = deg[inner] > 0
    target = acc[inner[has]] / deg[inner[has], None]
    ok = shapely.contains_xy(outline, target[:, 0], target[:, 1])
    moved[inner[has][ok]] = target[ok]
    return moved


def _missing_boundary_edges(tris: np.ndarray, n_boundary: int) -> np.ndarray:
    """Boundary loop positions i whose segment (i, i+1) is not an edge of any triangle."""
    stride = int(max(tris.max(initial=0), n_boundary)) + 1
    sides = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    present = np.unique(sides.min(axis=1).astype(np.int64) * stride + sides.max(axis=1))
    i = np.arange(n_boundary)
    j = (i + 1) % n_boundary
    wanted = np.minimum(i, j).astype(np.int64) * stride + np.maximum(i, j)
    return i[~np.isin(wanted, present)]


def _boundary(panel: Panel, polylines, counts):
    """The outline's sample points and, per edge, the loop positions from start to end."""
    pieces, edge_ids, start = [], [], 0
    for k in range(len(panel.edges)):
        pts = resample_by_length(polylines[(panel.name, k)], counts[(panel.name, k)])
        pieces.append(pts[:-1])
        edge_ids.append(np.arange(start, start + len(pts)))
        start += len(pts) - 1
    loop = np.concatenate(pieces)
    edge_ids = [np.where(ids == len(loop), 0, ids) for ids in edge_ids]
    return loop, edge_ids


def _first_crossing(loop: np.ndarray) -> tuple[int, int, np.ndarray] | None:
    """The first pair of non-adjacent outline segments (i, i+1), (j, j+1), i < j, that cross,
    with the crossing point; None if the closed polyline is simple."""
    a, b = loop, np.roll(loop, -1, axis=0)
    d = b - a
    n = len(loop)
    for i in range(n - 2):
        j = np.arange(i + 2, n if i > 0 else n - 1)  # segment n-1 touches segment 0
        den = d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0]
        rel = a[j] - a[i]
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (rel[:, 0] * d[j, 1] - rel[:, 1] * d[j, 0]) / den
            t = (rel[:, 0] * d[i, 1] - rel[:, 1] * d[i, 0]) / den
        hit = np.flatnonzero((den != 0) & (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1))
        if len(hit):
            k = hit[0]
            return i, int(j[k]), a[i] + s[k] * d[i]
    return None


def _untangle(loop: np.ndarray, max_area_share: float = 0.01) -> np.ndarray | None:
    """Cut the small loops a curved edge makes where it overshoots a corner and crosses the
    next edge (GarmentCode's own output has such panels, e.g. a collar curve crossing the
    shoulder line by 1.5 cm, which a coarse sampling steps over): the samples of each loop
    enclosing less than ``max_area_share`` of the panel are moved, in order, onto the path
    that cuts it off at the crossing. Every edge keeps its sample count, so stitches still
    pair up. None when a crossing is no such small loop."""
    loop = loop.copy()
    total = abs(shapely.Polygon(loop).area) if len(loop) >= 3 else 0.0
    for _ in range(16):
        crossing = _first_crossing(loop)
        if crossing is None:
            return loop
        i, j, x = crossing
        n = len(loop)
        inner = np.arange(i + 1, j + 1)  # the samples between the two crossing segments
        if len(inner) > n / 2:
            inner = np.arange(j + 1, i + 1 + n) % n
        first, last = (inner[0] - 1) % n, (inner[-1] + 1) % n
        if len(inner) >= 3 and shapely.Polygon(np.vstack([x, loop[inner]])).area > max_area_share * total:
            return None
        path = np.array([loop[first], x, loop[last]])
        seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
        at = np.linspace(0.0, seg.sum(), len(inner) + 2)[1:-1]
        knots = np.concatenate([[0.0], np.cumsum(seg)])
        loop[inner] = np.stack([np.interp(at, knots, path[:, 0]), np.interp(at, knots, path[:, 1])], axis=1)
    return None


def _owner_edges(edge_ids, positions: np.ndarray) -> set[int]:
    owners = set()
    for i in positions:
        for k, ids in enumerate(edge_ids):
            if i in ids[:-1]:
                owners.add(k)
    return owners


def _mesh_outline(name: str, loop: np.ndarray, h: float):
    outline = shapely.Polygon(loop)
    if not outline.is_valid or outline.area <= 0:
        raise MeshingError(name, "the outline crosses itself or encloses no area")
    interior = _interior_points(outline, h)
    points = np.concatenate([loop, interior])
    tris = _triangulate(points, outline)
    for _ in range(_RELAX_ITERATIONS):
        points = _relax(points, tris, len(loop), outline)
        tris = _triangulate(points, outline)
    return points, tris


def _place(panel: Panel, uv: np.ndarray) -> np.ndarray:
    rot = placement_matrix(panel)
    local = np.concatenate([uv, np.zeros((len(uv), 1))], axis=1)
    return local @ rot.T + np.asarray(panel.translation, dtype=float)


def _refine(panel: Panel, edges, counts, partners) -> None:
    for k in edges:
        key = (panel.name, k)
        counts[key] = math.ceil(counts[key] * 1.5)
        if key in partners:
            counts[partners[key]] = counts[key]


def _mesh_panel(panel: Panel, polylines, counts, h: float, partners) -> PanelMesh:
    dense = np.concatenate([polylines[(panel.name, k)][:-1] for k in range(len(panel.edges))])
    crosses_itself = not shapely.Polygon(dense).is_valid  # the true outline, not its sampling
    for _ in range(_MAX_REFINEMENTS):
        loop, edge_ids = _boundary(panel, polylines, counts)
        if crosses_itself and not shapely.Polygon(loop).is_valid:
            untangled = _untangle(loop)
            if untangled is None:
                raise MeshingError(panel.name, "the outline crosses itself (more than a corner's small loop)")
            loop = untangled
        if not shapely.Polygon(loop).is_valid:
            # a coarse sampling can cut across a narrow notch: sample every edge finer
            _refine(panel, range(len(panel.edges)), counts, partners)
            continue
        points, tris = _mesh_outline(panel.name, loop, h)
        missing = _missing_boundary_edges(tris, len(loop))
        used = np.unique(tris)
        if len(missing) == 0 and len(used) == len(points):
            return PanelMesh(panel.name, points, tris, tuple(edge_ids), _place(panel, points))
        _refine(panel, _owner_edges(edge_ids, missing) or range(len(panel.edges)), counts, partners)
    raise MeshingError(panel.name, "the outline's segments could not be recovered by refinement")


def _seam_pairs(pattern: Pattern, panels, offsets) -> tuple[np.ndarray, tuple[int, ...]]:
    """All stitches' vertex pairs, stitch after stitch, and the first row of each stitch."""
    index = {p.name: i for i, p in enumerate(panels)}
    pairs = []
    for s in pattern.stitches:
        ia, ib = index[s.a.panel], index[s.b.panel]
        va = panels[ia].edge_vertices[s.a.edge] + offsets[ia]
        vb = panels[ib].edge_vertices[s.b.edge] + offsets[ib]
        vb = vb if s.right_wrong else vb[::-1]  # default: start of one meets end of the other
        pairs.append(np.stack([va, vb], axis=1))
    starts = tuple(int(k) for k in np.cumsum([0] + [len(p) for p in pairs[:-1]])) if pairs else ()
    return (np.concatenate(pairs) if pairs else np.zeros((0, 2), dtype=int)), starts


#: the most vertices a drape meshes (all panels): about eight times a dress at 1 cm, a few
#: hundred MB of simulator state; a finer resolution or a larger pattern is refused before meshing
MAX_VERTICES = 200_000
#: the most boundary vertices of one panel: the outline checks and the Delaunay recovery grow
#: faster than linearly in them, and no garment panel has an outline of 20 m at 0.25 cm
MAX_PANEL_BOUNDARY = 8_000


class MeshBudgetError(Exception):
    """The mesh a pattern would get at a resolution is larger than the drape's budget."""

    def __init__(self, estimate: int, limit: int, what: str, panel: str | None = None):
        super().__init__(what)
        self.estimate, self.limit, self.what, self.panel = estimate, limit, what, panel


def _loop_area(loop: np.ndarray) -> float:
    x, y = loop[:, 0], loop[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def check_mesh_budget(pattern: Pattern, polylines, counts, resolution_cm: float) -> int:
    """The vertex count the mesh will about have (boundary segments plus the interior hexagonal
    lattice's points, area / (h^2 sqrt(3) / 2)); :class:`MeshBudgetError` above the budget."""
    total = 0
    for panel in pattern.panels:
        boundary = sum(counts[(panel.name, k)] for k in range(len(panel.edges)))
        if boundary > MAX_PANEL_BOUNDARY:
            raise MeshBudgetError(boundary, MAX_PANEL_BOUNDARY, "boundary vertices", panel.name)
        loop = np.concatenate([polylines[(panel.name, k)][:-1] for k in range(len(panel.edges))])
        interior = _loop_area(loop) / (resolution_cm ** 2 * math.sqrt(3) / 2)
        total += boundary + int(min(interior, 10.0 * MAX_VERTICES))
        if total > MAX_VERTICES:
            raise MeshBudgetError(total, MAX_VERTICES, "vertices")
    return total


def mesh_pattern(pattern: Pattern, resolution_cm: float = 1.0) -> GarmentMesh:
    """Triangulate every panel; raise :class:`MeshingError` for a panel that cannot be, and
    :class:`MeshBudgetError` (before meshing) when the mesh would exceed the vertex budget."""
    if not (math.isfinite(resolution_cm) and resolution_cm > 0):
        raise ValueError(f"the resolution must be a positive length, not {resolution_cm!r}")
    polylines = _edge_polylines(pattern)
    counts = segment_counts(pattern, polylines, resolution_cm)
    check_mesh_budget(pattern, polylines, counts, resolution_cm)
    partners = _stitch_partners(pattern)
    panels: list[PanelMesh] = []
    # A refinement of a stitched edge changes its partner's count too: mesh until stable.
    for _ in range(_MAX_REFINEMENTS):
        before = dict(counts)
        panels = [_mesh_panel(p, polylines, counts, resolution_cm, partners) for p in pattern.panels]
        if counts == before:
            break
    offsets = tuple(int(x) for x in np.cumsum([0] + [len(p.uv) for p in panels[:-1]]))
    seam_pairs, stitch_starts = _seam_pairs(pattern, panels, offsets)
    return GarmentMesh(tuple(panels), offsets, seam_pairs, resolution_cm, stitch_starts=stitch_starts)
