"""DXF drawing of a pattern for CAD and cutting tools (ezdxf, DXF R2010, units cm).

Each panel gets its own layer and its own block (both named ``PANEL_<name>``) holding the
outline in the panel's frame: straight edges as LINE, arcs as true ARC entities (centre,
radius, angles from the geometry kernel), quadratic and cubic Béziers as SPLINE entities of
degree 2 / 3 whose control points are exactly the Bézier's and whose knot vector is clamped
([0]*(d+1) + [1]*(d+1)), so the curve is the Bézier itself, not an approximation. The
panel's name and stitch numbers are TEXT. The blocks are inserted in model space at the
same shelf layout as the SVG.

Output is byte-stable: ezdxf's handles are allocated in a fixed order, and its header
timestamps and GUIDs are replaced by fixed values while writing. ezdxf writes every float in
full (``repr``), so each number handed to it is first rounded (:mod:`precision`: 1e-6 cm,
arc angles 1e-9°), arc centres and angles included, which the geometry kernel derives with libm.
"""

from __future__ import annotations

import contextlib
import io
import math
import re
from typing import Iterator

import ezdxf
import ezdxf.sections.classes
from ezdxf.enums import TextEntityAlignment

from d2gc.runtime import geometry
from d2gc.pattern.emit.layout import (Placement, drawable, edge_ends, inward_normal, layout, signed_area,
                                       stitch_numbers)
from d2gc.pattern.ir import Edge, Panel, Pattern
from d2gc.pattern.precision import ARC_DEGREE_PLACES, CM_PLACES, rounded

DXF_VERSION = "R2010"
_LAYER_FORBIDDEN = re.compile(r"[<>/\\\":;?*|=`,\s]")
STITCH_TEXT_CM = 1.2
STITCH_TEXT_INSET_CM = 2.0


@contextlib.contextmanager
def _fixed_metadata() -> Iterator[None]:
    # ezdxf stamps $TDCREATE/$TDUPDATE, $VERSIONGUID/$FINGERPRINTGUID and its own metadata
    # with the current time unless this option is set; it is global, so restore it after.
    previous = ezdxf.options.write_fixed_meta_data_for_testing
    ezdxf.options.write_fixed_meta_data_for_testing = True
    try:
        yield
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = previous


def build_document(pattern: Pattern, *, stitch_marks: bool = True) -> ezdxf.document.Drawing:
    """The ezdxf document of the pattern (exposed for audits and tests)."""
    doc = ezdxf.new(DXF_VERSION, setup=False, units=ezdxf.units.CM)
    doc.header["$MEASUREMENT"] = 1  # metric
    msp = doc.modelspace()
    names = _layer_names(pattern.panels)
    marks = stitch_numbers(pattern) if stitch_marks else {}
    for colour, placement in enumerate(layout(pattern).placements):
        name = names[id(placement.panel)]
        doc.layers.add(name, color=colour % 254 + 1)
        block = doc.blocks.new(name=name)
        _draw_panel(block, placement, name, marks)
        msp.add_blockref(name, _pt(placement.offset), dxfattribs={"layer": name})
    return doc


def render_dxf(pattern: Pattern, *, stitch_marks: bool = True) -> bytes:
    with _fixed_metadata():
        doc = build_document(pattern, stitch_marks=stitch_marks)
        _fix_class_order(doc)
        stream = io.StringIO()
        doc.write(stream)
    return stream.getvalue().encode("utf-8")


def _fix_class_order(doc) -> None:
    # ezdxf adds a CLASS entry for each entity type in use while writing, iterating over a
    # set (string-hash order, which changes between processes); adding them first, in
    # sorted order, fixes the CLASSES section. The required classes go first as ezdxf does.
    required = ezdxf.sections.classes.REQUIRED_CLASSES.get(doc.dxfversion, ezdxf.sections.classes.REQ_R2004)
    for name in [*required, *sorted(doc.entitydb.dxf_types_in_use())]:
        doc.classes.add_class(name)


