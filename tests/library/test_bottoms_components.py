"""The bottoms library's components and built-ins, on their own (no corpus needed)."""

from pathlib import Path

import pytest

from d2gc.runtime.builtins import bottoms as bb
from d2gc.runtime.builtins import REGISTRY
from d2gc.runtime.operators import Edge
from d2gc.pipeline import compile_design
from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design


class _Ctx:
    """What a pure built-in needs of the evaluator: where it was called."""
    location = None


def _bottom(**changes):
    values = {"meta.upper": None, "meta.wb": None}
    values.update(changes)
    return default_design().with_values(values)


def _panels(result):
    assert result.pattern is not None, [d.message for d in result.diagnostics]
    return {p.name: p for p in result.pattern.panels}


def test_curve_from_tangents_reproduces_garmentcodes_single_tangent_fit():
    # bottoms.md Appendix A, "pencil right_top"
    edge = bb._curve_from_tangents(_Ctx(), (0.0, 34.1265), (2.0254, 57.6065), (0, 1), None, (0.5, 0))
    (u, w), = edge.curvature.params
    assert u == pytest.approx(0.4980467694277791, abs=1e-9)
    assert w == pytest.approx(0.042961828799256384, abs=1e-9)


def test_curve_from_tangents_needs_a_direction():
    with pytest.raises(bb.BuiltinError):
        bb._curve_from_tangents(_Ctx(), (0.0, 0.0), (1.0, 1.0), None, None)


def test_cut_into_a_straight_edge_centres_the_opening():
    # Appendix A: dart of width 3 and side 10 into (0,0)->(40,0) at 15 (exact optimum 13.5 / 15 / 16.5)
    base = Edge((0.0, 0.0), (40.0, 0.0))
    shape = [Edge((0.0, 0.0), (1.5, -9.886859966642595)), Edge((1.5, -9.886859966642595), (3.0, 0.0))]
    new, sides, pieces = bb._cut_into(_Ctx(), base, shape, 15.0, True)
    assert len(new) == 4 and len(sides) == 2 and len(pieces) == 2
    assert sides[0].start == pytest.approx((13.5, 0.0), abs=1e-6)
    assert sides[0].end == pytest.approx((15.0, -9.886859966642595), abs=1e-6)
    assert sides[1].end == pytest.approx((16.5, 0.0), abs=1e-6)
    assert pieces[0].start == (0.0, 0.0) and pieces[1].end == (40.0, 0.0)


def test_cut_snapped_to_the_end_of_an_arc_keeps_the_loop_closed():
    arc = REGISTRY["arc"].impl(_Ctx(), (30.0, 0.0), (-30.0, 0.0), 45.0, False, False)
    shape = [Edge((0.0, 0.0), (3.0, -12.0)), Edge((3.0, -12.0), (6.0, 0.0))]
    new, sides, pieces = bb._cut_into(_Ctx(), arc, shape, arc.length() - 3.0, True)
    assert len(pieces) == 1 and len(sides) == 2
    assert sides[-1].end == arc.end  # the base's own vertex, as in GarmentCode
    assert pieces[0].start == arc.start and pieces[0].end == sides[0].start


def test_cut_that_does_not_fit_is_empty_when_not_strict():
    base = Edge((0.0, 0.0), (4.0, 0.0))
    shape = [Edge((0.0, 0.0), (5.0, -2.0)), Edge((5.0, -2.0), (10.0, 0.0))]
    assert bb._cut_into(_Ctx(), base, shape, 2.0, True, strict=False) == []
    with pytest.raises(bb.GeometryError):
        bb._cut_into(_Ctx(), base, shape, 2.0, True)


def test_fitted_waistband_matches_the_worked_example():
    # bottoms.md §7.2: mean_all, defaults, no lower garment -> rise 0.8, radii 237.809 / 242.506
    panels = _panels(compile_design(_bottom(**{"meta.bottom": None, "meta.wb": "FittedWB"}), default_body()))
    assert set(panels) == {"wb_front", "wb_back"}
    radii = sorted(e.curvature.params[0] for e in panels["wb_front"].edges if e.curvature is not None)
    assert radii == pytest.approx([237.809, 242.506], abs=2e-3)


