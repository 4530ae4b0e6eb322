"""Patterns ready to cut, measured (docs/print.md): on every example and a sample of corpus designs,

* seam allowance: the cutting line against the sewing line pushed out by the allowance (the
  Hausdorff distance to GEOS's own mitred buffer where a piece has one allowance; every sewing
  line point's distance to the cutting line against its edge's allowance);
* seams: both sides' sewing-line lengths, and their matching notches' positions (arc length
  from the ends that meet), and that each notch lies on its edge at the arc length it claims;
* the PDF: it renders (pdftoppm), the test square on page 1 measures 10 cm at 100 % (300 dpi),
  the page windows cover every piece's cutting outline with the overlap between neighbours,
  the page count is the cover, the map and the printed tiles, and the tile pages rendered at
  100 dpi show every piece's cutting line where the tiling puts it (in the overlap bands on
  both pages);
* the DXF-AAMA file: ezdxf's audit, and the outlines read back against the cut plan.

    python bench/print_check.py [--corpus N] [--paper a4] [--out bench/results/print_check.json]
                                [--pages DIR]   # keep the rendered PNGs of the examples' first pages
    python bench/print_check.py --scan          # every corpus design: built, allowance measured

The functions are also the tests' measures (tests/print).
"""

from __future__ import annotations

import argparse
import io
import json
import math
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import shapely
from shapely.geometry import LineString, Point, Polygon

REPO = Path(__file__).resolve().parents[1]
DEFAULT_OUT = REPO / "bench" / "results" / "print_check.json"
sys.path.insert(0, str(REPO))

from d2gc.pattern.pieces import DART, CutPlan, PrintOptions, build_cut_plan  # noqa: E402
from d2gc.pattern.pieces.allowance import ring_polygon  # noqa: E402
from d2gc.pattern.pieces.tiling import PAPERS, TiledSheet, printed_tiles, tile_sheet  # noqa: E402
from d2gc.pattern.precision import emitted_pattern  # noqa: E402

#: sewing-line points this close (cm) to a corner are not held to their own edge's allowance:
#: the neighbour's band (a deeper hem, a mitre) may reach further there
CORNER_ZONE_FACTOR = 3.0
DPI = 300
#: a grey level below this (of 255) is ink: the cutting line is 0.3 mm wide, anti-aliased at low resolution
INK_LEVEL = 200
#: the tile pages are read back at this resolution
TILE_DPI = 100


# --- seam allowance ----------------------------------------------------------------------------

def allowance_errors(plan: CutPlan) -> dict:
    """The worst deviations (cm) of the cutting line from the sewing line offset by the allowance."""
    worst = {"uniform_hausdorff_cm": 0.0, "edge_offset_error_cm": 0.0, "closest_margin_cm": math.inf,
             "notch_off_cutting_cm": 0.0, "notches_across_sewing_line": 0, "points_checked": 0,
             "points_further_than_allowance": 0}
    options = plan.options
    for piece in plan.pieces:
        if not piece.edges:
            continue
        # the darts are folded, not cut: the cutting line is offset from the sewing line with them closed
        base, cutting = ring_polygon(piece.cut_base), LineString(list(piece.cutting) + [piece.cutting[0]])
        outline_edges = [e for e in piece.edges if e.kind != DART]
        allowances = {e.allowance for e in outline_edges}
        if len(allowances) == 1 and min(allowances) > 0:
            reference = base.buffer(min(allowances), join_style="mitre", mitre_limit=options.mitre_limit).exterior
            worst["uniform_hausdorff_cm"] = max(worst["uniform_hausdorff_cm"], float(
                                                shapely.hausdorff_distance(cutting, reference, densify=0.01)))
        edges = piece.edges
        # the edges' samples run in the panel's own direction: the outside is on the right of a
        # counter-clockwise loop, on the left of a clockwise one
        side = 1.0 if shapely.LinearRing([p for e in edges for p in e.points[:-1]]).is_ccw else -1.0
        for k, edge in enumerate(edges):
            if edge.kind == DART:
                continue
            before, after = edges[k - 1], edges[(k + 1) % len(edges)]
            local = max(edge.allowance, before.allowance, after.allowance)
            zones = (_corner_zone(before, edge, local, options.mitre_limit),
                     _corner_zone(edge, after, local, options.mitre_limit))
            smaller = min(edge.allowance, before.allowance, after.allowance)
            line = LineString(edge.points)
            for step in range(1, 50):
                s = line.length * step / 50
                gap = _outward_gap(line, s, side, cutting, local + 5.0)
                inner = zones[0] <= s <= line.length - zones[1]
                # never closer than its allowance (near a corner: than the smaller of the two edges')
                worst["closest_margin_cm"] = min(worst["closest_margin_cm"], gap - (edge.allowance if inner else smaller))
                if not inner:
                    continue
                worst["points_checked"] += 1
                if gap > edge.allowance + 1e-2:  # a slit or notch narrower than the allowances: bridged
                    worst["points_further_than_allowance"] += 1
                else:
                    worst["edge_offset_error_cm"] = max(worst["edge_offset_error_cm"], abs(gap - edge.allowance))
        for notch in piece.notches:
            if notch.on_cut:
                worst["notch_off_cutting_cm"] = max(worst["notch_off_cutting_cm"],
                                                    cutting.distance(Point(notch.cutting)))
            else:
                worst["notches_across_sewing_line"] += 1
    return worst


