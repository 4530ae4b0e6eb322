"""The SVG of a pattern ready to cut: every piece at true scale (1 user unit = 1 cm, the
document sized in cm) with its cutting and sewing lines, notches and their seam numbers,
gather ticks, dart points, grainline and label, under a header with the pattern, the body,
the legend and a 10 cm test square. Pieces are nested on the sheet (:func:`nest_sheet`,
some turned a quarter). A pattern written with allow-invalid carries a red "INVALID" mark.
Numbers are written to 1e-4 cm, as the plain SVG's are."""

from __future__ import annotations

import io

import svgwrite

from d2gc.pattern.emit.drawing import (DART_RADIUS_CM, GATHER_INSET_CM, LEGEND, NOTCH_DEPTH_CM, gather_text,
                                       gather_ticks,
                                       grain_arrow, label_anchor, label_layout, label_lines, notch_label_point, notch_segment,
                                       LINE_PITCH, TITLE_SCALE)
from d2gc.pattern.pieces.plan import CutPlan
from d2gc.pattern.pieces.tiling import PlacedPiece, nest_sheet

HEADER_CM = 16.0
INK, GREY, BLUE, RED = "rgb(0,0,0)", "rgb(115,115,115)", "rgb(31,89,191)", "rgb(204,26,26)"
FONT = "sans-serif"


def num(value: float) -> str:
    text = f"{value:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def render_marked_svg(plan: CutPlan) -> bytes:
    placements, width, height = nest_sheet(plan)
    width = max(width, 60.0)
    total = height + HEADER_CM
    drawing = svgwrite.Drawing(size=(f"{num(width)}cm", f"{num(total)}cm"), viewBox=f"0 0 {num(width)} {num(total)}",
                               profile="full", debug=False)
    flip = _Flip(total)
    drawing.add(_header(drawing, plan))
    for placed in placements:
        drawing.add(_piece(drawing, placed, plan, flip))
    if plan.invalid:
        drawing.add(invalid_mark(drawing, plan.invalid, width, total))
    buffer = io.StringIO()
    drawing.write(buffer, pretty=True, indent=1)
    return buffer.getvalue().encode("utf-8")


class _Flip:
    """Sheet (y up, origin bottom-left) to SVG (y down) coordinates."""

    def __init__(self, height: float):
        self.height = height

    def __call__(self, p) -> tuple[str, str]:
        return num(p[0]), num(self.height - p[1])


def _points(flip: _Flip, points) -> list[tuple[str, str]]:
    return [flip(p) for p in points]


def _path(points, closed: bool) -> str:
    parts = [f"M {points[0][0]} {points[0][1]}"] + [f"L {x} {y}" for x, y in points[1:]]
    return " ".join(parts + (["Z"] if closed else []))


def _text(drawing, text: str, x: float, y: float, size: float, fill: str = INK, weight: str = "normal",
          anchor: str = "start"):
    return drawing.text(text, x=[num(x)], y=[num(y)], font_size=num(size), fill=fill, font_family=FONT,
                        font_weight=weight, text_anchor=anchor)


def _header(drawing, plan: CutPlan):
    group = drawing.g(id="header")
    group.add(_text(drawing, plan.pattern, 2.0, 2.5, 1.4, weight="bold"))
    group.add(_text(drawing, plan.size, 2.0, 3.8, 0.6))
    group.add(drawing.rect(insert=("2", "5"), size=("10", "10"), fill="rgb(51,51,51)", id="test-square"))
    group.add(_text(drawing, "10 cm test square", 7.0, 10.2, 0.7, fill="rgb(255,255,255)", anchor="middle"))
    for k, (kind, meaning) in enumerate(LEGEND[:6]):
        y = 5.5 + k * 1.6
        group.add(_legend_symbol(drawing, kind, 14.0, y))
        group.add(_text(drawing, meaning, 17.0, y + 0.25, 0.6))
    return group


def _legend_symbol(drawing, kind: str, x: float, y: float):
    group = drawing.g()
    line = [(num(x), num(y)), (num(x + 2.4), num(y))]
    if kind in ("cutting", "notch"):
        group.add(drawing.path(d=_path(line, False), stroke=INK, stroke_width="0.06", fill="none"))
        if kind == "notch":
            group.add(drawing.line(start=(num(x + 1.2), num(y)), end=(num(x + 1.2), num(y + NOTCH_DEPTH_CM)),
                                   stroke=INK, stroke_width="0.06"))
    elif kind == "sewing":
        group.add(drawing.path(d=_path(line, False), stroke=GREY, stroke_width="0.04", fill="none",
                               stroke_dasharray="0.4 0.2"))
    elif kind == "grainline":
        for part in grain_arrow(((x, y), (x + 2.4, y))):
            group.add(drawing.path(d=_path([(num(a), num(b)) for a, b in part], False), stroke=INK,
                                   stroke_width="0.05", fill="none"))
    elif kind == "gather":
        for a, b in gather_ticks([(x, y), (x + 2.4, y)], 0.8, 0.0):
            group.add(drawing.line(start=(num(a[0]), num(2 * y - a[1])), end=(num(b[0]), num(2 * y - b[1])),
                                   stroke=BLUE, stroke_width="0.05"))
    elif kind == "dart":
        group.add(drawing.circle(center=(num(x + 1.2), num(y)), r=num(DART_RADIUS_CM), stroke=RED,
                                 stroke_width="0.05", fill="none"))
    return group


