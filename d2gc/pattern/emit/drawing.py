"""Marks of a piece ready to cut, as plain polylines and text in the piece's frame (cm):
shared by the PDF and the SVG so that both draw the same notches, gather ticks, grainline
arrows and labels. Rings are counter-clockwise, so a piece's inside is on the left of its
edges' direction of travel."""

from __future__ import annotations

import math

from shapely.ops import polylabel

from d2gc.pattern.pieces.allowance import ring_polygon
from d2gc.pattern.pieces.plan import HEM, CutPlan, GatherMark, Notch, Piece, Point2

NOTCH_DEPTH_CM = 0.6        # a notch is cut this deep from the cutting line (never past the sewing line)
GATHER_INSET_CM = 0.4       # gather ticks start this far inside the sewing line ...
GATHER_TICK_CM = 0.6        # ... and are this long
DART_RADIUS_CM = 0.3
ARROW_CM = 0.8

#: (mark, what it means): the legend every output with markings carries.
LEGEND = (
    ("cutting", "cutting line (cut here)"),
    ("sewing", "sewing line (seam allowance between the two)"),
    ("notch", "notch: match with the notch of the same seam number"),
    ("grainline", "grainline: parallel to the fabric's selvedge"),
    ("gather", "gather to the length written beside it (\"ease\": no ticks)"),
    ("dart", "dart point: sew the dart legs to here"),
    ("align", "alignment mark: lay the pages over each other here"),
    ("overlap", "overlap: trim one page along it, tape over the next"),
)


def notch_segment(notch: Notch) -> tuple[Point2, Point2]:
    """From the notch's point on the cutting line towards the sewing line, NOTCH_DEPTH_CM deep
    (or to the sewing line when the allowance is smaller); across the sewing line where the
    cutting line does not pass the notch."""
    (cx, cy), (sx, sy) = notch.cutting, notch.sewing
    d = math.hypot(cx - sx, cy - sy)
    if d < 1e-9:  # no allowance: the notch is a point of the cutting line
        return (notch.cutting, notch.cutting)
    if not notch.on_cut:  # the cut bridges this stretch: a tick across the sewing line
        ux, uy = (cx - sx) / d, (cy - sy) / d
        half = NOTCH_DEPTH_CM / 2
        return ((sx + half * ux, sy + half * uy), (sx - half * ux, sy - half * uy))
    k = min(1.0, NOTCH_DEPTH_CM / d)
    return (notch.cutting, (cx + k * (sx - cx), cy + k * (sy - cy)))


def notch_label_point(notch: Notch, inset: float = 0.7) -> Point2:
    """Where a notch's seam number goes: ``inset`` inside the sewing line, in line with the notch."""
    (cx, cy), (sx, sy) = notch.cutting, notch.sewing
    d = math.hypot(sx - cx, sy - cy)
    if d < 1e-9:
        return notch.sewing
    return (sx + inset * (sx - cx) / d, sy + inset * (sy - cy) / d)


def gather_ticks(points, spacing: float, inset: float) -> list[list[Point2]]:
    """Short ticks every ``spacing`` cm along a polyline, on its left (the piece's inside)."""
    ticks, carried = [], spacing / 2
    for a, b in zip(points, points[1:]):
        length = math.dist(a, b)
        if length < 1e-12:
            continue
        t = ((b[0] - a[0]) / length, (b[1] - a[1]) / length)
        left = (-t[1], t[0])
        s = carried
        while s <= length:
            p = (a[0] + s * t[0], a[1] + s * t[1])
            start = (p[0] + inset * left[0], p[1] + inset * left[1])
            end = (start[0] + GATHER_TICK_CM * left[0], start[1] + GATHER_TICK_CM * left[1])
            ticks.append([start, end])
            s += spacing
        carried = s - length
    return ticks


