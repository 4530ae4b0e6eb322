"""The print outputs: tiling without loss, the PDF (renders, test square at 100 %, pages),
DXF-AAMA (audit, read back), the marked SVG, the command line and the API (docs/print.md).

Golden files: tests/golden/print/; regenerate with
``D2GC_UPDATE_GOLDEN=1 python -m pytest tests/print/test_print_outputs.py``.
"""

from __future__ import annotations

import importlib.util
import io
import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from d2gc.pattern.emit import EMITTERS, write_outputs
from d2gc.pattern.pieces import build_cut_plan
from d2gc.pattern.pieces.tiling import PAPERS, printed_tiles, row_label, tile_sheet
from print_check import aama_readback, pdf_pages, render_page, square_size_mm, tiling_coverage
from print_support import EXAMPLES, GOLDEN, REPO, example, two_rectangles

UPDATE = os.environ.get("D2GC_UPDATE_GOLDEN") == "1"
NAMES = [p.stem for p in EXAMPLES]
HAS_REPORTLAB = importlib.util.find_spec("reportlab") is not None
HAS_POPPLER = shutil.which("pdftoppm") is not None and shutil.which("pdfinfo") is not None
needs_reportlab = pytest.mark.skipif(not HAS_REPORTLAB, reason="the print extra (reportlab) is not installed")


@pytest.mark.parametrize("paper", sorted(PAPERS))
@pytest.mark.parametrize("name", NAMES)
def test_the_pages_cover_every_piece_with_overlap(name, paper):
    sheet = tile_sheet(build_cut_plan(example(name)), PAPERS[paper])
    measured = tiling_coverage(sheet)
    assert measured["uncovered_cm2"] == 0.0
    assert measured["pieces_overlap_cm2"] < 1e-9
    assert measured["min_overlap_cm"] == pytest.approx(PAPERS[paper].overlap)
    for tile in sheet.tiles:  # each window is the paper's printable area
        x0, y0, x1, y1 = tile.window
        assert x1 - x0 == pytest.approx(PAPERS[paper].content_width)


def test_row_labels_go_on_past_z():
    assert [row_label(k) for k in (0, 1, 25, 26, 27, 51, 52)] == ["A", "B", "Z", "AA", "AB", "AZ", "BA"]


@needs_reportlab
@pytest.mark.skipif(not HAS_POPPLER, reason="poppler-utils (pdftoppm, pdfinfo) is not installed")
@pytest.mark.parametrize("paper", ["a4", "letter"])
def test_the_pdf_renders_with_a_true_10_cm_test_square(tmp_path, paper):
    plan = build_cut_plan(example("skirt-with-waistband"))
    data = EMITTERS["pdf"].emit(example("skirt-with-waistband"), paper=paper).data
    width, height = square_size_mm(render_page(data, 1, 300, tmp_path))
    assert width == pytest.approx(100.0, abs=0.5) and height == pytest.approx(100.0, abs=0.5)
    # the cover, the assembly map, then one page per printed tile
    assert pdf_pages(data) == 2 + len(printed_tiles(tile_sheet(plan, PAPERS[paper])))


@needs_reportlab
def test_the_pdf_is_the_same_bytes_every_time():
    first = EMITTERS["pdf"].emit(example("hoodie")).data
    assert first.startswith(b"%PDF-") and first == EMITTERS["pdf"].emit(example("hoodie")).data


def test_without_reportlab_a_pdf_is_a_diagnostic_and_nothing_is_written(tmp_path, monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "reportlab" else real(name, *a))
    result = write_outputs(two_rectangles(), tmp_path / "out", ["json", "pdf"])
    assert [d.code for d in result.diagnostics] == ["output-format-unavailable"]
    assert "d2gc[print]" in result.diagnostics[0].message
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("name", NAMES)
def test_the_aama_file_passes_the_audit_and_reads_back_to_the_same_outlines(name):
    plan = build_cut_plan(example(name))
    data = EMITTERS["aama"].emit(example(name)).data
    measured = aama_readback(plan, data)
    assert measured["audit_errors"] == 0
    assert measured["max_outline_error_mm"] < 0.1
    assert measured["texts"]


def test_the_aama_file_uses_the_standard_layers():
    import ezdxf

    doc = ezdxf.read(io.StringIO(EMITTERS["aama"].emit(example("pants")).data.decode("cp1252")))
    assert doc.dxfversion == "AC1009"
    used = {e.dxf.layer for block in doc.blocks if not block.name.startswith("*") for e in block}
    assert used == {"1", "2", "3", "4", "7", "8", "13", "14", "15"}  # pants: darts (13) and gathers (8)
    styles = {e.dxf.text for e in doc.modelspace() if e.dxftype() == "TEXT"}
    assert {"Style Name: pants", "Units: METRIC"} <= styles


