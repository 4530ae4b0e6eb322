"""The cut plan: seam allowances measured against the sewing line, notches that match across
seams, hems, darts, grainlines, mirrored pairs and the cut list (docs/print.md)."""

from __future__ import annotations

import math

import pytest
import shapely
from shapely.geometry import LineString, Polygon

from d2gc.pattern.ir import Edge, EdgeRef, Panel, Pattern, Stitch
from d2gc.pattern.pieces import DART, HEM, PrintOptions, build_cut_plan
from print_check import allowance_errors, seam_matching
from print_support import EXAMPLES, example, rectangle, two_rectangles

NAMES = [p.stem for p in EXAMPLES]


def test_a_rectangle_is_cut_on_its_sewing_line_pushed_out_with_square_corners():
    options = PrintOptions(seam_allowance_cm=1.5, hem_allowance_cm=1.5)  # its free bottom edge is a hem
    plan = build_cut_plan(Pattern("one", (rectangle("r", 30, 50),), ()), options)
    cut = Polygon(plan.pieces[0].cutting)
    assert cut.bounds == pytest.approx((-1.5, -1.5, 31.5, 51.5), abs=1e-6)
    assert cut.area == pytest.approx(33 * 53, abs=1e-4)  # mitred (square) corners, not rounded ones
    assert shapely.LinearRing(plan.pieces[0].cutting).is_ccw


def test_a_zero_allowance_edge_is_cut_on_its_sewing_line():
    options = PrintOptions(seam_allowance_cm=1.0, edge_allowances=(("r", 0, 0.0),))
    cut = Polygon(build_cut_plan(Pattern("one", (rectangle("r", 30, 50),), ()), options).pieces[0].cutting)
    assert cut.bounds == pytest.approx((-1.0, 0.0, 31.0, 51.0), abs=1e-6)


@pytest.mark.parametrize("name", NAMES)
def test_the_cutting_line_is_the_sewing_line_offset_by_the_allowance(name):
    errors = allowance_errors(build_cut_plan(example(name)))
    assert errors["uniform_hausdorff_cm"] < 1e-3   # against GEOS's mitred buffer, where one allowance
    assert errors["edge_offset_error_cm"] < 1e-3   # every edge's points: exactly their allowance away
    assert errors["closest_margin_cm"] > -1e-3     # and never closer anywhere
    assert errors["notch_off_cutting_cm"] < 1e-2   # notches start on the cutting line


@pytest.mark.parametrize("name", NAMES)
def test_both_sides_of_every_seam_carry_matching_notches(name):
    pattern = example(name)
    measured = seam_matching(build_cut_plan(pattern), pattern)
    assert measured["seams"] > 0 and measured["notch_pairs"] > 0
    assert measured["max_notch_mismatch_cm"] <= 0.1    # sides of equal length: within 1 mm
    assert measured["max_fraction_mismatch"] < 1e-9    # every seam: at the same fraction of each side
    assert measured["max_notch_arc_error_cm"] < 1e-2   # each notch is where it says on its edge


@pytest.mark.parametrize("right_wrong", [False, True])
def test_a_longer_side_gets_its_notches_at_the_same_fractions(right_wrong):
    """A 60 cm edge gathered onto a 40 cm one: notches at thirds of each, the longer side marked."""
    front = Panel("front", ((0, 0), (20, 0), (20, 60), (0, 60)), tuple(Edge(k, (k + 1) % 4) for k in range(4)))
    band = Panel("band", ((30, 0), (40, 0), (40, 40), (30, 40)), tuple(Edge(k, (k + 1) % 4) for k in range(4)))
    pattern = Pattern("p", (front, band), (Stitch(EdgeRef("front", 1), EdgeRef("band", 3), right_wrong),))
    plan = build_cut_plan(pattern, PrintOptions(notch_spacing_cm=20.0, merge_mirrored=False))
    assert sorted(n.arc_cm for n in plan.pieces[0].notches) == pytest.approx([20.0, 40.0])
    assert sorted(n.arc_cm for n in plan.pieces[1].notches) == pytest.approx([40 / 3, 80 / 3])
    assert plan.seams[0].gathered and [g.kind for g in plan.pieces[0].gathers] == ["gather"]
    assert plan.pieces[0].gathers[0].to_cm == pytest.approx(40.0)
    assert all(n.stitch == 1 for p in plan.pieces for n in p.notches)