def _outward_gap(line: LineString, s: float, side: float, cutting: LineString, reach: float) -> float:
    """How far out from the sewing line, square to it at arc length ``s``, the cutting line is
    first met: the allowance there (a nearest-point distance would find the far side's cutting
    line in a piece narrower than its allowances)."""
    p, q = line.interpolate(max(0.0, s - 0.01)), line.interpolate(min(line.length, s + 0.01))
    tx, ty = q.x - p.x, q.y - p.y
    norm = math.hypot(tx, ty) or 1.0
    nx, ny = side * ty / norm, -side * tx / norm
    at = line.interpolate(s)
    ray = LineString([(at.x, at.y), (at.x + reach * nx, at.y + reach * ny)])
    hits = ray.intersection(cutting)
    points = [g for g in getattr(hits, "geoms", [hits]) if not g.is_empty]
    if not points:
        return math.inf
    return min(at.distance(g) for g in points)


def _corner_zone(before, after, allowance: float, mitre_limit: float) -> float:
    """How far (cm, along the edges) a corner's mitre or clip may reach: 3 allowances, more at a
    sharp corner (the clip lies mitre_limit allowances out along the bisector)."""
    (ax, ay), (bx, by) = before.points[-2], before.points[-1]
    (cx, cy), (dx, dy) = after.points[0], after.points[1]
    t1, t2 = math.atan2(by - ay, bx - ax), math.atan2(dy - cy, dx - cx)
    turn = abs((t2 - t1 + math.pi) % (2 * math.pi) - math.pi)   # 0: straight on, pi: a spike
    half_interior = max((math.pi - turn) / 2, 1e-3)
    return max(CORNER_ZONE_FACTOR * allowance, mitre_limit * allowance / math.sin(half_interior))


# --- seams and notches ---------------------------------------------------------------------------

def seam_matching(plan: CutPlan, pattern) -> dict:
    """Both sides of every stitch: length difference, and the matching notches' positions
    measured from the ends that meet (gathered seams: as fractions of each side's length)."""
    notches = {}
    for piece in plan.pieces + tuple(_twins(plan, pattern)):
        for n in piece.notches:
            if n.kind == "match":
                notches.setdefault((piece.name, n.edge, n.stitch), []).append(n)
    lengths = {(p.name, e.index): e for piece in [*plan.pieces, *_twins(plan, pattern)] for p in [piece]
               for e in p.edges}
    out = {"seams": 0, "equal_within_1mm": 0, "eased": 0, "gathered": 0, "max_eased_difference_cm": 0.0,
           "max_notch_mismatch_cm": 0.0, "max_fraction_mismatch": 0.0, "notch_pairs": 0,
           "max_notch_arc_error_cm": 0.0}
    for seam in plan.seams:
        out["seams"] += 1
        diff = abs(seam.length_a - seam.length_b)
        equal = diff <= 0.1
        if not seam.gathered:
            out["max_eased_difference_cm"] = max(out["max_eased_difference_cm"], diff)
        out["gathered" if seam.gathered else ("equal_within_1mm" if equal else "eased")] += 1
        stitch = pattern.stitches[seam.stitch - 1]
        a = sorted(n.arc_cm for n in notches.get((*seam.a, seam.stitch), []))
        b_raw = sorted(n.arc_cm for n in notches.get((*seam.b, seam.stitch), []))
        b = sorted(v if stitch.right_wrong else seam.length_b - v for v in b_raw)
        if len(a) != len(b):
            out["max_notch_mismatch_cm"] = math.inf
            continue
        out["notch_pairs"] += len(a)
        for sa, sb in zip(a, b):
            # every seam: the same fraction of each side; seams of equal sides: the same distance too
            out["max_fraction_mismatch"] = max(out["max_fraction_mismatch"],
                                               abs(sa / seam.length_a - sb / seam.length_b))
            if equal:
                out["max_notch_mismatch_cm"] = max(out["max_notch_mismatch_cm"], abs(sa - sb))
        for side, arcs in ((seam.a, notches.get((*seam.a, seam.stitch), [])),
                           (seam.b, notches.get((*seam.b, seam.stitch), []))):
            edge = lengths[side]
            line = LineString(edge.points)
            for n in arcs:  # the notch lies on its edge at the arc length it claims
                arc = line.project(Point(n.sewing))
                out["max_notch_arc_error_cm"] = max(out["max_notch_arc_error_cm"], abs(arc - n.arc_cm),
                                                    line.distance(Point(n.sewing)))
    return out