def gather_text(mark: GatherMark) -> str:
    if mark.kind == "gather":
        return f"gather to {mark.to_cm:.1f} cm"
    return f"ease {mark.from_cm - mark.to_cm:.1f} cm in (to {mark.to_cm:.1f} cm)"


def grain_arrow(line: tuple[Point2, Point2]) -> list[list[Point2]]:
    """A line with an arrowhead at both ends."""
    (x0, y0), (x1, y1) = line
    length = math.hypot(x1 - x0, y1 - y0)
    if length < 1e-9:
        return []
    ux, uy = (x1 - x0) / length, (y1 - y0) / length
    head = min(ARROW_CM, length / 4)

    def barbs(x: float, y: float, sx: float, sy: float) -> list[Point2]:
        return [(x - head * sx + 0.5 * head * -sy, y - head * sy + 0.5 * head * sx), (x, y),
                (x - head * sx - 0.5 * head * -sy, y - head * sy - 0.5 * head * sx)]

    return [[(x0, y0), (x1, y1)], barbs(x1, y1, ux, uy), barbs(x0, y0, -ux, -uy)]


def allowance_text(piece: Piece) -> str:
    seam = sorted({e.allowance for e in piece.edges if e.kind != HEM})
    hem = sorted({e.allowance for e in piece.edges if e.kind == HEM})
    text = "seam allowance " + "/".join(f"{v:g}" for v in seam) + " cm" if seam else "no seam allowance"
    return text + (", hem " + "/".join(f"{v:g}" for v in hem) + " cm" if hem else "")


def label_lines(piece: Piece, plan: CutPlan) -> list[str]:
    name = piece.name + (f" / {piece.cut.twin}" if piece.cut.twin else "")
    lines = [name, plan.pattern, plan.size_code, piece.cut_text.upper(), allowance_text(piece)]
    return lines + (["CHECK: the sewing line crosses itself"] if piece.crossed else [])


#: text width per character, in text heights (sans-serif, mixed case)
CHAR_WIDTH = 0.6
LABEL_MIN_CM, LABEL_MAX_CM = 0.25, 0.7   # 7 pt at the least: readable when printed at 1:1
TITLE_SCALE, LINE_PITCH = 1.4, 1.3


def label_layout(width: float, height: float, lines: list[str]) -> tuple[float, bool]:
    """(text height in cm, whether the label reads across) for a label of ``lines`` in a piece
    whose box on the sheet is ``width`` x ``height``: the larger text of the two ways, so that a
    narrow piece gets its label along its length instead of a label wider than itself."""
    def fit(across: float, along: float) -> float:
        widest = max(len(lines[0]) * TITLE_SCALE, *(len(line) for line in lines[1:])) * CHAR_WIDTH
        tall = (len(lines) + TITLE_SCALE) * LINE_PITCH
        return min(LABEL_MAX_CM, 0.85 * across / widest, 0.6 * along / tall)
    across, along = fit(width, height), fit(height, width)
    upright = across >= along or across >= LABEL_MAX_CM
    return max(LABEL_MIN_CM, across if upright else along), upright


def label_anchor(piece: Piece) -> Point2:
    """Where the label goes: the piece's centroid, or the point deepest inside it (its pole of
    inaccessibility) when the centroid is near an edge or outside (an L-shaped piece)."""
    if len(piece.sewing) < 3:
        return piece.sewing[0] if piece.sewing else (0.0, 0.0)
    polygon = ring_polygon(piece.sewing)
    x0, y0, x1, y1 = polygon.bounds
    pole = polylabel(polygon, tolerance=max(0.05, 0.01 * max(x1 - x0, y1 - y0)))
    # a long piece's pole may lie anywhere along its middle: its centroid, when nearly as deep inside
    centroid = polygon.centroid
    if polygon.contains(centroid) and polygon.exterior.distance(centroid) >= 0.8 * polygon.exterior.distance(pole):
        return (float(centroid.x), float(centroid.y))
    return (float(pole.x), float(pole.y))