def _piece(drawing, placed: PlacedPiece, plan: CutPlan, flip: _Flip):
    piece = placed.piece
    group = drawing.g(id="piece-" + "".join(c if c.isalnum() or c in "_-." else "_" for c in piece.name))
    to = placed.to_sheet
    if len(piece.cutting) >= 3:
        group.add(drawing.path(d=_path(_points(flip, [to(p) for p in piece.cutting]), True), stroke=INK,
                               stroke_width="0.06", fill="rgb(250,246,240)", **{"class": "cutting-line"}))
    if piece.edges:
        group.add(drawing.path(d=_path(_points(flip, [to(p) for p in piece.sewing]), True), stroke=GREY,
                               stroke_width="0.04", fill="none", stroke_dasharray="0.4 0.2",
                               **{"class": "sewing-line"}))
    for notch in piece.notches:
        a, b = notch_segment(notch)
        group.add(drawing.line(start=flip(to(a)), end=flip(to(b)), stroke=INK, stroke_width="0.06",
                               **{"class": "notch"}))
        x, y = flip(to(notch_label_point(notch)))
        group.add(drawing.text(str(notch.stitch), x=[x], y=[y], font_size="0.5", fill=INK, font_family=FONT,
                               text_anchor="middle", dominant_baseline="middle"))
    for mark in piece.gathers:
        if mark.kind == "gather":
            for a, b in gather_ticks([to(p) for p in mark.points], 1.0, GATHER_INSET_CM):
                group.add(drawing.line(start=flip(a), end=flip(b), stroke=BLUE, stroke_width="0.05",
                                       **{"class": "gather"}))
        mid = mark.points[len(mark.points) // 2]
        x, y = flip(to(_towards(mid, label_anchor(piece), 1.6)))
        group.add(drawing.text(gather_text(mark), x=[x], y=[y], font_size="0.5", fill=BLUE, font_family=FONT,
                               text_anchor="middle", dominant_baseline="middle", **{"class": mark.kind}))
    for dart in piece.darts:
        group.add(drawing.circle(center=flip(to(dart.apex)), r=num(DART_RADIUS_CM), stroke=RED, stroke_width="0.05",
                                 fill="none", **{"class": "dart-point"}))
    if piece.grainline is not None:
        for part in grain_arrow(tuple(to(p) for p in piece.grainline)):
            group.add(drawing.path(d=_path(_points(flip, part), False), stroke=INK, stroke_width="0.05", fill="none",
                                   **{"class": "grainline"}))
    group.add(_label(drawing, placed, plan, flip))
    return group


def _label(drawing, placed: PlacedPiece, plan: CutPlan, flip: _Flip):
    piece = placed.piece
    lines = label_lines(piece, plan)
    x0, y0, x1, y1 = placed.box
    size, upright = label_layout(x1 - x0, y1 - y0, lines)
    x, y = placed.to_sheet(label_anchor(piece))
    cx, cy = flip((x, y))
    group = drawing.g(**{"class": "label"}, **({} if upright else {"transform": f"rotate(-90 {cx} {cy})"}))
    top = y + (len(lines) - 1) * size * LINE_PITCH / 2
    for k, line in enumerate(lines):
        sx, sy = flip((x, top - k * size * LINE_PITCH))
        group.add(drawing.text(line, x=[sx], y=[sy], font_size=num(size * (TITLE_SCALE if k == 0 else 1.0)), fill=INK,
                               font_family=FONT, font_weight="bold" if k == 0 else "normal", text_anchor="middle",
                               dominant_baseline="middle"))
    return group


def _towards(p, q, distance: float):
    dx, dy = q[0] - p[0], q[1] - p[1]
    d = (dx * dx + dy * dy) ** 0.5
    if d < 1e-9:
        return p
    return (p[0] + distance * dx / d, p[1] + distance * dy / d)


def invalid_mark(drawing, codes, width: float, height: float):
    """A red mark across the drawing: the pattern failed validation (written with allow-invalid)."""
    group = drawing.g(id="invalid-mark")
    size = max(2.0, min(12.0, width / 10))
    group.add(drawing.text("INVALID PATTERN", x=[num(width / 2)], y=[num(height / 2)], font_size=num(size), fill=RED,
                           fill_opacity="0.5", font_family=FONT, font_weight="bold", text_anchor="middle"))
    group.add(drawing.text("not for cutting: " + ", ".join(codes), x=[num(width / 2)], y=[num(height / 2 + size)],
                           font_size=num(size / 3), fill=RED, font_family=FONT, text_anchor="middle"))
    return group