def _twins(plan: CutPlan, pattern) -> list:
    """The pieces merged into a mirror twin, built again unmerged: their notches count too."""
    twins = {p.cut.twin for p in plan.pieces if p.cut.twin}
    if not twins:
        return []
    unmerged = build_cut_plan(pattern, PrintOptions(plan.options.seam_allowance_cm, plan.options.hem_allowance_cm,
                                                    merge_mirrored=False))
    return [p for p in unmerged.pieces if p.name in twins]


# --- tiling ----------------------------------------------------------------------------------------

def tiling_coverage(sheet: TiledSheet) -> dict:
    """Whether the printed pages' windows cover each piece's cutting outline, the overlap of
    neighbouring windows, and that no two pieces overlap on the sheet."""
    windows = {(t.row, t.column): shapely.box(*t.window) for t in printed_tiles(sheet)}
    union = shapely.unary_union(list(windows.values()))
    uncovered, overlaps = 0.0, []
    outlines = [Polygon([p.to_sheet(q) for q in p.piece.cutting]) for p in sheet.placements if len(p.piece.cutting) > 2]
    for outline in outlines:
        uncovered = max(uncovered, outline.difference(union).area)
    for (row, column), window in windows.items():
        for neighbour in ((row, column + 1), (row + 1, column)):
            if neighbour in windows:
                shared = window.intersection(windows[neighbour]).bounds
                overlaps.append(min(shared[2] - shared[0], shared[3] - shared[1]))
    clash = max((a.intersection(b).area for i, a in enumerate(outlines) for b in outlines[i + 1:]), default=0.0)
    area = sum(o.area for o in outlines)
    page = (sheet.paper.content_width - sheet.paper.overlap) * (
        sheet.paper.content_height(sheet.height) - sheet.paper.overlap)
    return {"pages": len(windows), "grid": f"{sheet.rows}x{sheet.columns}", "uncovered_cm2": uncovered,
            "min_overlap_cm": min(overlaps, default=sheet.paper.overlap), "pieces_overlap_cm2": clash,
            "fill": area / (len(windows) * page) if windows else 0.0}


# --- the PDF ----------------------------------------------------------------------------------------

def pdf_pages(data: bytes) -> int:
    done = subprocess.run(["pdfinfo", "-"], input=data, capture_output=True, check=True)
    return int(next(line.split()[-1] for line in done.stdout.decode().splitlines() if line.startswith("Pages:")))


def render_page(data: bytes, page: int, dpi: int, folder: Path) -> Path:
    pdf = folder / "pattern.pdf"
    pdf.write_bytes(data)
    stem = folder / f"page{page}"
    subprocess.run(["pdftoppm", "-r", str(dpi), "-f", str(page), "-l", str(page), "-singlefile", "-gray", "-png",
                    str(pdf), str(stem)], check=True, capture_output=True)
    return stem.with_suffix(".png")