@pytest.mark.parametrize("fmt", ["aama", "cutlist"])
def test_golden_files(fmt):
    emitted = EMITTERS[fmt].emit(example("skirt-with-waistband"))
    golden = GOLDEN / emitted.file_name
    if UPDATE:
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_bytes(emitted.data)
    assert golden.is_file(), f"missing golden file {golden}; run with D2GC_UPDATE_GOLDEN=1"
    assert emitted.data == golden.read_bytes(), f"{golden} differs; run with D2GC_UPDATE_GOLDEN=1 if intended"


def test_the_print_files_are_the_same_bytes_in_another_process():
    script = ("import sys, hashlib; sys.path[:0] = ['tests/print', 'bench']\n"
              "from print_support import example\nfrom d2gc.pattern.emit import EMITTERS\n"
              "print(' '.join(hashlib.sha256(EMITTERS[f].emit(example('pants'), **({'markings': True} if f == 'svg' "
              "else {})).data).hexdigest() for f in ('aama', 'cutlist', 'svg')))\n")
    runs = {subprocess.run([sys.executable, "-c", script], cwd=REPO, capture_output=True, text=True, check=True,
                           env={**os.environ, "PYTHONHASHSEED": seed}).stdout for seed in ("1", "2")}
    assert len(runs) == 1


def test_the_marked_svg_is_true_scale_with_a_legend_and_a_test_square():
    data = EMITTERS["svg"].emit(example("tiered-skirt"), markings=True).data
    root = ET.fromstring(data)
    ns = {"svg": "http://www.w3.org/2000/svg"}
    width, view = root.get("width"), root.get("viewBox").split()
    assert width.endswith("cm") and float(width[:-2]) == pytest.approx(float(view[2]))  # 1 unit = 1 cm
    square = root.find(".//svg:rect[@id='test-square']", ns)
    assert (square.get("width"), square.get("height")) == ("10", "10")
    pieces = root.findall(".//svg:g[@id]", ns)
    assert {g.get("id") for g in pieces} >= {"header", "piece-skirt_front", "piece-wb_back"}
    text = data.decode()
    assert "cutting line (cut here)" in text and "gather to" in text and 'class="notch"' in text


def test_the_plain_svg_is_unchanged_unless_markings_are_asked_for():
    plain = EMITTERS["svg"].emit(example("skirt-with-waistband")).data
    assert plain == (REPO / "tests" / "golden" / "compile" / "skirt-with-waistband_pattern.svg").read_bytes()
    assert EMITTERS["svg"].emit(example("skirt-with-waistband"), markings=True).data != plain


def test_an_invalid_pattern_is_marked_in_its_drawings(tmp_path):
    from d2gc.pattern.ir import Edge, Panel, Pattern

    bad = Pattern("bad", (Panel("p", ((0, 0), (10, 0), (10, 10), (0, 10)),
                                (Edge(0, 1), Edge(1, 2), Edge(2, 3), Edge(3, 3))),), ())
    result = write_outputs(bad, tmp_path, ["svg", "aama", "cutlist"], allow_invalid=True)
    assert len(result.written) == 3
    assert b"INVALID PATTERN" in (tmp_path / "bad_pattern.svg").read_bytes()
    cutlist = json.loads((tmp_path / "bad_cutlist.json").read_text())
    assert cutlist["valid"] is False and cutlist["errors"]


@needs_reportlab
def test_the_command_line_writes_the_print_formats(cli, tmp_path):
    design = REPO / "examples" / "skirt-with-waistband.yaml"
    done = cli("compile", str(design), "-o", str(tmp_path), "--format", "json,pdf,aama,cutlist",
               "--seam-allowance", "1.5", "--hem-allowance", "4", "--paper", "letter")
    assert done.code == 0, done.out + done.err
    folder = tmp_path / "skirt-with-waistband"
    names = sorted(p.name for p in folder.iterdir())
    assert names == ["skirt-with-waistband_aama.dxf", "skirt-with-waistband_cutlist.json",
                     "skirt-with-waistband_design.yaml", "skirt-with-waistband_pattern.pdf",
                     "skirt-with-waistband_specification.json"]
    cutlist = json.loads((folder / "skirt-with-waistband_cutlist.json").read_text())
    assert (cutlist["seam_allowance_cm"], cutlist["hem_allowance_cm"]) == (1.5, 4.0)
    assert (folder / "skirt-with-waistband_pattern.pdf").read_bytes().startswith(b"%PDF-")


