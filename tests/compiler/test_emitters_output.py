"""Emitters (JSON, SVG, DXF): golden files, determinism, DXF audit and exact geometry, SVG scale and layout.

Golden files live in tests/golden/compiler_emit/<case>/; regenerate them with
``D2GC_UPDATE_GOLDEN=1 python -m pytest tests/compiler/test_emitters_output.py``.
"""

from __future__ import annotations

import copy
import math
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from d2gc.runtime import geometry
from d2gc.pattern.emit import EMITTERS
from d2gc.pattern.emit.dxf import build_document
from d2gc.pattern.emit.layout import layout
from d2gc.pattern.precision import CM_PLACES, emitted_pattern, rounded
from d2gc.pattern.gcjson import read_pattern
from d2gc.pattern.ir import Pattern
from pattern_io_support import GOLDEN, REPO, load, next_float_up, square, two_squares

CASES = ("dev_1112", "dev_1272", "dev_1219")  # arcs; quadratic Béziers; shirt with cubics and right_wrong
UPDATE = os.environ.get("D2GC_UPDATE_GOLDEN") == "1"


def _case(name: str) -> Pattern:
    return load(GOLDEN / "inputs" / f"{name}_specification.json")


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("fmt", ("dxf", "json", "svg"))  # the print formats' goldens: tests/print
def test_golden_files(case, fmt):
    emitted = EMITTERS[fmt].emit(_case(case))
    golden = GOLDEN / case / emitted.file_name
    if UPDATE:
        golden.parent.mkdir(parents=True, exist_ok=True)
        golden.write_bytes(emitted.data)
    assert golden.is_file(), f"missing golden file {golden}; run with D2GC_UPDATE_GOLDEN=1"
    assert emitted.data == golden.read_bytes(), f"{golden} differs; run with D2GC_UPDATE_GOLDEN=1 if intended"


def test_file_names_and_registry():
    pattern = two_squares()
    assert {f: EMITTERS[f].emit(pattern).file_name for f in EMITTERS} == {
        "json": "two_specification.json", "svg": "two_pattern.svg", "dxf": "two_pattern.dxf",
        "pdf": "two_pattern.pdf", "aama": "two_aama.dxf", "cutlist": "two_cutlist.json"}
    odd = Pattern("../evil name", pattern.panels, pattern.stitches)
    assert EMITTERS["svg"].emit(odd).file_name == "_evil_name_pattern.svg"


def test_emitters_do_not_mutate_the_ir():
    pattern = _case("dev_1219")
    before = copy.deepcopy(pattern)
    for emitter in EMITTERS.values():
        emitter.emit(pattern)
    assert pattern == before
    assert [p.provenance for p in pattern.panels] == [p.provenance for p in before.panels]


def test_output_is_identical_across_processes():
    """Same IR, same bytes, also in a fresh interpreter with another string-hash seed."""
    script = (
        "import sys, hashlib; sys.path[:0] = ['tests/compiler', 'tests']\n"
        "from pattern_io_support import load, GOLDEN\n"
        "from d2gc.pattern.emit import EMITTERS\n"
        "p = load(GOLDEN / 'inputs' / 'dev_1219_specification.json')\n"
        "print(' '.join(hashlib.sha256(EMITTERS[f].emit(p).data).hexdigest() for f in sorted(EMITTERS)))\n")
    runs = {subprocess.run([sys.executable, "-c", script], cwd=REPO, capture_output=True, text=True, check=True,
                           env={**os.environ, "PYTHONHASHSEED": seed}).stdout for seed in ("1", "2")}
    assert len(runs) == 1


def test_dxf_audit_units_layers_and_entities():
    pattern = _case("dev_1219")
    doc = build_document(pattern)
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes
    assert doc.header["$INSUNITS"] == 5
    for panel in pattern.panels:
        name = f"PANEL_{panel.name}"
        assert name in doc.layers
        block = doc.blocks.get(name)
        kinds = [e.dxftype() for e in block if e.dxftype() != "TEXT"]
        expected = [{"circle": "ARC", "quadratic": "SPLINE", "cubic": "SPLINE"}.get(
            e.curvature.kind if e.curvature else None, "LINE") for e in panel.edges]
        assert kinds == expected, panel.name
        assert all(e.dxf.layer == name for e in block)
    inserts = [e.dxf.name for e in doc.modelspace() if e.dxftype() == "INSERT"]
    assert inserts == [f"PANEL_{p.name}" for p in pattern.panels]


def test_dxf_curves_are_exact():
    pattern = _case("dev_1219")
    doc = build_document(pattern)
    for panel in pattern.panels:
        entities = [e for e in doc.blocks.get(f"PANEL_{panel.name}") if e.dxftype() != "TEXT"]
        for edge, entity in zip(panel.edges, entities):
            start, end = panel.vertices[edge.start], panel.vertices[edge.end]
            if entity.dxftype() == "SPLINE":
                controls = [tuple(p)[:2] for p in entity.control_points]
                exact = list(geometry.bezier_controls(start, end, edge.curvature))
                assert len(controls) == len(exact)
                # flat: pytest.approx compares no nested sequences (pytest 9.2 refuses them)
                assert [c for point in controls for c in point] == pytest.approx(
                    [c for point in exact for c in point])
                degree = len(controls) - 1
                assert entity.dxf.degree == degree and list(entity.knots) == [0.0] * (degree + 1) + [1.0] * (degree + 1)
            if entity.dxftype() == "ARC":
                # centre and radius are written to 1e-6 cm, the angles to 1e-9 degree
                ends = [tuple(entity.start_point)[:2], tuple(entity.end_point)[:2]]
                assert all(min(math.dist(p, q) for q in (start, end)) <= 1e-5 for p in ends)
                assert math.dist(*ends) == pytest.approx(math.dist(start, end), abs=2e-5)
                mid = geometry.edge_point(start, end, edge.curvature, 0.5)
                angle = math.degrees(math.atan2(mid[1] - entity.dxf.center.y, mid[0] - entity.dxf.center.x)) % 360
                a0, a1 = entity.dxf.start_angle, entity.dxf.end_angle
                assert (angle - a0) % 360 <= (a1 - a0) % 360 + 1e-9  # the arc passes through the midpoint


