"""validate_pattern: the corpus (ok cases clean, self-intersecting cases caught) and one broken pattern per check."""

from __future__ import annotations

from dataclasses import replace

import pytest

from d2gc.pattern.gcjson import dumps, read_pattern
from d2gc.pattern.ir import Curvature, Edge, EdgeRef, Panel, Pattern, Stitch
from d2gc.pattern.validate import validate_pattern
from d2gc.diagnostics import Location
from pattern_io_support import corpus_files, load, sample, square, status_of, two_squares


def _codes(pattern: Pattern) -> list[str]:
    return [d.code for d in validate_pattern(pattern)]


def _check_corpus(files) -> dict[str, list]:
    result = {"ok_with_errors": [], "caught": [], "missed": []}
    for path in files:
        status = status_of(path)
        diagnostics = validate_pattern(load(path))
        if status == "ok" and any(d.is_error for d in diagnostics):
            result["ok_with_errors"].append((path.parent.name, [d.message for d in diagnostics if d.is_error]))
        if status == "self_intersecting":
            panels = sorted({d.ctx["panel"] for d in diagnostics if d.code == "pattern-self-intersection"})
            result["caught" if panels else "missed"].append((path.parent.name, panels))
    return result


def _corpus_cases():
    return [p for p in corpus_files() if p.parent.parent.name in ("random", "sweep")]


def test_corpus_sample_ok_clean_and_self_intersections_caught():
    cases = _corpus_cases()
    ok = sample([p for p in cases if status_of(p) == "ok"], 12)
    bad = sample([p for p in cases if status_of(p) == "self_intersecting"], 8)
    result = _check_corpus(ok + bad)
    assert result["ok_with_errors"] == []
    assert result["missed"] == [] and len(result["caught"]) == 8


@pytest.mark.slow
def test_whole_corpus_ok_clean_and_every_self_intersection_caught():
    result = _check_corpus(_corpus_cases())
    assert result["ok_with_errors"] == []
    assert result["missed"] == []
    assert len(result["caught"]) == 99


def test_valid_pattern_has_no_diagnostics():
    assert validate_pattern(two_squares()) == []


def test_bow_tie_is_a_self_intersection_with_edges_and_point():
    panel = Panel("bow", ((0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)),
                  tuple(Edge(i, (i + 1) % 4) for i in range(4)), (0.0, 100.0, 20.0))
    found = [d for d in validate_pattern(Pattern("b", (panel,), ())) if d.code == "pattern-self-intersection"]
    assert len(found) == 1 and found[0].ctx["edges"] == (0, 2) and found[0].ctx["point"] == (5.0, 5.0)
    assert found[0].location.pointer == "/pattern/panels/bow/edges/0" and found[0].ctx["panel"] == "bow"


def test_curved_edge_crossing_is_found_where_a_straight_outline_is_simple():
    # the bottom edge bulges up through the top edge: invisible to a straight-chord check
    bulge = Curvature.quadratic(0.5, 2.0)
    panel = square("arc", curvatures={0: bulge})
    found = [d for d in validate_pattern(Pattern("a", (panel,), ())) if d.code == "pattern-self-intersection"]
    assert found and {tuple(d.ctx["edges"]) for d in found} >= {(0, 2)}


def test_structural_problems():
    base = square()
    broken_index = replace(base, edges=base.edges[:3] + (Edge(3, 9),))
    assert "pattern-vertex-index" in _codes(Pattern("x", (broken_index,), ()))
    broken_loop = replace(base, edges=(base.edges[0], base.edges[2], base.edges[1], base.edges[3]))
    assert "pattern-loop-broken" in _codes(Pattern("x", (broken_loop,), ()))
    degenerate = replace(base, vertices=base.vertices[:3] + ((10.0, 10.00001),))
    assert "pattern-edge-degenerate" in _codes(Pattern("x", (degenerate,), ()))
    too_few = replace(base, edges=base.edges[:1])
    assert "pattern-panel-too-few-edges" in _codes(Pattern("x", (too_few,), ()))
    unused = replace(base, vertices=base.vertices + ((50.0, 50.0),))
    assert _codes(Pattern("x", (unused,), ())) == ["pattern-vertex-unused"]
    flat = Panel("flat", ((0.0, 0.0), (1.0, 0.0), (2.0, 0.0)), (Edge(0, 1), Edge(1, 2), Edge(2, 0)), (0, 0, 20.0))
    assert {"pattern-self-intersection", "pattern-panel-area-zero"} <= set(_codes(Pattern("x", (flat,), ())))
    nan = replace(base, vertices=((float("nan"), 0.0),) + base.vertices[1:])
    assert "pattern-not-finite" in _codes(Pattern("x", (nan,), ()))
    small_arc = square(curvatures={0: Curvature.circle(2.0, False, False)})
    assert "pattern-curvature-invalid" in _codes(Pattern("x", (small_arc,), ()))
    assert _codes(Pattern("x", (), ())) == ["pattern-empty"]
    assert "pattern-duplicate-panel" in _codes(Pattern("x", (base, base), ()))
    assert "pattern-rotation-range" in _codes(Pattern("x", (replace(base, rotation=(0.0, 0.0, 200.0)),), ()))