def outlines_on_pages(data: bytes, sheet: TiledSheet, dpi: int, folder: Path, step_cm: float = 0.5) -> dict:
    """The printed tile pages rendered and read back: every piece's cutting line sampled every
    ``step_cm`` on the sheet, and each sample looked up on every page whose window holds it
    (at the page's printed position: margin, window). ``found``: the share of samples inked on
    at least one page; ``registered``: the share of samples in an overlap band inked on every
    page that holds them (the pages line up)."""
    import numpy as np
    from PIL import Image

    pdf = folder / "tiles.pdf"
    pdf.write_bytes(data)
    tiles = printed_tiles(sheet)
    total = pdf_pages(data)
    first = total - len(tiles) + 1
    subprocess.run(["pdftoppm", "-r", str(dpi), "-f", str(first), "-l", str(total), "-gray", "-png", str(pdf),
                    str(folder / "tile")], check=True, capture_output=True)
    images = [np.asarray(Image.open(p).convert("L")) for p in sorted(folder.glob("tile-*.png"))]
    margin, page_height = sheet.paper.margin, (sheet.paper.height or sheet.height + 2 * sheet.paper.margin)
    inset = 0.1  # cm: a sample on a window's very edge may be clipped half a line away
    found = overlap = registered = samples = 0
    for placed in sheet.placements:
        ring = LineString([placed.to_sheet(q) for q in placed.piece.cutting] + [placed.to_sheet(placed.piece.cutting[0])])
        for k in range(int(ring.length / step_cm)):
            point = ring.interpolate(k * step_cm)
            inked = []
            for tile, image in zip(tiles, images):
                x0, y0, x1, y1 = tile.window
                if not (x0 + inset <= point.x <= x1 - inset and y0 + inset <= point.y <= y1 - inset):
                    continue
                px = (point.x - x0 + margin) / 2.54 * dpi
                py = (page_height - (point.y - y0 + margin)) / 2.54 * dpi
                r, c = int(round(py)), int(round(px))
                patch = image[max(0, r - 1):r + 2, max(0, c - 1):c + 2]
                inked.append(patch.size > 0 and patch.min() < INK_LEVEL)
            samples += 1
            found += any(inked)
            if len(inked) > 1:
                overlap += 1
                registered += all(inked)
    return {"samples": samples, "found": found / samples if samples else 1.0,
            "overlap_samples": overlap, "registered": registered / overlap if overlap else 1.0}


def square_size_mm(png: Path, dpi: int = DPI) -> tuple[float, float]:
    """(width, height) in mm of the largest dark square on the page: the longest run of dark
    pixels along any row and along any column."""
    import numpy as np
    from PIL import Image

    from scipy import ndimage

    dark = np.asarray(Image.open(png).convert("L")) < 90
    dark = ndimage.binary_opening(dark, structure=np.ones((9, 9), bool))  # thin lines and text away, the square kept
    return _longest_run(dark) / dpi * 25.4, _longest_run(dark.T) / dpi * 25.4


def _longest_run(mask) -> int:
    """The longest run of True along the rows of a 2D boolean array."""
    import numpy as np

    padded = np.pad(mask.astype(np.int8), ((0, 0), (1, 1)))
    edges = np.diff(padded, axis=1)
    best = 0
    for row in range(mask.shape[0]):
        starts, ends = np.flatnonzero(edges[row] == 1), np.flatnonzero(edges[row] == -1)
        if len(starts):
            best = max(best, int((ends - starts).max()))
    return best


# --- DXF-AAMA ----------------------------------------------------------------------------------------

def aama_readback(plan: CutPlan, data: bytes) -> dict:
    """ezdxf's audit of the file, and the largest distance (mm) between a read-back outline
    (cutting line, layer 1; sew line, layer 14) and the cut plan's."""
    import ezdxf

    from d2gc.pattern.emit.aama import block_names

    doc = ezdxf.read(io.StringIO(data.decode("cp1252")))
    auditor = doc.audit()
    worst, texts_ok = 0.0, True
    for piece in plan.pieces:
        block = doc.blocks.get(block_names(plan)[piece.name])
        for layer, ring in (("1", piece.cutting), ("14", piece.sewing if piece.edges else None)):
            if ring is None:
                continue
            lines = [e for e in block if e.dxftype() == "POLYLINE" and e.dxf.layer == layer]
            if len(lines) != 1 or not lines[0].is_closed:
                return {"audit_errors": len(auditor.errors), "max_outline_error_mm": math.inf, "texts": False}
            got = [(v.dxf.location.x, v.dxf.location.y) for v in lines[0].vertices]
            want = [(x * 10, y * 10) for x, y in ring]
            if len(got) != len(want):
                return {"audit_errors": len(auditor.errors), "max_outline_error_mm": math.inf, "texts": False}
            worst = max(worst, max(math.dist(g, w) for g, w in zip(got, want)))
        texts = {e.dxf.text for e in block if e.dxftype() == "TEXT" and e.dxf.layer == "1"}
        texts_ok &= f"Piece Name: {piece.name}" in texts and any(t.startswith("Quantity: ") for t in texts)
    return {"audit_errors": len(auditor.errors), "max_outline_error_mm": worst, "texts": texts_ok}


