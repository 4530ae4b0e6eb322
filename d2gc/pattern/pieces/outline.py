"""A panel's sewing line: its edges sampled along the true curves, their lengths, frames
at a given arc length, and what each edge is (a seam, a dart leg, a hem, a free edge).

Arc lengths and points on an edge come from the geometry kernel (exact Bézier and arc
lengths), so a notch at 12.5 cm is at 12.5 cm of the true curve, not of a polyline.
"""

from __future__ import annotations

import math

from d2gc.runtime import geometry
from d2gc.pattern.ir import Edge, Panel, Pattern
from d2gc.pattern.pieces.plan import DART, FREE, HEM, SEAM, Point2

#: Sampling step of curved edges (cm): the polyline is within a few micrometres of the curve.
SAMPLE_STEP_CM = 0.25
MAX_SAMPLES = 400
#: A free edge is a hem when it lies this close (cm) to the piece's lowest point as worn ...
HEM_DROP_CM = 2.0
#: ... and runs mostly across: its height change as worn is at most this part of its length.
HEM_SLOPE = 0.5


def edge_ends(panel: Panel, edge: Edge) -> tuple[Point2, Point2]:
    return panel.vertices[edge.start], panel.vertices[edge.end]


def edge_length(panel: Panel, edge: Edge) -> float:
    return geometry.edge_length(*edge_ends(panel, edge), edge.curvature)


def sample(panel: Panel, edge: Edge) -> tuple[Point2, ...]:
    start, end = edge_ends(panel, edge)
    if edge.curvature is None:
        return (tuple(start), tuple(end))
    n = min(MAX_SAMPLES, max(8, math.ceil(edge_length(panel, edge) / SAMPLE_STEP_CM)))
    return geometry.sample_edge(start, end, edge.curvature, n, by_length=True)


def frame_at(panel: Panel, edge: Edge, arc_cm: float) -> tuple[Point2, Point2]:
    """(point, unit tangent) at ``arc_cm`` along the edge from its start."""
    start, end = edge_ends(panel, edge)
    t = geometry.edge_inverse_length(start, end, edge.curvature, arc_cm) if edge.curvature else (
        arc_cm / max(math.dist(start, end), 1e-12))
    t = min(1.0, max(0.0, t))
    return geometry.edge_point(start, end, edge.curvature, t), geometry.edge_tangent(start, end, edge.curvature, t)


def chained(panel: Panel) -> bool:
    """Whether the edges form one closed loop in order (every valid panel's do)."""
    n = len(panel.vertices)
    if not panel.edges or not all(0 <= e.start < n and 0 <= e.end < n for e in panel.edges):
        return False
    if not all(math.isfinite(c) for v in panel.vertices for c in v):
        return False
    return all(a.end == b.start for a, b in zip(panel.edges, panel.edges[1:] + panel.edges[:1]))


def self_dart_edges(pattern: Pattern) -> set[tuple[str, int]]:
    """Edges stitched to a neighbour edge of the same panel: the legs of a dart."""
    legs = set()
    for stitch in pattern.stitches:
        if stitch.a.panel != stitch.b.panel:
            continue
        panel = pattern.panel(stitch.a.panel)
        if adjacent(panel, stitch.a.edge, stitch.b.edge):
            legs |= {(stitch.a.panel, stitch.a.edge), (stitch.b.panel, stitch.b.edge)}
    return legs


def adjacent(panel: Panel, i: int, j: int) -> bool:
    n = len(panel.edges)
    return n > 0 and (abs(i - j) == 1 or abs(i - j) == n - 1)


def dart_apex(panel: Panel, i: int, j: int) -> int | None:
    """The vertex two adjacent dart legs share (the dart's point)."""
    a, b = panel.edges[i], panel.edges[j]
    shared = {a.start, a.end} & {b.start, b.end}
    return next(iter(shared)) if len(shared) == 1 else None


def edge_kinds(pattern: Pattern, panel: Panel) -> list[str]:
    stitched = {(ref.panel, ref.edge) for s in pattern.stitches for ref in (s.a, s.b)}
    darts = self_dart_edges(pattern)
    heights = _worn_heights(panel)
    lowest = min(y for pair in heights for y in pair) if heights else 0.0
    kinds = []
    for index, edge in enumerate(panel.edges):
        key = (panel.name, index)
        if key in darts:
            kinds.append(DART)
        elif key in stitched:
            kinds.append(SEAM)
        elif heights and _is_hem(panel, edge, heights[index], lowest):
            kinds.append(HEM)
        else:
            kinds.append(FREE)
    return kinds


def _worn_heights(panel: Panel) -> list[tuple[float, float]]:
    """Each edge's (lowest, highest) height in the panel's 3D placement (y up, cm)."""
    rotation = geometry.euler_xyz_to_matrix(*panel.rotation)
    out = []
    for edge in panel.edges:
        ys = [geometry.apply3(rotation, (p[0], p[1], 0.0))[1] + panel.translation[1] for p in sample(panel, edge)]
        out.append((min(ys), max(ys)))
    return out


def _is_hem(panel: Panel, edge: Edge, heights: tuple[float, float], lowest: float) -> bool:
    low, high = heights
    length = edge_length(panel, edge)
    return low - lowest <= HEM_DROP_CM and high - low <= HEM_SLOPE * length


#: GarmentCode's label of sleeve and cuff panels: their grain runs along the arm
ARM_LABEL = "arm"
#: the arm's angle below the horizontal (degrees) when the body gives none (GarmentCode's mean body)
DEFAULT_ARM_POSE_DEGREES = 45.0
#: below this (the panel lies almost flat, across the direction wanted) the panel's own y is the grain
MIN_GRAIN_PROJECTION = 0.2


def grain_direction(panel: Panel, arm_pose_degrees: float = DEFAULT_ARM_POSE_DEGREES) -> Point2:
    """The lengthwise grain in the panel's frame: the garment's vertical as worn (its 3D
    placement), or for arm panels the arm's length (the arm hangs ``arm_pose_degrees`` below
    the horizontal, away from the body's middle)."""
    rotation = geometry.euler_xyz_to_matrix(*panel.rotation)
    if panel.label == ARM_LABEL:
        side = 1.0 if panel.translation[0] >= 0 else -1.0
        angle = math.radians(arm_pose_degrees)
        along = (side * math.cos(angle), -math.sin(angle), 0.0)
    else:
        along = (0.0, -1.0, 0.0)
    local = tuple(sum(rotation[i][axis] * along[i] for i in range(3)) for axis in (0, 1))
    length = math.hypot(*local)
    if length < MIN_GRAIN_PROJECTION:
        return (0.0, 1.0)
    return (local[0] / length, local[1] / length)