@pytest.mark.parametrize("argv", [["--seam-allowance", "-1"], ["--seam-allowance", "12"], ["--paper", "b5"],
                                  ["--hem-allowance", "lots"], ["--format", "pdf,png"]])
def test_bad_print_options_are_usage_errors(cli, tmp_path, argv):
    done = cli("compile", str(REPO / "examples" / "skirt-with-waistband.yaml"), "-o", str(tmp_path), *argv)
    assert done.code == 2 and "Traceback" not in done.err
    assert not any(tmp_path.iterdir())


def test_a_json_only_compile_does_not_load_the_print_libraries(tmp_path):
    design = REPO / "examples" / "skirt-with-waistband.yaml"
    script = ("import sys, io, json\nfrom d2gc.cli import run\n"
              f"assert run(['compile', {str(design)!r}, '-o', {str(tmp_path)!r}, '--format', 'json'], io.StringIO(),"
              " io.StringIO()) == 0\nprint(json.dumps(sorted(sys.modules)))")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True, timeout=300)
    loaded = {m.split(".")[0] for m in json.loads(done.stdout.splitlines()[-1])}
    assert not loaded & {"reportlab", "ezdxf", "svgwrite"}
    assert not any(m.startswith("d2gc.pattern.pieces") for m in json.loads(done.stdout.splitlines()[-1]))


@needs_reportlab
def test_the_api_gives_the_print_formats():
    import d2gc

    pattern = d2gc.compile(REPO / "examples" / "skirt-with-waistband.yaml").pattern
    assert pattern.to_pdf(paper="a0").startswith(b"%PDF-")
    assert b"Piece Name: skirt_front" in pattern.to_aama(seam_allowance=2)
    assert pattern.cut_list()["pieces"][0]["piece"] == "skirt_front"
    assert pattern.to_svg(markings=True) != pattern.to_svg()
    with pytest.raises(ValueError, match="seam allowance"):
        pattern.to_pdf(seam_allowance=-1)
    with pytest.raises(ValueError, match="paper must be one of a4, letter, a0, roll91"):
        pattern.to_pdf(paper="b5")


def test_the_command_line_without_reportlab_says_so_and_exits_2(cli, tmp_path, monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "reportlab" else real(name, *a))
    done = cli("compile", str(REPO / "examples" / "skirt-with-waistband.yaml"), "-o", str(tmp_path), "--format",
               "json,pdf", "--jobs", "1")
    assert done.code == 2 and "output-format-unavailable" in done.out and 'd2gc[print]' in done.out
    assert "Traceback" not in done.out + done.err
    assert not list(tmp_path.rglob("*.json"))


def test_the_command_line_knows_every_format_paper_and_limit_the_emitters_do():
    """The CLI keeps its own copies (so that --help loads no emitter): they must agree."""
    from d2gc.cli import compile_command
    from d2gc.pattern.emit.printing import MAX_ALLOWANCE_CM

    assert set(compile_command.KNOWN_FORMATS) == set(EMITTERS)
    assert set(compile_command.PAPERS) == set(PAPERS)
    assert compile_command.MAX_ALLOWANCE_CM == MAX_ALLOWANCE_CM


@needs_reportlab
@pytest.mark.skipif(not HAS_POPPLER, reason="poppler-utils (pdftoppm, pdfinfo) is not installed")
def test_every_cutting_line_is_printed_where_the_tiling_puts_it(tmp_path):
    """The tile pages read back: each piece's cutting line inked on the pages that hold it, in the
    overlap bands on both; the same read-back of windows moved by 5 mm finds much of it missing."""
    import dataclasses

    from print_check import outlines_on_pages

    plan = build_cut_plan(example("t-shirt"))
    sheet = tile_sheet(plan, PAPERS["a4"])
    data = EMITTERS["pdf"].emit(example("t-shirt")).data
    (tmp_path / "good").mkdir()
    measured = outlines_on_pages(data, sheet, 100, tmp_path / "good")
    assert measured["samples"] > 500 and measured["overlap_samples"] > 20
    assert measured["found"] == 1.0 and measured["registered"] == 1.0
    moved = dataclasses.replace(sheet, tiles=tuple(dataclasses.replace(t, window=(t.window[0] + 0.5, t.window[1],
                                                                                  t.window[2] + 0.5, t.window[3]))
                                                   for t in sheet.tiles))
    (tmp_path / "moved").mkdir()
    assert outlines_on_pages(data, moved, 100, tmp_path / "moved")["found"] < 0.9