def _layer_names(panels: tuple[Panel, ...]) -> dict[int, str]:
    """``PANEL_<name>`` with characters DXF forbids in table names replaced; unique."""
    names: dict[int, str] = {}
    taken: set[str] = set()
    for panel in panels:
        base = "PANEL_" + (_LAYER_FORBIDDEN.sub("_", panel.name) or "unnamed")
        name, k = base, 1
        while name.upper() in taken:  # DXF table names are case-insensitive
            k += 1
            name = f"{base}_{k}"
        taken.add(name.upper())
        names[id(panel)] = name
    return names


def _pt(point) -> tuple[float, ...]:
    return tuple(rounded(c, CM_PLACES) for c in point)


def _cm(value: float) -> float:
    return rounded(value, CM_PLACES)


def _draw_panel(block, placement: Placement, layer: str, marks: dict[tuple[str, int], list[int]]) -> None:
    panel = placement.panel
    if not drawable(panel):
        return
    attribs = {"layer": layer}
    for edge in panel.edges:
        try:
            _EDGE_WRITERS[edge.curvature.kind if edge.curvature else "line"](block, panel, edge, attribs)
        except (geometry.GeometryError, ValueError, ZeroDivisionError):
            start, end = edge_ends(panel, edge)  # unusable curve (allow_invalid): its chord
            block.add_line(_pt(start), _pt(end), dxfattribs=attribs)
    local = Placement(panel, (0.0, 0.0), placement.bbox)  # the block is drawn in the panel frame
    w, h = local.size
    height = _cm(min(5.0, max(1.0, 0.1 * min(w, h))))
    block.add_text(panel.name, height=height, dxfattribs=attribs).set_placement(
        _pt(local.centre), align=TextEntityAlignment.MIDDLE_CENTER)
    _draw_stitch_numbers(block, panel, attribs, marks)


def _draw_stitch_numbers(block, panel: Panel, attribs: dict, marks: dict[tuple[str, int], list[int]]) -> None:
    area_sign = 1.0 if signed_area(panel) >= 0 else -1.0
    for index, edge in enumerate(panel.edges):
        numbers = marks.get((panel.name, index))
        if not numbers:
            continue
        try:
            mid, inward = inward_normal(panel, edge, area_sign)
        except (geometry.GeometryError, ValueError, ZeroDivisionError):
            continue
        at = (mid[0] + inward[0] * STITCH_TEXT_INSET_CM, mid[1] + inward[1] * STITCH_TEXT_INSET_CM)
        text = ",".join(f"S{n}" for n in numbers)
        block.add_text(text, height=STITCH_TEXT_CM, dxfattribs=attribs).set_placement(
            _pt(at), align=TextEntityAlignment.MIDDLE_CENTER)


def _line(block, panel: Panel, edge: Edge, attribs: dict) -> None:
    start, end = edge_ends(panel, edge)
    block.add_line(_pt(start), _pt(end), dxfattribs=attribs)


def _arc(block, panel: Panel, edge: Edge, attribs: dict) -> None:
    start, end = edge_ends(panel, edge)
    centre, radius, start_angle, sweep = geometry.circle_geometry(start, end, *edge.curvature.params)
    # DXF arcs run counter-clockwise from start_angle to end_angle
    first = start_angle if sweep >= 0 else start_angle + sweep
    block.add_arc(_pt(centre), _cm(radius), _degrees(first), _degrees(first + abs(sweep)), dxfattribs=attribs)


def _degrees(angle_rad: float) -> float:
    """Radians to degrees in [0, 360), rounded (before and after the wrap, which may round)."""
    angle = rounded(rounded(math.degrees(angle_rad), ARC_DEGREE_PLACES) % 360.0, ARC_DEGREE_PLACES)
    return 0.0 if angle == 360.0 else angle


def _bezier(block, panel: Panel, edge: Edge, attribs: dict) -> None:
    start, end = edge_ends(panel, edge)
    controls = geometry.bezier_controls(start, end, edge.curvature)
    degree = len(controls) - 1
    knots = [0.0] * (degree + 1) + [1.0] * (degree + 1)
    block.add_open_spline([_pt(c) for c in controls], degree=degree, knots=knots, dxfattribs=attribs)


_EDGE_WRITERS = {"line": _line, "circle": _arc, "quadratic": _bezier, "cubic": _bezier}
