"""DXF-AAMA / ASTM D6673 pattern file of a pattern ready to cut (ezdxf): docs/print.md.

The layout pattern CAD systems (AccuMark, Lectra, Optitex, Valentina/Seamly2D) read: DXF R12,
one BLOCK per piece, inserted once in model space, drawn on the numbered layers of the
standard, in millimetres:

* ``1`` the piece boundary (the cutting line) as one closed POLYLINE, and the piece system
  text: ``Piece Name:``, ``Size:``, ``Quantity:``, ``Material:``;
* ``2`` turn points and ``3`` curve points of the boundary (POINT): the sewing line's corners
  and its curves' samples, so a reader can rebuild curves;
* ``4`` notches: a POINT on the boundary and a LINE (slit notch) pointing into the piece;
* ``7`` the grainline (LINE); ``13`` drill holes (POINT: dart points);
* ``8`` internal lines (LINE: gather marks); ``14`` the sew line, one closed POLYLINE;
* ``15`` annotation text (cut instructions, allowances);
* model space: the style system text on layer ``1`` (``Style Name:``, ``Units: METRIC``,
  ``Sample Size:``, ``Grading Rule Table:``, ``Author:``).

Coordinates are rounded to a micrometre (1e-3 mm) before ezdxf writes them, its header
metadata is fixed and the handles come in drawing order, so the bytes are stable.
"""

from __future__ import annotations

import contextlib
import io
import logging
import re
from typing import Iterator

import ezdxf

from d2gc import __version__
from d2gc.pattern.emit.dxf import _fixed_metadata
from d2gc.pattern.emit.drawing import GATHER_INSET_CM, allowance_text, gather_text, gather_ticks, notch_segment
from d2gc.pattern.pieces.plan import CutPlan, Piece

MM_PER_CM = 10.0
MM_PLACES = 3
TEXT_MM = 5.0
GAP_MM = 50.0
BOUNDARY, TURN, CURVE, NOTCH, GRAIN, INTERNAL, DRILL, SEW, ANNOTATION = (
    "1", "2", "3", "4", "7", "8", "13", "14", "15")
LAYERS = (BOUNDARY, TURN, CURVE, NOTCH, GRAIN, INTERNAL, DRILL, SEW, ANNOTATION)
_BLOCK_FORBIDDEN = re.compile(r"[^A-Za-z0-9_$-]")


def _mm(point) -> tuple[float, float]:
    return (round(point[0] * MM_PER_CM, MM_PLACES) + 0.0, round(point[1] * MM_PER_CM, MM_PLACES) + 0.0)


def block_names(plan: CutPlan) -> dict[str, str]:
    """piece name -> its BLOCK name: R12 table names (letters, digits, _ - $), unique."""
    names, taken = {}, set()
    for piece in plan.pieces:
        base = _BLOCK_FORBIDDEN.sub("_", piece.name) or "piece"
        name, k = base, 1
        while name.upper() in taken:
            k += 1
            name = f"{base}_{k}"
        taken.add(name.upper())
        names[piece.name] = name
    return names


def build_aama_document(plan: CutPlan) -> ezdxf.document.Drawing:
    with _quiet_ezdxf():  # ezdxf warns that R12 has no units header: AAMA says "Units: METRIC" (mm) in text
        doc = ezdxf.new("R12", setup=False)
    doc.header["$MEASUREMENT"] = 1
    for layer in LAYERS:
        doc.layers.add(layer)
    msp = doc.modelspace()
    _style_text(msp, plan)
    x = 0.0
    for piece, name in zip(plan.pieces, block_names(plan).values()):
        block = doc.blocks.new(name=name)
        _draw_piece(block, piece, plan)
        x0, y0, x1, _ = (v * MM_PER_CM for v in piece.bbox)
        msp.add_blockref(name, (round(x - x0, MM_PLACES), round(-y0, MM_PLACES)), dxfattribs={"layer": BOUNDARY})
        x += (x1 - x0) + GAP_MM
    return doc