def _svg_root(pattern: Pattern) -> ET.Element:
    return ET.fromstring(EMITTERS["svg"].emit(pattern).data)


@pytest.mark.parametrize("case", CASES)
def test_emitted_bytes_do_not_see_last_bit_differences(case):
    pattern = _case(case)
    nudged = next_float_up(pattern)
    assert nudged.panels != pattern.panels
    for fmt, emitter in EMITTERS.items():
        assert emitter.emit(nudged).data == emitter.emit(pattern).data, fmt


def test_layout_ties_panels_equal_up_to_round_off():
    """A front and a back sleeve, equal in exact arithmetic, are placed by name whichever of
    them round-off made a hair taller (they swapped places between machines)."""
    placed = {}
    for bump in (0.0, 1e-12, -1e-12):
        sheet = layout(Pattern("sleeves", (square("b_sleeve", 10.0 + bump), square("a_sleeve", 10.0)), ()))
        first = max(sheet.placements, key=lambda p: p.centre[1])  # the top shelf is filled first
        assert first.panel.name == "a_sleeve", bump
        placed[bump] = [(p.panel.name, p.offset) for p in sheet.placements]
    assert placed[1e-12] == placed[0.0] == placed[-1e-12]


def test_emitted_json_reads_back_to_the_same_bytes():
    emitted = EMITTERS["json"].emit(_case("dev_1219")).data
    again, problems = read_pattern(emitted.decode(), "again_specification.json")
    assert problems == []
    assert again.panels == emitted_pattern(again).panels  # already at the emitted precision
    assert EMITTERS["json"].emit(again).data == emitted


def test_emitted_precision_is_documented_rounding():
    pattern = emitted_pattern(_case("dev_1219"))
    coords = [c for p in pattern.panels for v in p.vertices for c in v]
    assert all(c == round(c, CM_PLACES) for c in coords)
    assert math.copysign(1.0, rounded(-1e-9, CM_PLACES)) == 1.0  # never "-0.0"
    assert rounded(math.inf, CM_PLACES) == math.inf and math.isnan(rounded(math.nan, CM_PLACES))


def test_svg_true_scale_and_no_overlap():
    pattern = _case("dev_1219")
    root = _svg_root(pattern)
    width, height = root.get("width"), root.get("height")
    assert width.endswith("cm") and height.endswith("cm")
    assert root.get("viewBox") == f"0 0 {width[:-2]} {height[:-2]}"
    sheet = layout(pattern)
    boxes = []
    for placement in sheet.placements:
        x0, y0, x1, y1 = placement.bbox
        (ax, ay), (bx, by) = placement.to_sheet((x0, y0)), placement.to_sheet((x1, y1))
        boxes.append((ax, -by, bx, -ay))  # SVG: y down
        assert 0 <= ax and bx <= sheet.width and 0 <= -by and -ay <= sheet.height
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert a[2] <= b[0] or b[2] <= a[0] or a[3] <= b[1] or b[3] <= a[1], "panels overlap"


def test_svg_paths_flip_y_and_arc_sweep():
    pattern = _case("dev_1112")
    root = _svg_root(pattern)
    ns = {"s": "http://www.w3.org/2000/svg"}
    paths = root.findall(".//s:path", ns)
    assert len(paths) == len(pattern.panels)
    sheet = layout(pattern)
    for placement, path in zip(sheet.placements, paths):
        d = path.get("d")
        first = placement.to_sheet(placement.panel.vertices[placement.panel.edges[0].start])
        mx, my = map(float, re.match(r"M (\S+) (\S+)", d).groups())
        assert (mx, my) == pytest.approx((first[0], -first[1]), abs=1e-4)
        arcs = re.findall(r"A \S+ \S+ 0 ([01]) ([01])", d)
        circles = [e.curvature for e in placement.panel.edges if e.curvature and e.curvature.kind == "circle"]
        assert [(int(la), int(sw)) for la, sw in arcs] == [(int(c.params[1]), int(not c.params[2])) for c in circles]
    texts = [t.text for t in root.findall(".//s:text", ns)]
    assert {p.name for p in pattern.panels} <= set(texts)
    stitch_numbers = [t for t in texts if t.isdigit()]
    assert sorted(stitch_numbers, key=int) == sorted([str(i) for i in range(1, len(pattern.stitches) + 1)] * 2, key=int)


def test_svg_edge_labels_are_optional():
    pattern = _case("dev_1272")
    plain = EMITTERS["svg"].emit(pattern).data.decode()
    labelled = EMITTERS["svg"].emit(pattern, edge_labels=True).data.decode()
    assert "lower_interface" not in plain and "lower_interface" in labelled


def test_invalid_pattern_still_renders():
    pattern = two_squares()
    broken = Pattern("broken", (pattern.panels[0], type(pattern.panels[1])(
        "back", pattern.panels[1].vertices, pattern.panels[1].edges[:2] + (type(pattern.panels[1].edges[0])(2, 9),),
        pattern.panels[1].translation)), pattern.stitches)
    for emitter in EMITTERS.values():
        assert emitter.emit(broken).data
