"""Pieces nested on one sheet, and the sheet cut into printable pages (tiles).

A page prints a window of the sheet ``content`` cm wide and high (the paper less a margin
the printer cannot reach); neighbouring windows overlap by ``overlap`` cm, so one page's edge
is trimmed and laid over the next one's, alignment marks on both. The pieces are nested by
bottom-left skyline packing of their cutting lines' boxes (largest first, each upright or
turned a quarter, a gap between them) into a sheet whose width is a whole number of page
steps; every sheet width from the narrowest that fits the pieces up is tried and the fewest
printed pages win (a page of the grid with no piece on it is not printed), then the smaller
grid, then the fewer columns. A roll paper (no page height) prints each column of the sheet
in one page.

All of it is plain numbers (cm, y up, the sheet's bottom-left corner at (0, 0)), so that the
coverage of every piece by the pages can be checked without a PDF (tests/print).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import shapely

from d2gc.pattern.pieces.plan import CutPlan, Piece, Point2

GAP_CM = 1.5
#: the most sheet columns tried (a sheet wider than this many pages is never the best)
MAX_COLUMNS = 12


@dataclass(frozen=True)
class Paper:
    name: str
    width: float
    height: float | None       # None: a roll, as long as the sheet
    margin: float = 1.0
    overlap: float = 1.5

    @property
    def content_width(self) -> float:
        return self.width - 2 * self.margin

    def content_height(self, sheet_height: float) -> float:
        return (sheet_height if self.height is None else self.height - 2 * self.margin)


PAPERS: dict[str, Paper] = {
    "a4": Paper("A4", 21.0, 29.7),
    "letter": Paper("Letter", 21.59, 27.94),
    "a0": Paper("A0", 84.1, 118.9, margin=1.0, overlap=2.0),
    "roll91": Paper("roll 91.4 cm (36 in)", 91.44, None, margin=1.0, overlap=2.0),
}


@dataclass(frozen=True)
class PlacedPiece:
    piece: Piece
    offset: Point2             # sheet point = (the piece point, turned a quarter if ``turned``) + offset
    turned: bool = False       # turned a quarter anticlockwise to nest better (its grainline turns with it)

    def to_sheet(self, p: Point2) -> Point2:
        x, y = (-p[1], p[0]) if self.turned else p
        return (x + self.offset[0], y + self.offset[1])

    @property
    def box(self) -> tuple[float, float, float, float]:
        x0, y0, x1, y1 = _turned_box(self.piece.bbox, self.turned)
        return (x0 + self.offset[0], y0 + self.offset[1], x1 + self.offset[0], y1 + self.offset[1])


def _turned_box(box, turned: bool) -> tuple[float, float, float, float]:
    x0, y0, x1, y1 = box
    return (-y1, x0, -y0, x1) if turned else box


@dataclass(frozen=True)
class Tile:
    row: int                   # 0 = top row
    column: int
    window: tuple[float, float, float, float]   # sheet x0, y0, x1, y1

    @property
    def label(self) -> str:
        return f"{row_label(self.row)}{self.column + 1}"


@dataclass(frozen=True)
class TiledSheet:
    paper: Paper
    placements: tuple[PlacedPiece, ...]
    width: float
    height: float
    rows: int
    columns: int
    tiles: tuple[Tile, ...]    # row by row, top first


def row_label(row: int) -> str:
    """A, B, ..., Z, AA, AB, ..."""
    text = ""
    row += 1
    while row:
        row, rest = divmod(row - 1, 26)
        text = chr(ord("A") + rest) + text
    return text


def tile_sheet(plan: CutPlan, paper: Paper) -> TiledSheet:
    pieces = [p for p in plan.pieces if p.cutting]
    step = paper.content_width - paper.overlap
    narrowest = max((min(p.bbox[2] - p.bbox[0], p.bbox[3] - p.bbox[1]) for p in pieces), default=0.0)
    first = max(1, math.ceil((narrowest + 2 * GAP_CM - paper.overlap) / step))
    best = None
    for columns in range(first, first + MAX_COLUMNS):
        width = columns * step + paper.overlap
        placements, height = _skyline(pieces, width)
        if not placements and pieces:
            continue
        tiled = _tiled(paper, placements, width, height, columns)
        key = (len(printed_tiles(tiled)), tiled.rows * columns, columns)
        if best is None or key < best[0]:
            best = (key, tiled)
        if tiled.rows == 1:
            break  # wider sheets only add columns
    return best[1]


def printed_tiles(sheet: "TiledSheet") -> list["Tile"]:
    """The pages with some piece on them (blank pages of the grid are not printed)."""
    outlines = [shapely.Polygon([p.to_sheet(q) for q in p.piece.cutting]) for p in sheet.placements
                if len(p.piece.cutting) >= 3]
    return [t for t in sheet.tiles if any(o.intersects(shapely.box(*t.window)) for o in outlines)]


def _rows(paper: Paper, height: float) -> int:
    if paper.height is None:
        return 1
    step = paper.content_height(height) - paper.overlap
    return max(1, math.ceil((height - paper.overlap) / step))


def _skyline(pieces: list[Piece], width: float) -> tuple[list[PlacedPiece], float]:
    """Bottom-left skyline packing from the top of the sheet down (largest first; each piece
    upright or turned, whichever ends higher up); the sheet's height."""
    usable = width - 2 * GAP_CM
    order = sorted(pieces, key=lambda p: (-(p.bbox[2] - p.bbox[0]) * (p.bbox[3] - p.bbox[1]), p.name))
    skyline = [(0.0, usable, 0.0)]          # (x from, x to, depth used below the sheet's top)
    spots = []
    for piece in order:
        best = None
        for turned in (False, True):
            x0, y0, x1, y1 = _turned_box(piece.bbox, turned)
            w, h = x1 - x0 + GAP_CM, y1 - y0 + GAP_CM
            if w - GAP_CM > usable + 1e-9:
                continue
            for x in sorted({seg[0] for seg in skyline} | {max(0.0, seg[1] - w) for seg in skyline}):
                if x + w - GAP_CM > usable + 1e-9:
                    continue
                depth = max((d for a, b, d in skyline if a < x + w - 1e-9 and b > x + 1e-9), default=0.0)
                key = (round(depth + h, 6), round(x, 6), turned)
                if best is None or key < best[0]:
                    best = (key, x, depth, w, h, turned, (x0, y0, x1, y1))
        if best is None:  # wider than the sheet either way: the caller widens the sheet
            return [], math.inf
        _, x, depth, w, h, turned, (x0, y0, x1, y1) = best
        skyline = _raise(skyline, x, x + w, depth + h)
        spots.append((piece, turned, (GAP_CM + x - x0, -GAP_CM - depth - y1)))
    height = max((d for _, _, d in skyline), default=0.0) + GAP_CM
    # the sheet's bottom-left corner is (0, 0): move everything up by the height
    placements = [PlacedPiece(p, (o[0], o[1] + height), turned) for p, turned, o in spots]
    return placements, height


