"""The cutting line: the sewing line pushed out by each edge's seam allowance.

Each edge with an allowance contributes a one-sided band (shapely's single-sided buffer
of the edge's polyline on the outside, flat ends, mitred joins); each convex corner a wedge
that closes the gap between its two bands the way pattern makers do: the two offset lines
meet at their mitre point, or, when that lies further than ``mitre_limit`` allowances from
the corner (a sharp corner), the mitre is clipped square across the corner's bisector
(GEOS's own mitre rule). Where two different allowances meet at a shallow turn (a hem
running into a side seam), their offset lines meet far off or not at all: the smaller one
steps out along its edge's normal to the larger, which then turn the corner together. The cutting region is the union of the piece and all of these;
where edges turn inwards the bands overlap and the union trims them, so the cutting line
is everywhere exactly its allowance from the nearest edge's sewing line (measured in
tests/print and bench/print_check.py). An edge with no allowance (0 cm) is cut on its
sewing line.
"""

from __future__ import annotations

import math
from typing import Sequence

import shapely
from shapely.geometry import LineString, Polygon

from d2gc.pattern.pieces.plan import Point2

#: Rings are simplified to this tolerance (cm) after the union: far below what a cutter sees.
RING_TOLERANCE_CM = 1e-4
#: cracks narrower than twice this (cm) in the union of bands and wedges are closed
CRACK_CM = 1e-3


def ring_polygon(ring: Sequence[Point2]) -> Polygon:
    polygon = Polygon(ring)
    if not polygon.is_valid:
        fixed = shapely.make_valid(polygon)
        polygon = _largest(fixed) or polygon.convex_hull
    return polygon


def _largest(geometry) -> Polygon | None:
    """The largest polygon of a (multi)geometry; None when it has none."""
    if isinstance(geometry, Polygon):
        return None if geometry.is_empty else geometry
    parts = [g for g in getattr(geometry, "geoms", ()) if isinstance(g, Polygon) and not g.is_empty]
    return max(parts, key=lambda g: g.area) if parts else None


def cutting_ring(edges: Sequence[Sequence[Point2]], allowances: Sequence[float], mitre_limit: float
                 ) -> tuple[Point2, ...]:
    """The cutting line of a counter-clockwise closed chain of edge polylines (each edge's
    last point is the next one's first), as a counter-clockwise ring."""
    sewing = ring_polygon([p for pts in edges for p in pts[:-1]])
    parts = [sewing]
    for pts, cm in zip(edges, allowances):
        if cm > 0 and len(pts) >= 2 and LineString(pts).length > 0:
            # inside is on the left of a counter-clockwise ring: the band goes right (negative)
            parts.append(LineString(pts).buffer(-cm, single_sided=True, cap_style="flat", join_style="mitre",
                                                mitre_limit=mitre_limit))
    for k in range(len(edges)):
        wedge = _corner_wedge(edges[k], edges[(k + 1) % len(edges)], allowances[k],
                              allowances[(k + 1) % len(edges)], mitre_limit)
        if wedge is not None:
            parts.append(wedge)
    union = shapely.unary_union(parts)
    # close the hairline cracks left where a band's end and a wedge's side meet in floating point
    closed = union.buffer(CRACK_CM, join_style="mitre", mitre_limit=10.0).buffer(
        -CRACK_CM, join_style="mitre", mitre_limit=10.0)
    region = _largest(closed) or _largest(union) or sewing
    ring = shapely.simplify(region.exterior, RING_TOLERANCE_CM)
    coords = list(ring.coords)[:-1]
    if not shapely.LinearRing(coords + coords[:1]).is_ccw:
        coords.reverse()
    return tuple((float(x), float(y)) for x, y in coords)


def _unit(v: Point2) -> Point2 | None:
    length = math.hypot(*v)
    return None if length < 1e-12 else (v[0] / length, v[1] / length)


def _end_tangent(pts: Sequence[Point2]) -> Point2 | None:
    for k in range(len(pts) - 1, 0, -1):
        t = _unit((pts[-1][0] - pts[k - 1][0], pts[-1][1] - pts[k - 1][1]))
        if t is not None:
            return t
    return None


