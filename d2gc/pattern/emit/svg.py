"""SVG drawing of a pattern: every panel flat, at true scale (1 user unit = 1 cm).

Panels are laid out without overlap by :mod:`layout`, drawn in GarmentCode's colours
(bottoms.md §10.5) with their names, optional edge labels, and stitch marks:
stitch k puts a tick across the middle of each of its two edges and the number k inside
the panel next to it, in the same colour, so matching edges are easy to find. SVG's y axis
points down, so y is negated and an arc's sweep flag is ``not right``. Every number is
written to 1e-4 cm (:func:`num`), from the pattern at the emitters' precision
(:mod:`precision`) placed on the layout's grid, so the bytes do not depend on the machine.
"""

from __future__ import annotations

import io
import re

import svgwrite

from d2gc.runtime import geometry
from d2gc.pattern.emit.layout import (Placement, drawable, edge_ends, inward_normal, layout, stitch_numbers,
                                       signed_area)
from d2gc.pattern.ir import Edge, Pattern

PANEL_FILL = "rgb(227,175,186)"
PANEL_STROKE = "rgb(51,51,51)"
TEXT_FILL = "rgb(31,31,31)"
LABEL_FILL = "rgb(44,131,68)"
STITCH_COLOURS = ("rgb(31,119,180)", "rgb(214,39,40)", "rgb(44,160,44)", "rgb(148,103,189)",
                  "rgb(255,127,14)", "rgb(23,190,207)", "rgb(140,86,75)", "rgb(227,119,194)")
TICK_HALF_CM = 0.8
STITCH_TEXT_CM = 1.6
STITCH_TEXT_INSET_CM = 2.2


def num(value: float) -> str:
    """Coordinates to 1e-4 cm, without trailing zeros (and never ``-0``)."""
    text = f"{value:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _svg(point: tuple[float, float]) -> tuple[str, str]:
    return num(point[0]), num(-point[1])


def _xml_id(name: str) -> str:
    return "panel-" + re.sub(r"[^A-Za-z0-9_.-]", "_", name)


def render_svg(pattern: Pattern, *, edge_labels: bool = False, stitch_marks: bool = True,
               invalid: tuple[str, ...] = ()) -> bytes:
    """The plain drawing; ``invalid`` (the error codes of a pattern written with allow-invalid)
    adds a red mark saying it is not for cutting. The drawing ready to cut, with seam allowances
    and markings, is :func:`d2gc.pattern.emit.svg_marks.render_marked_svg`."""
    sheet = layout(pattern)
    drawing = svgwrite.Drawing(size=(f"{num(sheet.width)}cm", f"{num(sheet.height)}cm"),
                               viewBox=f"0 0 {num(sheet.width)} {num(sheet.height)}", profile="full", debug=False)
    marks = stitch_numbers(pattern) if stitch_marks else {}
    for placement in sheet.placements:
        drawing.add(_panel_group(drawing, placement, edge_labels, marks))
    if invalid:
        from d2gc.pattern.emit.svg_marks import invalid_mark

        drawing.add(invalid_mark(drawing, invalid, sheet.width, sheet.height))
    buffer = io.StringIO()
    drawing.write(buffer, pretty=True, indent=1)
    return buffer.getvalue().encode("utf-8")


def _panel_group(drawing: svgwrite.Drawing, placement: Placement, edge_labels: bool,
                 marks: dict[tuple[str, int], list[int]]):
    panel = placement.panel
    group = drawing.g(id=_xml_id(panel.name))
    if not drawable(panel) or not panel.edges:
        return group
    group.add(drawing.path(d=_path_data(placement), fill=PANEL_FILL, stroke=PANEL_STROKE, stroke_width="0.2"))
    w, h = placement.size
    x, y = _svg(placement.centre)
    # about 0.6 em per character: narrow panels get smaller names instead of overflowing
    size = max(0.6, min(6.0, 0.12 * min(w, h), 1.4 * w / max(len(panel.name), 1)))
    group.add(drawing.text(panel.name, x=[x], y=[y], font_size=num(size), fill=TEXT_FILL,
                           text_anchor="middle", dominant_baseline="middle", font_family="sans-serif"))
    area_sign = 1.0 if signed_area(panel) >= 0 else -1.0
    for index, edge in enumerate(panel.edges):
        try:
            if edge_labels:
                _add_edge_label(drawing, group, placement, index, edge, area_sign)
            for number in marks.get((panel.name, index), []):
                _add_stitch_mark(drawing, group, placement, edge, number, area_sign)
        except (geometry.GeometryError, ValueError, ZeroDivisionError):
            continue  # an invalid edge (allow_invalid) is drawn without its marks
    return group


def _path_data(placement: Placement) -> str:
    panel = placement.panel
    first = panel.vertices[panel.edges[0].start]
    parts = ["M {} {}".format(*_svg(placement.to_sheet(first)))]
    for edge in panel.edges:
        parts.append(_segment(placement, edge))
    parts.append("Z")
    return " ".join(parts)


def _segment(placement: Placement, edge: Edge) -> str:
    panel = placement.panel
    start, end = edge_ends(panel, edge)
    x, y = _svg(placement.to_sheet(end))
    curvature = edge.curvature
    if curvature is None:
        return f"L {x} {y}"
    if curvature.kind == "circle":
        radius, large_arc, right = curvature.params
        return f"A {num(radius)} {num(radius)} 0 {int(bool(large_arc))} {int(not right)} {x} {y}"
    controls = [_svg(placement.to_sheet(geometry.abs_point(start, end, p))) for p in curvature.params]
    command = "Q" if curvature.kind == "quadratic" else "C"
    return " ".join([command] + [f"{cx} {cy}" for cx, cy in controls] + [f"{x} {y}"])


def _add_edge_label(drawing, group, placement: Placement, index: int, edge: Edge, area_sign: float) -> None:
    mid, inward = inward_normal(placement.panel, edge, area_sign)
    text = f"{index}: {edge.label}" if edge.label else str(index)
    at = placement.to_sheet((mid[0] + inward[0] * 1.2, mid[1] + inward[1] * 1.2))
    x, y = _svg(at)
    group.add(drawing.text(text, x=[x], y=[y], font_size="1.2", fill=LABEL_FILL, text_anchor="middle",
                           dominant_baseline="middle", font_family="sans-serif"))


def _add_stitch_mark(drawing, group, placement: Placement, edge: Edge, number: int, area_sign: float) -> None:
    mid, inward = inward_normal(placement.panel, edge, area_sign)
    colour = STITCH_COLOURS[(number - 1) % len(STITCH_COLOURS)]
    a = placement.to_sheet((mid[0] - inward[0] * TICK_HALF_CM, mid[1] - inward[1] * TICK_HALF_CM))
    b = placement.to_sheet((mid[0] + inward[0] * TICK_HALF_CM, mid[1] + inward[1] * TICK_HALF_CM))
    group.add(drawing.line(start=_svg(a), end=_svg(b), stroke=colour, stroke_width="0.3"))
    inset = min(STITCH_TEXT_INSET_CM, 0.3 * min(placement.size))  # stay inside narrow bands
    at = placement.to_sheet((mid[0] + inward[0] * inset, mid[1] + inward[1] * inset))
    x, y = _svg(at)
    size = min(STITCH_TEXT_CM, 0.35 * min(placement.size))
    group.add(drawing.text(str(number), x=[x], y=[y], font_size=num(size), fill=colour,
                           text_anchor="middle", dominant_baseline="middle", font_family="sans-serif"))