# --- the run ------------------------------------------------------------------------------------------

def examples() -> list[tuple[str, object]]:
    import d2gc

    out = []
    for path in sorted((REPO / "examples").glob("*.yaml")):
        result = d2gc.compile(path)
        if result.pattern is not None:
            out.append((path.stem, result.pattern.ir))
    return out


def corpus_sample(n: int) -> list[tuple[str, object]]:
    from corpus_cases import cases, compile_result

    every = cases()
    step = max(1, len(every) // n) if n else 1
    out = []
    for case in every[::step][:n]:
        result = compile_result(case)
        if result.pattern is not None:
            out.append((case.name, result.pattern))
    return out


def check(name: str, pattern, paper: str, folder: Path, keep: Path | None) -> dict:
    from d2gc.pattern.emit.aama import render_aama
    from d2gc.pattern.emit.pdf import render_pdf

    ir = emitted_pattern(pattern)
    started = time.perf_counter()
    plan = build_cut_plan(ir)
    sheet = tile_sheet(plan, PAPERS[paper])
    pdf = render_pdf(plan, paper=paper)
    aama = render_aama(plan)
    seconds = time.perf_counter() - started
    png = render_page(pdf, 1, DPI, folder)
    square = square_size_mm(png)
    if keep is not None:
        keep.mkdir(parents=True, exist_ok=True)
        shutil.copy(png, keep / f"{name}_{paper}_page1.png")
    pages = pdf_pages(pdf)
    tiles = tiling_coverage(sheet)
    with tempfile.TemporaryDirectory() as tmp:
        on_pages = outlines_on_pages(pdf, sheet, TILE_DPI, Path(tmp))
    return {"name": name, "pieces": len(plan.pieces), "panels": len(ir.panels), "seconds": round(seconds, 3),
            "pdf_pages": pages, "pdf_pages_expected_at_least": 2 + tiles["pages"],
            "square_mm": [round(v, 2) for v in square], "tiling": tiles, "outlines_on_pages": on_pages,
            "allowance": allowance_errors(plan), "seams": seam_matching(plan, ir),
            "aama": aama_readback(plan, aama)}


def summary(rows: list[dict]) -> dict:
    def worst(key, sub):
        return max(r[key][sub] for r in rows)
    return {
        "designs": len(rows),
        "square_mm_range": [min(min(r["square_mm"]) for r in rows), max(max(r["square_mm"]) for r in rows)],
        "pages_ok": all(r["pdf_pages"] >= r["pdf_pages_expected_at_least"] for r in rows),
        "max_uncovered_cm2": worst("tiling", "uncovered_cm2"),
        "outline_samples_on_pages": sum(r["outlines_on_pages"]["samples"] for r in rows),
        "min_outline_found": min(r["outlines_on_pages"]["found"] for r in rows),
        "min_overlap_registered": min(r["outlines_on_pages"]["registered"] for r in rows),
        "min_overlap_cm": min(r["tiling"]["min_overlap_cm"] for r in rows),
        "max_pieces_overlap_cm2": worst("tiling", "pieces_overlap_cm2"),
        "mean_fill": sum(r["tiling"]["fill"] for r in rows) / len(rows),
        "max_uniform_hausdorff_cm": worst("allowance", "uniform_hausdorff_cm"),
        "max_edge_offset_error_cm": worst("allowance", "edge_offset_error_cm"),
        "min_closest_margin_cm": min(r["allowance"]["closest_margin_cm"] for r in rows),
        "max_notch_off_cutting_cm": worst("allowance", "notch_off_cutting_cm"),
        "notches_across_sewing_line": sum(r["allowance"]["notches_across_sewing_line"] for r in rows),
        "allowance_points_checked": sum(r["allowance"]["points_checked"] for r in rows),
        "allowance_points_bridged": sum(r["allowance"]["points_further_than_allowance"] for r in rows),
        "seams": sum(r["seams"]["seams"] for r in rows),
        "seams_equal_within_1mm": sum(r["seams"]["equal_within_1mm"] for r in rows),
        "seams_eased": sum(r["seams"]["eased"] for r in rows),
        "seams_gathered": sum(r["seams"]["gathered"] for r in rows),
        "max_eased_difference_cm": max(r["seams"]["max_eased_difference_cm"] for r in rows),
        "notch_pairs": sum(r["seams"]["notch_pairs"] for r in rows),
        "max_notch_mismatch_cm": worst("seams", "max_notch_mismatch_cm"),
        "max_fraction_mismatch": worst("seams", "max_fraction_mismatch"),
        "max_notch_arc_error_cm": worst("seams", "max_notch_arc_error_cm"),
        "aama_audit_errors": sum(r["aama"]["audit_errors"] for r in rows),
        "aama_max_outline_error_mm": max(r["aama"]["max_outline_error_mm"] for r in rows),
        "aama_texts_ok": all(r["aama"]["texts"] for r in rows),
        "max_seconds": max(r["seconds"] for r in rows),
    }


def scan(out: Path) -> int:
    """Every corpus design that compiles, whatever GarmentCode's outcome: the cut plan, PDF, AAMA
    and marked SVG built (no exception), and the allowance measured; the designs off by more
    than 10 µm listed with GarmentCode's status."""
    from corpus_cases import cases, compile_result

    from d2gc.pattern.emit.aama import render_aama
    from d2gc.pattern.emit.pdf import render_pdf
    from d2gc.pattern.emit.svg_marks import render_marked_svg

    built, off, failed = 0, [], []
    for case in cases(statuses=None):
        result = compile_result(case)
        if result.pattern is None:
            continue
        try:
            plan = build_cut_plan(emitted_pattern(result.pattern))
            for render in (render_pdf, render_aama, render_marked_svg):
                render(plan)
        except Exception as exc:  # a crash is what this scan looks for: record it and go on
            failed.append({"name": case.name, "status": case.status, "error": repr(exc)})
            continue
        built += 1
        errors = allowance_errors(plan)
        if (errors["uniform_hausdorff_cm"] > 1e-3 or errors["edge_offset_error_cm"] > 1e-3
                or errors["closest_margin_cm"] < -1e-3):
            off.append({"name": case.name, "status": case.status, **errors})
    by_status: dict[str, int] = {}
    for row in off:
        by_status[row["status"]] = by_status.get(row["status"], 0) + 1
    report = {"built": built, "failed": failed, "off_by_status": by_status, "off": off}
    out.write_text(json.dumps(report, indent=1, default=_json_number) + "\n", encoding="utf-8")
    print(json.dumps({k: report[k] for k in ("built", "failed", "off_by_status")}, indent=1))
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--corpus", type=int, default=50, help="corpus designs to sample (default 50)")
    parser.add_argument("--paper", default="a4", choices=sorted(PAPERS))
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--pages", type=Path, default=None, help="keep the examples' first pages (PNG) here")
    parser.add_argument("--scan", action="store_true",
                        help="instead: every corpus design that compiles (any status) built and its allowance "
                             "measured (writes --out, default bench/results/print_scan.json)")
    args = parser.parse_args(argv)
    if args.scan:
        return scan(args.out if args.out != DEFAULT_OUT else REPO / "bench" / "results" / "print_scan.json")
    if shutil.which("pdftoppm") is None:
        print("print_check: pdftoppm (poppler-utils) is needed", file=sys.stderr)
        return 2
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for group, designs in (("examples", examples()), ("corpus", corpus_sample(args.corpus))):
            rows[group] = [check(name, pattern, args.paper, Path(tmp), args.pages if group == "examples" else None)
                           for name, pattern in designs]
    report = {"paper": args.paper, "dpi": DPI, **{f"{g}_summary": summary(r) for g, r in rows.items() if r}, **rows}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=1, default=_json_number) + "\n", encoding="utf-8")
    for group in rows:
        if rows[group]:
            print(group, json.dumps(report[f"{group}_summary"], indent=1, default=_json_number))
    return 0


def _json_number(value):
    return str(value)


if __name__ == "__main__":
    sys.exit(main())