def _start_tangent(pts: Sequence[Point2]) -> Point2 | None:
    for k in range(1, len(pts)):
        t = _unit((pts[k][0] - pts[0][0], pts[k][1] - pts[0][1]))
        if t is not None:
            return t
    return None


def _outward(t: Point2) -> Point2:
    return (t[1], -t[0])  # right of the direction of travel: outside of a counter-clockwise ring


def _corner_wedge(before: Sequence[Point2], after: Sequence[Point2], a1: float, a2: float,
                  mitre_limit: float) -> Polygon | None:
    t1, t2 = _end_tangent(before), _start_tangent(after)
    if t1 is None or t2 is None or max(a1, a2) <= 0:
        return None
    turn = t1[0] * t2[1] - t1[1] * t2[0]
    if turn <= 1e-9:  # straight on, or turning outwards: the bands overlap already
        return None
    corner = before[-1]
    n1, n2 = _outward(t1), _outward(t2)
    p1, p2 = _offset(corner, n1, a1), _offset(corner, n2, a2)
    limit = mitre_limit * max(a1, a2)
    mitre = _meet(p1, t1, p2, t2)
    if mitre is not None and _ahead(mitre, p1, t1) and _ahead(p2, mitre, t2) and math.dist(mitre, corner) <= limit:
        return _polygon([corner, p1, mitre, p2])
    # Unequal allowances at a shallow turn (their offset lines meet far off, or behind) or a sharp
    # corner: the smaller allowance steps out along its edge's normal to the larger, and the two
    # equal offsets meet at their mitre, clipped square across the bisector beyond the limit.
    wide = max(a1, a2)
    q1, q2 = _offset(corner, n1, wide), _offset(corner, n2, wide)
    equal = _meet(q1, t1, q2, t2)
    if equal is not None and math.dist(equal, corner) <= limit:
        return _polygon([corner, p1, q1, equal, q2, p2])
    bisector = _unit((n1[0] + n2[0], n1[1] + n2[1])) or n1
    c1 = _along_to(q1, t1, corner, bisector, limit)
    c2 = _along_to(q2, (-t2[0], -t2[1]), corner, bisector, limit)
    return _polygon([corner, p1, q1, c1, c2, q2, p2])


def _offset(point: Point2, normal: Point2, distance: float) -> Point2:
    return (point[0] + distance * normal[0], point[1] + distance * normal[1])


def _ahead(point: Point2, origin: Point2, direction: Point2) -> bool:
    """Whether ``point`` lies on the ray from ``origin`` along ``direction`` (not behind it)."""
    return (point[0] - origin[0]) * direction[0] + (point[1] - origin[1]) * direction[1] >= -1e-9


def _meet(p1: Point2, t1: Point2, p2: Point2, t2: Point2) -> Point2 | None:
    """Where the line through p1 along t1 meets the line through p2 along t2."""
    det = t1[0] * t2[1] - t1[1] * t2[0]
    if abs(det) < 1e-12:
        return None
    s = ((p2[0] - p1[0]) * t2[1] - (p2[1] - p1[1]) * t2[0]) / det
    return (p1[0] + s * t1[0], p1[1] + s * t1[1])


def _along_to(p: Point2, t: Point2, corner: Point2, bisector: Point2, distance: float) -> Point2:
    """The point p + s t whose projection on the bisector from ``corner`` is ``distance``
    (s >= 0): where the offset line meets the clip line square across the bisector."""
    along = t[0] * bisector[0] + t[1] * bisector[1]
    height = (p[0] - corner[0]) * bisector[0] + (p[1] - corner[1]) * bisector[1]
    s = max(0.0, (distance - height) / along) if along > 1e-12 else 0.0
    return (p[0] + s * t[0], p[1] + s * t[1])


def _polygon(points: list[Point2]) -> Polygon | None:
    polygon = Polygon(points)
    if not polygon.is_valid:
        polygon = _largest(shapely.make_valid(polygon))
    return polygon if polygon is not None and polygon.area > 1e-10 else None