def test_pants_with_band_skirt_cuffs_have_garmentcodes_panels():
    design = _bottom(**{"meta.bottom": "Pants", "pants.cuff.type": "CuffBandSkirt"})
    panels = _panels(compile_design(design, default_body()))
    expected = {f"pant_{fb}_{side}" for fb in "fb" for side in "rl"}
    expected |= {f"pant_{side}_cuff{part}_{fb}" for side in "rl" for part in ("", "_skirt") for fb in "fb"}
    assert set(panels) == expected
    assert panels["pant_f_l"].translation[0] > 0 > panels["pant_f_r"].translation[0]  # the left half is mirrored
    assert all(p.label == "leg" for p in panels.values())


def test_godet_inserts_are_named_after_their_panel():
    design = _bottom(**{"meta.bottom": "GodetSkirt", "godet-skirt.num_inserts": 8})
    panels = _panels(compile_design(design, default_body()))
    inserts = sorted(n for n in panels if n.startswith("ins_"))
    assert inserts == [f"ins_skirt_{fb}_{k}" for fb in ("back", "front") for k in range(4)]


def test_tiers_are_tagged():
    design = _bottom(**{"meta.bottom": "SkirtLevels", "levels-skirt.num_levels": 3,
                        "levels-skirt.level": "SkirtCircle"})
    panels = _panels(compile_design(design, default_body()))
    assert {"skirt_front", "skirt_back", "skirt_front_0", "skirt_back_2"} <= set(panels)
    assert len(panels) == 8


def test_sun_side_cut_becomes_part_of_the_side_seam():
    plain = _panels(compile_design(_bottom(**{"meta.bottom": "PencilSkirt"}), default_body()))
    sun = _panels(compile_design(_bottom(**{"meta.bottom": "PencilSkirt", "pencil-skirt.style_side_cut": "Sun"}),
                                 default_body()))
    # six rays: 12 shape edges and one more piece of the seam, in both panels
    assert len(sun["skirt_front"].edges) == len(plain["skirt_front"].edges) + 13
    assert len(sun["skirt_back"].edges) == len(plain["skirt_back"].edges) + 13


def test_siggraph_logo_side_cut_is_a_clear_diagnostic():
    design = _bottom(**{"meta.bottom": "PencilSkirt", "pencil-skirt.style_side_cut": "SIGGRAPH_logo"})
    result = compile_design(design, default_body())
    assert result.pattern is None
    (problem,) = [d for d in result.diagnostics if d.is_error]
    assert problem.code == "eval-failed"
    assert "SIGGRAPH_logo" in problem.message and "Sun" in problem.message
    assert problem.location.file.endswith("pencil.d2g")


def test_cuffs_are_callable_by_other_components(tmp_path: Path):
    # how a sleeve author uses them: a cuff of 30 cm circumference, 10 cm long, half band, half skirt
    entry = tmp_path / "entry.d2g"
    entry.write_text(
        'import "cuffs.d2g" as cuffs\n'
        'component Garment() {\n'
        '  let cuff = cuffs.Cuff("CuffBandSkirt", "sl_right", 30 cm, 10 cm, 0.5, 1.2, 1.0)\n'
        '  label(cuff, "arm")\n'
        '}\n')
    result = compile_design(default_design(), default_body(), program=entry)
    panels = _panels(result)
    assert set(panels) == {"sl_right_cuff_f", "sl_right_cuff_b", "sl_right_cuff_skirt_f", "sl_right_cuff_skirt_b"}
    band = panels["sl_right_cuff_b"]
    xs = [x for x, _ in band.vertices]
    ys = [y for _, y in band.vertices]
    assert max(xs) - min(xs) == pytest.approx(15.0) and max(ys) - min(ys) == pytest.approx(5.0)
    assert len(result.pattern.stitches) == 6  # side seams of band and skirt, band↔skirt front and back


def test_a_cuff_without_length_is_a_diagnostic():
    design = _bottom(**{"meta.bottom": "Pants", "pants.length": 0.2, "pants.cuff.type": "CuffBand"})
    result = compile_design(design, default_body())
    assert result.pattern is None
    (problem,) = [d for d in result.diagnostics if d.is_error]
    assert problem.code == "eval-failed" and "pants.length" in problem.message
    assert problem.location.file.endswith("pants.d2g")