def test_a_gathered_seam_is_marked_and_notched_in_proportion():
    plan = build_cut_plan(example("tiered-skirt"))
    gathered = [s for s in plan.seams if s.gathered]
    assert gathered
    for seam in gathered:
        assert seam.notches_a and [v / seam.length_a for v in seam.notches_a] == pytest.approx(
            [v / seam.length_b for v in seam.notches_b])
    marks = [(p.name, g) for p in plan.pieces for g in p.gathers if g.kind == "gather"]
    assert marks and all(g.from_cm > g.to_cm for _, g in marks)


def test_hems_get_the_deeper_allowance():
    plan = build_cut_plan(example("skirt-with-waistband"), PrintOptions(seam_allowance_cm=1.0, hem_allowance_cm=4.0))
    front = next(p for p in plan.pieces if p.name == "skirt_front")
    hems = [e for e in front.edges if e.kind == HEM]
    assert len(hems) == 1 and hems[0].allowance == 4.0
    cutting = LineString(list(front.cutting) + [front.cutting[0]])
    middle = LineString(hems[0].points).interpolate(0.5, normalized=True)
    assert cutting.distance(middle) == pytest.approx(4.0, abs=1e-3)
    assert {e.allowance for e in front.edges if e.kind != HEM} == {1.0}


def test_darts_are_folded_not_cut_and_their_points_marked():
    plan = build_cut_plan(example("pants"))
    back = next(p for p in plan.pieces if p.name == "pant_b_r")
    assert len(back.darts) == 2 and sum(e.kind == DART for e in back.edges) == 4
    cut = Polygon(back.cutting)
    for dart in back.darts:  # the dart's point lies inside the cut piece: the wedge is not cut out
        assert cut.contains(shapely.Point(dart.apex).buffer(0.5))


def test_grainlines_run_with_the_garment_vertical_and_along_the_arm():
    plan = build_cut_plan(example("hoodie"))
    by_name = {p.name: p for p in plan.pieces}
    (x0, y0), (x1, y1) = by_name["right_ftorso"].grainline
    assert abs(x1 - x0) < 1e-6 and abs(y1 - y0) > 20          # the torso's own vertical
    (x0, y0), (x1, y1) = by_name["right_sleeve_f"].grainline   # GarmentCode lays the sleeve along x
    assert abs(y1 - y0) < 0.05 * abs(x1 - x0) and abs(x1 - x0) > 20
    for piece in plan.pieces:
        assert piece.grainline is not None
        assert Polygon(piece.sewing).buffer(1e-6).contains(LineString(piece.grainline))


def test_mirror_images_are_printed_once_and_cut_as_a_pair():
    plan = build_cut_plan(example("hoodie"))
    pairs = {p.name: p.cut.twin for p in plan.pieces if p.cut.mirrored}
    assert pairs["right_sleeve_f"] == "left_sleeve_f" and pairs["right_hood"] == "left_hood"
    assert all(p.cut.count == 2 for p in plan.pieces if p.cut.mirrored)
    unmerged = build_cut_plan(example("hoodie"), PrintOptions(merge_mirrored=False))
    assert len(unmerged.pieces) == 14 and sum(p.cut.count for p in plan.pieces) == 14


def test_the_cut_list_names_every_piece_and_its_allowances():
    plan = build_cut_plan(example("skirt-with-waistband"))
    rows = plan.cut_list()
    assert [r["piece"] for r in rows] == ["skirt_front", "skirt_back", "wb_front", "wb_back"]
    assert rows[0]["hem_allowance_cm"] == [3.0] and rows[2]["hem_allowance_cm"] == []
    assert plan.size.startswith("body mean_all: height")
    assert plan.size_code == "H172 B100 W84 Hp103"  # on every label and as AAMA's Size:


def test_the_two_sides_of_a_tube_match_and_its_pieces_are_twins():
    plan = build_cut_plan(two_rectangles())
    assert len(plan.pieces) == 1 and plan.pieces[0].cut.count == 2  # identical pieces: one drawn, cut twice
    unmerged = build_cut_plan(two_rectangles(), PrintOptions(merge_mirrored=False))
    assert [len(p.notches) for p in unmerged.pieces] == [6, 6]
    for seam in unmerged.seams:
        assert seam.length_a == seam.length_b == 50 and seam.notches_a == seam.notches_b


def test_an_unclosed_panel_of_an_invalid_pattern_is_kept_without_markings():
    broken = Panel("broken", ((0, 0), (10, 0), (10, 10)), (Edge(0, 1), Edge(1, 2)))
    plan = build_cut_plan(Pattern("bad", (broken,), ()), invalid=("pattern-panel-open",))
    assert plan.pieces[0].edges == () and plan.pieces[0].cutting == ((0, 0), (10, 0), (10, 10))
    assert plan.invalid == ("pattern-panel-open",)


def test_a_deep_hem_running_into_a_seam_at_a_shallow_turn_keeps_its_corner_covered():
    """The side seam (1 cm) turns 14 degrees into a hem (3 cm): their offset lines meet far away,
    and the cutting line once ran through the corner itself (a crack in the allowance)."""
    vertices = ((4.5, 32.0), (0.0, 0.0), (2.2, -20.0), (30.0, -20.0), (30.0, 32.0))
    panel = Panel("p", vertices, tuple(Edge(k, (k + 1) % 5) for k in range(5)))
    options = PrintOptions(seam_allowance_cm=1.0, edge_allowances=(("p", 1, 3.0), ("p", 2, 1.0)))
    piece = build_cut_plan(Pattern("one", (panel,), ()), options).pieces[0]
    cutting = LineString(list(piece.cutting) + [piece.cutting[0]])
    assert cutting.distance(shapely.Point(0.0, 0.0)) >= 1.0 - 1e-6
    side, hem = LineString(vertices[:2]), LineString(vertices[1:3])
    assert cutting.distance(side.interpolate(0.5, normalized=True)) == pytest.approx(1.0, abs=1e-6)
    assert cutting.distance(hem.interpolate(0.5, normalized=True)) == pytest.approx(3.0, abs=1e-6)


def test_notches_in_a_slit_narrower_than_two_allowances_are_marked_on_the_sewing_line():
    """A godet slit 1 cm wide: the two sides' allowances overlap, the cut bridges the slit, and
    its notches cannot be cut from the cutting line."""
    body = Panel("body", ((0, 0), (40, 0), (40, 50), (20.5, 50), (20, 20), (19.5, 50), (0, 50)),
                 tuple(Edge(k, (k + 1) % 7) for k in range(7)))
    godet = Panel("godet", ((60, 0), (90, 0), (75, 29.0)), tuple(Edge(k, (k + 1) % 3) for k in range(3)))
    pattern = Pattern("g", (body, godet), (Stitch(EdgeRef("body", 3), EdgeRef("godet", 1)),
                                           Stitch(EdgeRef("body", 4), EdgeRef("godet", 2))))
    piece = build_cut_plan(pattern).pieces[0]
    slit = [n for n in piece.notches if n.edge in (3, 4)]
    assert slit and not any(n.on_cut for n in slit)
    assert all(n.on_cut for n in piece.notches if n.edge not in (3, 4))
    from d2gc.pattern.emit.drawing import notch_segment

    a, b = notch_segment(slit[0])  # a tick across the sewing line, centred on it
    assert math.dist(a, slit[0].sewing) == pytest.approx(math.dist(b, slit[0].sewing))


def test_a_piece_whose_sewing_line_crosses_itself_says_so():
    bow = Panel("bow", ((0, 0), (20, 20), (20, 0), (0, 20)), tuple(Edge(k, (k + 1) % 4) for k in range(4)))
    plan = build_cut_plan(Pattern("b", (bow,), ()))
    assert plan.pieces[0].crossed and plan.cut_list()[0]["outline_crosses_itself"]
    from d2gc.pattern.emit.drawing import label_lines

    assert label_lines(plan.pieces[0], plan)[-1] == "CHECK: the sewing line crosses itself"
    assert not build_cut_plan(example("t-shirt")).pieces[0].crossed
