"""Printable PDF of a pattern ready to cut (reportlab; the ``print`` extra): docs/print.md.

Page 1 is the cover: the pattern, the body it was made for, a 10 cm test square to check
that the printer printed at 100 %, the legend of the marks and the cut list (continued on
more pages when long). Then the assembly map (the sheet in small, the pages as a grid with
their labels), then the tiles, row by row: each page prints one window of the sheet at true
scale, clipped to the printable area, with its label (row letter, column number), the
labels of its neighbours, the overlap bands drawn dashed and alignment marks (a circle with
a cross) in the bands that the neighbouring page prints at the same place.

All drawing is done in cm (the canvas scaled by 72 / 2.54) from the cut plan's numbers, and
the document is written with reportlab's ``invariant`` mode (no time, fixed ID), so the same
pattern gives the same bytes.
"""

from __future__ import annotations

import io
import math

from reportlab.lib.colors import Color
from reportlab.pdfgen import canvas as pdf_canvas

from d2gc.pattern.emit.drawing import (DART_RADIUS_CM, GATHER_INSET_CM, LEGEND, NOTCH_DEPTH_CM, gather_text,
                                       gather_ticks, grain_arrow, label_anchor, label_layout, label_lines, notch_label_point,
                                       notch_segment, LINE_PITCH, TITLE_SCALE)
from d2gc.pattern.pieces.allowance import ring_polygon
from d2gc.pattern.pieces.plan import CutPlan
from d2gc.pattern.pieces.tiling import PAPERS, PlacedPiece, Tile, TiledSheet, printed_tiles, row_label, tile_sheet

CM = 72.0 / 2.54
TEST_SQUARE_CM = 10.0
BLACK = Color(0, 0, 0)
GREY = Color(0.45, 0.45, 0.45)
LIGHT = Color(0.85, 0.85, 0.85)
RED = Color(0.8, 0.1, 0.1)
BLUE = Color(0.12, 0.35, 0.75)
SQUARE_FILL = Color(0.2, 0.2, 0.2)
FONT, BOLD = "Helvetica", "Helvetica-Bold"
ROW_CM = 0.55
LEGEND_PITCH_CM = 1.0


def render_pdf(plan: CutPlan, *, paper: str = "a4") -> bytes:
    sheet = tile_sheet(plan, PAPERS[paper])
    buffer = io.BytesIO()
    page = (sheet.paper.width * CM, (sheet.paper.height or max(sheet.height + 2 * sheet.paper.margin, 29.7)) * CM)
    canvas = pdf_canvas.Canvas(buffer, pagesize=page, invariant=1, pageCompression=1)
    canvas.setTitle(f"{plan.pattern}: pattern ready to cut")
    canvas.setCreator("d2gc")
    doc = _Doc(canvas, plan, sheet, page[0] / CM, page[1] / CM)
    doc.cover()
    doc.assembly_map()
    for number, tile in enumerate(doc.printed, start=1):
        doc.tile(tile, number)
    canvas.save()
    return buffer.getvalue()