def render_aama(plan: CutPlan) -> bytes:
    with _fixed_metadata():
        doc = build_aama_document(plan)
        stream = io.StringIO()
        doc.write(stream)
    return doc.encode(stream.getvalue())  # the file's code page (ANSI_1252); other characters as \U+XXXX


@contextlib.contextmanager
def _quiet_ezdxf() -> Iterator[None]:
    logger = logging.getLogger("ezdxf")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)


def _style_text(msp, plan: CutPlan) -> None:
    lines = [f"Style Name: {plan.pattern}", "Units: METRIC", f"Sample Size: {plan.size}",
             "Grading Rule Table: none", f"Author: d2gc {__version__}"]
    for k, text in enumerate(lines):
        msp.add_text(text, height=TEXT_MM, dxfattribs={"layer": BOUNDARY, "insert": (0.0, -(k + 2) * 2 * TEXT_MM)})


def _draw_piece(block, piece: Piece, plan: CutPlan) -> None:
    block.add_polyline2d([_mm(p) for p in piece.cutting], close=True, dxfattribs={"layer": BOUNDARY})
    if piece.edges:
        block.add_polyline2d([_mm(p) for p in piece.sewing], close=True, dxfattribs={"layer": SEW})
    for edge in piece.edges:  # each edge starts at a corner; a curve's samples follow
        block.add_point(_mm(edge.points[0]), dxfattribs={"layer": TURN})
        for p in edge.points[1:-1]:
            block.add_point(_mm(p), dxfattribs={"layer": CURVE})
    for notch in piece.notches:
        start, end = notch_segment(notch)
        if not notch.on_cut:  # not on the boundary (a bridged slit): a drawn mark, not a notch
            block.add_line(_mm(start), _mm(end), dxfattribs={"layer": INTERNAL})
            continue
        block.add_point(_mm(start), dxfattribs={"layer": NOTCH})
        if start != end:
            block.add_line(_mm(start), _mm(end), dxfattribs={"layer": NOTCH})
    if piece.grainline is not None:
        block.add_line(*(_mm(p) for p in piece.grainline), dxfattribs={"layer": GRAIN})
    for dart in piece.darts:
        block.add_point(_mm(dart.apex), dxfattribs={"layer": DRILL})
    for mark in piece.gathers:
        if mark.kind == "gather":
            for a, b in gather_ticks(mark.points, 1.0, GATHER_INSET_CM):
                block.add_line(_mm(a), _mm(b), dxfattribs={"layer": INTERNAL})
        mid = mark.points[len(mark.points) // 2]
        block.add_text(gather_text(mark), height=TEXT_MM * 0.6, dxfattribs={"layer": ANNOTATION, "insert": _mm(mid)})
    _piece_text(block, piece, plan)


def _piece_text(block, piece: Piece, plan: CutPlan) -> None:
    x0, y0, x1, y1 = (v * MM_PER_CM for v in piece.bbox)
    at = ((x0 + x1) / 2 - 20 * TEXT_MM, (y0 + y1) / 2)
    system = [f"Piece Name: {piece.name}", f"Size: {plan.size_code}",
              f"Quantity: {piece.cut.count}", "Material: fabric"]
    notes = [piece.cut_text + (f" (with {piece.cut.twin})" if piece.cut.twin else ""), allowance_text(piece)]
    for k, text in enumerate(system):
        block.add_text(text, height=TEXT_MM, dxfattribs={"layer": BOUNDARY,
                                                          "insert": _mm_round((at[0], at[1] - k * 2 * TEXT_MM))})
    for k, text in enumerate(notes, start=len(system)):
        block.add_text(text, height=TEXT_MM, dxfattribs={"layer": ANNOTATION,
                                                          "insert": _mm_round((at[0], at[1] - k * 2 * TEXT_MM))})


def _mm_round(point) -> tuple[float, float]:
    return (round(point[0], MM_PLACES) + 0.0, round(point[1], MM_PLACES) + 0.0)