def test_winding_convention_normal_points_away_from_the_body():
    front = square("front", translation=(-5.0, 100.0, 20.0))
    inward = replace(front, translation=(-5.0, 100.0, -20.0))  # a front-facing loop placed at the back
    assert _codes(Pattern("w", (front,), ())) == []
    assert _codes(Pattern("w", (inward,), ())) == ["pattern-winding-inward"]


def test_stitch_problems():
    pattern = two_squares()
    cases = {
        "pattern-stitch-unknown-panel": Stitch(EdgeRef("front", 0), EdgeRef("nobody", 0)),
        "pattern-stitch-edge-index": Stitch(EdgeRef("front", 0), EdgeRef("back", 4)),
        "pattern-stitch-same-edge": Stitch(EdgeRef("front", 3), EdgeRef("front", 3)),
    }
    for code, stitch in cases.items():
        found = [d for d in validate_pattern(replace(pattern, stitches=(stitch,))) if d.code == code]
        assert found and found[0].location.pointer == "/pattern/stitches/0" and found[0].ctx["stitch"] == 0
    twice = replace(pattern, stitches=pattern.stitches + (Stitch(EdgeRef("front", 1), EdgeRef("back", 0)),))
    multiple = [d for d in validate_pattern(twice) if d.code == "pattern-edge-multiply-stitched"]
    assert len(multiple) == 1 and multiple[0].ctx["panel"] == "front" and multiple[0].ctx["stitches"] == (0, 1)


def test_gathering_bounds_and_twisted_stitches():
    pattern = two_squares()
    long_back = replace(pattern.panels[1], vertices=((0.0, 0.0), (10.0, 0.0), (10.0, 25.0), (0.0, 25.0)))
    warned = _codes(replace(pattern, panels=(pattern.panels[0], long_back)))
    assert "pattern-stitch-gathered" in warned and "pattern-stitch-length-mismatch" not in warned
    longer = replace(long_back, vertices=((0.0, 0.0), (10.0, 0.0), (10.0, 35.0), (0.0, 35.0)))
    assert "pattern-stitch-length-mismatch" in _codes(replace(pattern, panels=(pattern.panels[0], longer)))
    far_twist = replace(pattern.panels[1], translation=(-5.0, 100.0, 19.0))  # back moved next to the front
    twisted = [d for d in validate_pattern(replace(pattern, panels=(pattern.panels[0], far_twist)))
               if d.code == "pattern-stitch-twisted"]
    flipped = replace(pattern, stitches=(replace(pattern.stitches[0], right_wrong=True),))
    assert twisted == []  # start meets end: the ends lie 1 cm apart
    assert "pattern-stitch-twisted" in _codes(replace(flipped, panels=(pattern.panels[0], far_twist)))


def test_diagnostics_use_provenance_when_present():
    program = Location(file="skirt.d2g", line=12, column=5, end_line=12, end_column=30)
    panel = Panel("bow", ((0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)),
                  tuple(Edge(i, (i + 1) % 4, provenance=program if i == 0 else None) for i in range(4)),
                  (0.0, 100.0, 20.0))
    found = [d for d in validate_pattern(Pattern("b", (panel,), ())) if d.code == "pattern-self-intersection"]
    assert found[0].location == program and found[0].ctx["edge"] == 0


def test_diagnostics_of_a_read_file_point_into_it():
    text = dumps(Pattern("t", (square("sq", curvatures={0: Curvature.quadratic(0.5, 2.0)}),), ()))
    pattern, _ = read_pattern(text, "t_specification.json")
    found = [d for d in validate_pattern(pattern) if d.code == "pattern-self-intersection"]
    assert found[0].location.file == "t_specification.json" and found[0].location.line > 1