class _Doc:
    """One PDF being drawn: page helpers in cm, y up from the page's bottom-left corner."""

    def __init__(self, canvas, plan: CutPlan, sheet: TiledSheet, width: float, height: float):
        self.c, self.plan, self.sheet, self.width, self.height = canvas, plan, sheet, width, height
        self.margin = sheet.paper.margin
        self.printed = printed_tiles(sheet)
        self.printed_labels = {t.label for t in self.printed}

    # --- pages ---------------------------------------------------------------------------

    def _begin(self) -> None:
        self.c.saveState()
        self.c.scale(CM, CM)
        if self.plan.invalid:
            self._invalid_mark()

    def _end(self) -> None:
        self.c.restoreState()
        self.c.showPage()

    def cover(self) -> None:
        self._begin()
        top = self.height - self.margin
        self._text(self.margin, top - 0.7, f"{self.plan.pattern}", 0.7, BOLD)
        self._text(self.margin, top - 1.3, self.plan.size, 0.3)
        self._text(self.margin, top - 1.8, f"{len(self.printed)} pattern pages on {self.sheet.paper.name} "
                   f"(a grid of {self.sheet.rows} rows x {self.sheet.columns} columns, blank ones not printed); "
                   "print at 100 % (actual size)", 0.3)
        square_top = top - 2.4
        self._test_square(self.margin, square_top - TEST_SQUARE_CM)
        legend_x = self.margin + TEST_SQUARE_CM + 1.0
        if legend_x + 6.0 > self.width - self.margin:  # narrow paper: the legend goes under the square
            y = self._legend(self.margin, square_top - TEST_SQUARE_CM - 1.2)
        else:
            y = min(self._legend(legend_x, square_top), square_top - TEST_SQUARE_CM - 1.0)
        self._cut_list(y - 0.6)
        self._end()

    def _test_square(self, x: float, y: float) -> None:
        self.c.setFillColor(SQUARE_FILL)
        self.c.rect(x, y, TEST_SQUARE_CM, TEST_SQUARE_CM, stroke=0, fill=1)
        self.c.setFillColor(Color(1, 1, 1))
        self.c.setFont(BOLD, 0.8)
        self.c.drawCentredString(x + TEST_SQUARE_CM / 2, y + TEST_SQUARE_CM / 2, "10 cm")
        self.c.setFont(FONT, 0.3)
        self.c.drawCentredString(x + TEST_SQUARE_CM / 2, y + TEST_SQUARE_CM / 2 - 0.8, "test square")
        self.c.drawCentredString(x + TEST_SQUARE_CM / 2, y + TEST_SQUARE_CM / 2 - 1.3,
                                 "measure it: 10 cm each side at 100 %")
        self.c.setFillColor(BLACK)

    def _legend(self, x: float, top: float) -> float:
        self._text(x, top - 0.5, "Legend", 0.4, BOLD)
        y = top - 1.2
        for kind, text in LEGEND:
            self._legend_symbol(kind, x, y)
            self._text(x + 2.0, y - 0.1, text, 0.28)
            y -= LEGEND_PITCH_CM
        return y

    def _legend_symbol(self, kind: str, x: float, y: float) -> None:
        c = self.c
        c.saveState()
        if kind == "cutting":
            self._stroke(BLACK, 0.03)
            c.line(x, y, x + 1.6, y)
        elif kind == "sewing":
            self._stroke(GREY, 0.015, dash=(0.3, 0.15))
            c.line(x, y, x + 1.6, y)
        elif kind == "notch":
            self._stroke(BLACK, 0.03)
            c.line(x, y, x + 1.6, y)
            c.line(x + 0.8, y, x + 0.8, y - NOTCH_DEPTH_CM)
        elif kind == "grainline":
            self._polylines(grain_arrow(((x, y), (x + 1.6, y))), BLACK, 0.02)
        elif kind == "gather":
            self._polylines(gather_ticks([(x, y - 0.3), (x + 1.6, y - 0.3)], 0.4, 0.0), BLUE, 0.02)
        elif kind == "dart":
            self._stroke(RED, 0.02)
            c.circle(x + 0.8, y, DART_RADIUS_CM, stroke=1, fill=0)
        elif kind == "align":
            c.translate(x + 0.8, y)
            c.scale(0.7, 0.7)
            self._align_mark(0.0, 0.0)
        elif kind == "overlap":
            self._stroke(GREY, 0.015, dash=(0.1, 0.1))
            c.line(x, y, x + 1.6, y)
        c.restoreState()

    def _cut_list(self, top: float) -> None:
        rows = self.plan.cut_list()
        y = self._cut_list_header(top)
        for row in rows:
            if y < self.margin + ROW_CM:
                self._end()
                self._begin()
                y = self._cut_list_header(self.height - self.margin)
            cells = (row["piece"] + (f" + {row['twin']}" if row["twin"] else ""), row["cut"],
                     _cm_list(row["seam_allowance_cm"]), _cm_list(row["hem_allowance_cm"]),
                     f"{row['notches']} notches" + (", gathered" if row["gathered_edges"] else "")
                     + (f", {row['darts']} darts" if row["darts"] else ""))
            self._row(y, cells, FONT)
            y -= ROW_CM

    def _cut_list_header(self, top: float) -> float:
        self._text(self.margin, top - 0.5, "Cut list", 0.4, BOLD)
        self._row(top - 1.2, ("piece", "cut", "seam allowance", "hem", "marks"), BOLD)
        self._stroke(BLACK, 0.01)
        self.c.line(self.margin, top - 1.35, self.width - self.margin, top - 1.35)
        return top - 1.2 - ROW_CM

    def _row(self, y: float, cells, font: str) -> None:
        usable = self.width - 2 * self.margin
        columns = (0.0, 0.36, 0.62, 0.76, 0.86) if usable > 30 else (0.0, 0.31, 0.53, 0.67, 0.75)
        size = 0.26 if usable < 30 else 0.32
        for share, cell in zip(columns, cells):
            self._text(self.margin + share * usable, y, str(cell), size, font)

    def assembly_map(self) -> None:
        self._begin()
        sheet = self.sheet
        top = self.height - self.margin
        self._text(self.margin, top - 0.6, "Assembly map", 0.5, BOLD)
        self._text(self.margin, top - 1.2, "Trim the dashed overlap of each page's right and bottom edge, lay it "
                   "over the next page, match the alignment marks, tape. Grey labels: blank, not printed.", 0.26)
        area_w, area_h = self.width - 2 * self.margin, top - 1.8 - self.margin
        scale = min(area_w / sheet.width, area_h / sheet.height)
        x0, y0 = self.margin, top - 1.8 - sheet.height * scale
        c = self.c
        c.saveState()
        c.translate(x0, y0)
        c.scale(scale, scale)
        for placed in sheet.placements:
            self._ring([placed.to_sheet(p) for p in placed.piece.cutting], BLACK, 0.03 / scale)
            size = max(0.22 / scale, min(3.0, 0.1 * min(placed.piece.bbox[2] - placed.piece.bbox[0],
                                                         placed.piece.bbox[3] - placed.piece.bbox[1])))
            cx, cy = _box_centre(placed.box)
            self._centred(cx, cy, placed.piece.name, size, FONT, GREY)
        for tile in sheet.tiles:
            wx0, wy0, wx1, wy1 = tile.window
            self._stroke(BLUE, 0.02 / scale)
            c.rect(wx0, wy0, wx1 - wx0, wy1 - wy0, stroke=1, fill=0)
            printed = tile.label in self.printed_labels
            self._centred((wx0 + wx1) / 2, (wy0 + wy1) / 2, tile.label if printed else f"({tile.label})",
                          min(0.9 / scale, 0.25 * (wx1 - wx0)), BOLD, BLUE if printed else LIGHT)
        c.restoreState()
        self._end()

    def tile(self, tile: Tile, number: int) -> None:
        self._begin()
        c, m = self.c, self.margin
        wx0, wy0, wx1, wy1 = tile.window
        cw, ch = wx1 - wx0, wy1 - wy0
        c.saveState()
        clip = c.beginPath()
        clip.rect(m, m, cw, ch)
        c.clipPath(clip, stroke=0, fill=0)
        c.translate(m - wx0, m - wy0)
        for placed in self.sheet.placements:
            if _overlaps(placed.box, tile.window):
                self._piece(placed)
        self._alignment_marks(tile)
        c.restoreState()
        self._page_frame(tile, cw, ch, number)
        self._end()

    # --- a piece at true scale ------------------------------------------------------------

    def _piece(self, placed: PlacedPiece) -> None:
        piece = placed.piece
        to = placed.to_sheet
        self._ring([to(p) for p in piece.cutting], BLACK, 0.03)
        self._ring([to(p) for p in piece.sewing], GREY, 0.015, dash=(0.3, 0.15))
        for notch in piece.notches:
            self._polylines([[to(p) for p in notch_segment(notch)]], BLACK, 0.03)
            self._centred(*to(notch_label_point(notch)), str(notch.stitch), 0.25, FONT, BLACK)
        for mark in piece.gathers:
            if mark.kind == "gather":
                self._polylines(gather_ticks([to(p) for p in mark.points], 1.0, GATHER_INSET_CM), BLUE, 0.02)
            mid = mark.points[len(mark.points) // 2]
            self._centred(*to(_towards(mid, _centroid(piece.sewing), 1.6)), gather_text(mark), 0.28, FONT, BLUE)
        for dart in piece.darts:
            self._stroke(RED, 0.02)
            self.c.circle(*to(dart.apex), DART_RADIUS_CM, stroke=1, fill=0)
        if piece.grainline is not None:
            self._polylines(grain_arrow(tuple(to(p) for p in piece.grainline)), BLACK, 0.025)
        self._piece_label(placed)

    def _piece_label(self, placed: PlacedPiece) -> None:
        piece = placed.piece
        lines = label_lines(piece, self.plan)
        x0, y0, x1, y1 = placed.box
        size, upright = label_layout(x1 - x0, y1 - y0, lines)
        x, y = placed.to_sheet(label_anchor(piece))
        self.c.saveState()
        self.c.translate(x, y)
        if not upright:
            self.c.rotate(90)
        top = (len(lines) - 1) * size * LINE_PITCH / 2
        for k, line in enumerate(lines):
            self._centred(0.0, top - k * size * LINE_PITCH, line, size * (TITLE_SCALE if k == 0 else 1.0),
                          BOLD if k == 0 else FONT, BLACK)
        self.c.restoreState()

    # --- page furniture -------------------------------------------------------------------

    def _alignment_marks(self, tile: Tile) -> None:
        """Marks at fixed sheet places inside the overlap bands: a page and its neighbour print
        each one at the same sheet point, so they line up when the pages are laid over."""
        overlap = self.sheet.paper.overlap
        wx0, wy0, wx1, wy1 = tile.window
        for x in (wx0 + overlap / 2, wx1 - overlap / 2):
            for share in (0.25, 0.75):
                self._align_mark(x, wy0 + share * (wy1 - wy0) if self._is_vertical_band_shared(tile, x) else None)
        for y in (wy0 + overlap / 2, wy1 - overlap / 2):
            for share in (0.25, 0.75):
                if self._is_horizontal_band_shared(tile, y):
                    self._align_mark(wx0 + share * (wx1 - wx0), y)

    def _is_vertical_band_shared(self, tile: Tile, x: float) -> bool:
        left = x < (tile.window[0] + tile.window[2]) / 2
        return (tile.column > 0) if left else (tile.column < self.sheet.columns - 1)

    def _is_horizontal_band_shared(self, tile: Tile, y: float) -> bool:
        bottom = y < (tile.window[1] + tile.window[3]) / 2
        return (tile.row < self.sheet.rows - 1) if bottom else (tile.row > 0)

    def _align_mark(self, x: float, y: float | None) -> None:
        if y is None:
            return
        c = self.c
        self._stroke(BLACK, 0.015)
        c.circle(x, y, 0.35, stroke=1, fill=0)
        c.line(x - 0.5, y, x + 0.5, y)
        c.line(x, y - 0.5, x, y + 0.5)

    def _page_frame(self, tile: Tile, cw: float, ch: float, number: int) -> None:
        c, m, overlap = self.c, self.margin, self.sheet.paper.overlap
        self._stroke(GREY, 0.015, dash=(0.1, 0.1))
        if tile.column < self.sheet.columns - 1:
            c.line(m + cw - overlap, m, m + cw - overlap, m + ch)
        if tile.column > 0:
            c.line(m + overlap, m, m + overlap, m + ch)
        if tile.row < self.sheet.rows - 1:
            c.line(m, m + overlap, m + cw, m + overlap)
        if tile.row > 0:
            c.line(m, m + ch - overlap, m + cw, m + ch - overlap)
        self._stroke(LIGHT, 0.01)
        c.setDash()
        c.rect(m, m, cw, ch, stroke=1, fill=0)
        label = f"{tile.label}   {self.plan.pattern}   pattern page {number} of {len(self.printed)}"
        self._text(m, self.height - m + 0.25, label, 0.3, BOLD)
        self._neighbour_labels(tile, cw, ch)

    def _neighbour_labels(self, tile: Tile, cw: float, ch: float) -> None:
        m, rows, columns = self.margin, self.sheet.rows, self.sheet.columns

        def name(r: int, k: int) -> str:
            return f"{row_label(r)}{k + 1}"

        size = min(0.3, 0.6 * m)
        if tile.column > 0:
            self._text(0.15, m + ch / 2, f"< {name(tile.row, tile.column - 1)}", size)
        if tile.column < columns - 1:
            self._text(m + cw + 0.05, m + ch / 2, f"{name(tile.row, tile.column + 1)} >", size)
        if tile.row < rows - 1:
            self._centred(m + cw / 2, 0.3, f"v {name(tile.row + 1, tile.column)}", size, FONT, BLACK)
        if tile.row > 0:
            self._centred(m + cw / 2 + 3.0, self.height - m + 0.25, f"^ {name(tile.row - 1, tile.column)}", size,
                          FONT, BLACK)

    def _invalid_mark(self) -> None:
        c = self.c
        c.saveState()
        c.setFillColor(Color(0.85, 0.1, 0.1, alpha=0.35))
        c.translate(self.width / 2, self.height / 2)
        c.rotate(math.degrees(math.atan2(self.height, self.width)))
        c.setFont(BOLD, min(3.0, self.width / 8))
        c.drawCentredString(0, 0, "INVALID PATTERN")
        c.setFont(FONT, min(0.8, self.width / 30))
        c.drawCentredString(0, -1.2, "not for cutting: " + ", ".join(self.plan.invalid))
        c.restoreState()

    # --- primitives -------------------------------------------------------------------------

    def _stroke(self, colour, width: float, dash=None) -> None:
        self.c.setStrokeColor(colour)
        self.c.setLineWidth(width)
        if dash:
            self.c.setDash(list(dash), 0)
        else:
            self.c.setDash()

    def _ring(self, points, colour, width: float, dash=None) -> None:
        if len(points) < 2:
            return
        self._stroke(colour, width, dash)
        path = self.c.beginPath()
        path.moveTo(*points[0])
        for p in points[1:]:
            path.lineTo(*p)
        path.close()
        self.c.drawPath(path, stroke=1, fill=0)

    def _polylines(self, lines, colour, width: float) -> None:
        self._stroke(colour, width)
        for line in lines:
            if len(line) < 2:
                continue
            path = self.c.beginPath()
            path.moveTo(*line[0])
            for p in line[1:]:
                path.lineTo(*p)
            self.c.drawPath(path, stroke=1, fill=0)

    def _text(self, x: float, y: float, text: str, size: float, font: str = FONT) -> None:
        self.c.setFillColor(BLACK)
        self.c.setFont(font, size)
        self.c.drawString(x, y, text)

    def _centred(self, x: float, y: float, text: str, size: float, font: str, colour) -> None:
        self.c.setFillColor(colour)
        self.c.setFont(font, size)
        self.c.drawCentredString(x, y - 0.35 * size, text)
        self.c.setFillColor(BLACK)


def _cm_list(values) -> str:
    return ", ".join(f"{v:g} cm" for v in values) if values else "-"


def _overlaps(a, b) -> bool:
    return a[0] <= b[2] and b[0] <= a[2] and a[1] <= b[3] and b[1] <= a[3]


def _box_centre(box) -> tuple[float, float]:
    return ((box[0] + box[2]) / 2, (box[1] + box[3]) / 2)


def _centroid(points) -> tuple[float, float]:
    c = ring_polygon(points).representative_point()
    return (c.x, c.y)


def _towards(p, q, distance: float) -> tuple[float, float]:
    d = math.dist(p, q)
    if d < 1e-9:
        return p
    k = min(1.0, distance / d)
    return (p[0] + k * (q[0] - p[0]), p[1] + k * (q[1] - p[1]))