def _raise(skyline, a: float, b: float, depth: float):
    """The skyline with [a, b) lowered to ``depth`` (segments cut where they cross a or b)."""
    out = []
    for x0, x1, d in skyline:
        if x1 <= a or x0 >= b:
            out.append((x0, x1, d))
            continue
        if x0 < a:
            out.append((x0, a, d))
        if x1 > b:
            out.append((b, x1, d))
    out.append((a, min(b, max(x1 for _, x1, _ in skyline)), depth))
    out.sort()
    merged = [out[0]]
    for seg in out[1:]:
        if abs(seg[2] - merged[-1][2]) < 1e-9 and abs(seg[0] - merged[-1][1]) < 1e-9:
            merged[-1] = (merged[-1][0], seg[1], seg[2])
        else:
            merged.append(seg)
    return merged


def _tiled(paper: Paper, placements, width: float, height: float, columns: int) -> TiledSheet:
    content_w, content_h = paper.content_width, paper.content_height(height)
    rows = _rows(paper, height)
    step_x, step_y = content_w - paper.overlap, content_h - paper.overlap
    sheet_height = height if paper.height is None else max(height, (rows - 1) * step_y + content_h)
    tiles = []
    for row in range(rows):
        for column in range(columns):
            x0, y1 = column * step_x, sheet_height - row * step_y
            tiles.append(Tile(row, column, (x0, y1 - content_h, x0 + content_w, y1)))
    shift = sheet_height - height  # keep the pieces at the top of a sheet grown to whole pages
    placed = tuple(PlacedPiece(p.piece, (p.offset[0], p.offset[1] + shift), p.turned) for p in placements)
    return TiledSheet(paper, placed, width, sheet_height, rows, columns, tuple(tiles))


def nest_sheet(plan: CutPlan, width: float | None = None) -> tuple[tuple[PlacedPiece, ...], float, float]:
    """The pieces nested on one sheet (no pages): placements, width and height. The default
    width is 1.6 times the square root of the pieces' total box area (a landscape sheet),
    at least the narrowest side of the widest piece."""
    pieces = [p for p in plan.pieces if p.cutting]
    areas = sum((p.bbox[2] - p.bbox[0]) * (p.bbox[3] - p.bbox[1]) for p in pieces)
    fits = max((min(p.bbox[2] - p.bbox[0], p.bbox[3] - p.bbox[1]) for p in pieces), default=0.0) + 2 * GAP_CM
    width = max(width or 1.6 * math.sqrt(areas), fits)
    placements, height = _skyline(pieces, width)
    return tuple(placements), width, height
