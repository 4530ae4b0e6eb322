"""Flat layout of a pattern's panels on one sheet, shared by the SVG and DXF emitters.

Panels are drawn in their own frame (x right, y up, cm), unrotated, packed into shelves:
tallest first (ties by name), left to right until the shelf is full, then the next shelf
below. The shelf width is the larger of the widest panel and 1.6 x the square root of
the panels' total bounding-box area, so that sheets come out roughly landscape.

The packing is decided on the bounding boxes rounded to a grid (1/``GRID_STEPS_PER_CM``
cm) and done in whole grid steps (integers), so that panels equal in exact arithmetic (a
front and a back sleeve) tie exactly and are ordered by name: a last-bit difference in the
geometry (another numpy, BLAS or libm) can neither reorder them nor start a shelf earlier.
Offsets are whole grid steps too.

Sheet coordinates are y-up with the sheet's top-left corner at (0, 0) (shelves go to
negative y); the SVG emitter negates y, the DXF emitter uses them as they are.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from d2gc.runtime import geometry
from d2gc.pattern.ir import Edge, Panel, Pattern

MARGIN_CM = 2.0
GAP_CM = 4.0
#: The layout's grid (steps per cm): bounding boxes are rounded to it before any packing decision.
GRID_STEPS_PER_CM = 1000
#: Points per curved edge when measuring a panel's extent.
EXTENT_SAMPLES = 32

Point2 = tuple[float, float]


@dataclass(frozen=True)
class Placement:
    """Where a panel goes: sheet point = panel point + offset."""

    panel: Panel
    offset: Point2
    bbox: tuple[float, float, float, float]  # panel frame: min_x, min_y, max_x, max_y

    def to_sheet(self, point: Point2) -> Point2:
        return (point[0] + self.offset[0], point[1] + self.offset[1])

    @property
    def centre(self) -> Point2:
        x0, y0, x1, y1 = self.bbox
        return self.to_sheet(((x0 + x1) / 2, (y0 + y1) / 2))

    @property
    def size(self) -> Point2:
        x0, y0, x1, y1 = self.bbox
        return (x1 - x0, y1 - y0)


@dataclass(frozen=True)
class Sheet:
    placements: tuple[Placement, ...]  # in IR panel order
    width: float
    height: float


def edge_ends(panel: Panel, edge: Edge) -> tuple[Point2, Point2]:
    return panel.vertices[edge.start], panel.vertices[edge.end]


def drawable(panel: Panel) -> bool:
    """Whether every edge can be evaluated (an invalid pattern may be drawn with allow_invalid)."""
    n = len(panel.vertices)
    if not all(math.isfinite(c) for v in panel.vertices for c in v):
        return False
    return all(0 <= e.start < n and 0 <= e.end < n for e in panel.edges)


def outline_points(panel: Panel, samples: int = EXTENT_SAMPLES) -> list[Point2]:
    """The panel's outline sampled along the true curves (panel frame)."""
    points: list[Point2] = list(panel.vertices)
    if not drawable(panel):
        return [v for v in points if all(math.isfinite(c) for c in v)]
    for edge in panel.edges:
        if edge.curvature is not None:
            try:
                points += geometry.sample_edge(*edge_ends(panel, edge), edge.curvature, samples)
            except (geometry.GeometryError, ValueError, ZeroDivisionError):
                continue  # invalid curve: its end points still count
    return points


def _bbox(panel: Panel) -> tuple[float, float, float, float]:
    points = [p for p in outline_points(panel) if math.isfinite(p[0]) and math.isfinite(p[1])] or [(0.0, 0.0)]
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    return (min(xs), min(ys), max(xs), max(ys))


def _grid_steps(value: float) -> int:
    return round(value * GRID_STEPS_PER_CM)


def _grid_box(box: tuple[float, float, float, float]) -> tuple[int, int, int, int]:
    return tuple(_grid_steps(v) for v in box)


def layout(pattern: Pattern) -> Sheet:
    boxes = {id(p): _bbox(p) for p in pattern.panels}
    grid = {key: _grid_box(box) for key, box in boxes.items()}
    order = sorted(pattern.panels, key=lambda p: (-(grid[id(p)][3] - grid[id(p)][1]), p.name))
    widths = [grid[id(p)][2] - grid[id(p)][0] for p in order]
    area = sum(w * (grid[id(p)][3] - grid[id(p)][1]) for w, p in zip(widths, order))
    shelf_width = max([math.ceil(1.6 * math.sqrt(area))] + widths)
    margin, gap = _grid_steps(MARGIN_CM), _grid_steps(GAP_CM)
    offsets: dict[int, tuple[int, int]] = {}
    x, top, shelf_height, used_width = 0, 0, 0, 0
    for panel, width in zip(order, widths):
        x0, y0, x1, y1 = grid[id(panel)]
        if x > 0 and x + width > shelf_width:
            top -= shelf_height + gap
            x, shelf_height = 0, 0
        offsets[id(panel)] = (margin + x - x0, -margin + top - y1)
        used_width = max(used_width, x + width)
        x += width + gap
        shelf_height = max(shelf_height, y1 - y0)
    placements = tuple(Placement(p, _to_cm(offsets[id(p)]), boxes[id(p)]) for p in pattern.panels)
    height = -top + shelf_height + 2 * margin if pattern.panels else 2 * margin
    return Sheet(placements, (used_width + 2 * margin) / GRID_STEPS_PER_CM, height / GRID_STEPS_PER_CM)


def _to_cm(steps: tuple[int, int]) -> Point2:
    return (steps[0] / GRID_STEPS_PER_CM, steps[1] / GRID_STEPS_PER_CM)


def edge_midpoint_frame(panel: Panel, edge: Edge) -> tuple[Point2, Point2]:
    """(midpoint, unit left normal) of an edge at its parameter midpoint (panel frame)."""
    start, end = edge_ends(panel, edge)
    mid = geometry.edge_point(start, end, edge.curvature, 0.5)
    try:
        tangent = geometry.edge_tangent(start, end, edge.curvature, 0.5)
    except geometry.GeometryError:
        tangent = (1.0, 0.0)
    return mid, geometry.perp(tangent)


def signed_area(panel: Panel) -> float:
    """Signed area of the sampled outline (positive: counter-clockwise in the panel frame)."""
    if not drawable(panel):
        return 0.0
    ring: list[Point2] = []
    for edge in panel.edges:
        start, end = edge_ends(panel, edge)
        n = 1 if edge.curvature is None else 16
        try:
            ring += geometry.sample_edge(start, end, edge.curvature, n)[:-1]
        except (geometry.GeometryError, ValueError, ZeroDivisionError):
            ring.append(start)
    return 0.5 * sum(geometry.cross(a, b) for a, b in zip(ring, ring[1:] + ring[:1]))


def inward_normal(panel: Panel, edge: Edge, area_sign: float) -> tuple[Point2, Point2]:
    """(midpoint, unit normal pointing into the panel) of an edge; ``area_sign`` is the sign
    of the panel's signed area (a counter-clockwise loop has its inside on the left)."""
    mid, left = edge_midpoint_frame(panel, edge)
    return mid, (left[0] * area_sign, left[1] * area_sign)


def stitch_numbers(pattern: Pattern) -> dict[tuple[str, int], list[int]]:
    """(panel, edge) -> the 1-based numbers of the stitches it is in (IR order)."""
    marks: dict[tuple[str, int], list[int]] = {}
    for number, stitch in enumerate(pattern.stitches, start=1):
        for ref in (stitch.a, stitch.b):
            marks.setdefault((ref.panel, ref.edge), []).append(number)
    return marks
