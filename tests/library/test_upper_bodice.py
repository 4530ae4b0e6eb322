"""The upper garments (library/bodice.d2g, necklines, armholes, collars) against upper.md.

Numbers asserted here are GarmentCode's own output as the construction notes quote it
(upper.md §14, mean_all body, the built-in default body)."""

from pathlib import Path

import pytest

from d2gc.pipeline import compile_design
from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design

ENTRY = Path(__file__).resolve().parent / "upper_only.d2g"


def build(**changes):
    design = default_design().with_values({"meta.upper": "FittedShirt", **changes})
    result = compile_design(design, default_body(), program=ENTRY)
    return result


def panels(result):
    return {p.name: p for p in result.pattern.panels}


def errors(result):
    return [d for d in result.diagnostics if d.severity.name == "ERROR"]


def close(points, expected, tol=1e-5):
    assert len(points) == len(expected)
    for p, q in zip(points, expected):
        assert abs(p[0] - q[0]) < tol and abs(p[1] - q[1]) < tol, (p, q)


def test_fitted_front_matches_garmentcode_worked_example():
    result = build()
    assert not errors(result)
    front = panels(result)["right_ftorso"]
    close(front.vertices, [(0, 0), (0, 31.497327), (-10.8188, 43.505598), (-17.068593, 41.021321),
                           (-24.461089, 22.579841), (-26.0823, 17.902867), (-13.003469, 16.068367),
                           (-26.0823, 14.233867), (-24.9212, 0), (-10.79535, 0), (-9.63425, 12.757752),
                           (-8.47315, 0)])
    close([front.translation[:2]], [(0, 97.857756)])
    assert front.translation[2] == 30
    assert front.edges[1].curvature.kind == "circle"
    assert abs(front.edges[1].curvature.params[0] - 10.877711) < 1e-5
    assert tuple(front.edges[1].curvature.params[1:]) == (0, 0)
    assert front.edges[1].label == "right_collar" and front.edges[3].label == "right_armhole"
    close(front.edges[3].curvature.params, [(0.5, 0.2), (0.8, 0.35)], 1e-12)


def test_fitted_back_matches_garmentcode_worked_example():
    back = panels(build())["right_btorso"]
    close(back.vertices, [(0, 0.368892), (-6.834173, 0.175655), (-8.486933, 12.065376), (-8.609766, 0.061960),
                          (-13.149513, -0.348494), (-15.282782, 10.242436), (-14.916718, -0.555),
                          (-23.126358, -2), (-23.83805, 12.233867), (-23.83805, 16.847317), (-17.2284, 35.288797),
                          (-10.8188, 37.836598), (0, 32.661478)])
    close([back.translation[:2]], [(0, 103.895647)])
    assert back.translation[2] == -25
    assert back.edges[11].curvature.params[2] == 1  # the back neck arc bulges the other way


def test_symmetric_left_half_is_the_mirror():
    result = build()
    by_name = panels(result)
    right, left = by_name["right_ftorso"], by_name["left_ftorso"]
    assert left.vertices[0] == right.vertices[0]
    close(left.vertices[1:], [(-x, y) for x, y in reversed(right.vertices[1:])])
    assert left.translation == (-right.translation[0], right.translation[1], right.translation[2])
    # per half 4 darts (2 front, 2 back), the shoulder, the side (2 edges); two centre seams
    assert len(result.pattern.stitches) == 2 * (4 + 1 + 2) + 2


def test_loose_back_matches_the_t_shirt_example():
    result = build(**{"meta.upper": "Shirt", "shirt.width": 1.05, "shirt.flare": 1.0, "shirt.length": 1.2,
                      "collar.width": 0.2, "collar.fc_depth": 0.4, "collar.bc_depth": 0.0})
    assert not errors(result)
    back = panels(result)["right_btorso"]
    close(back.vertices, [(0, 0), (-25.029953, 0), (-25.029953, 28.929178), (-17.2284, 47.370658),
                          (-10.8188, 49.918458), (0, 44.26956)])
    close([back.translation[:2]], [(0, 91.444895)])


@pytest.mark.parametrize("style,edges", [("CircleNeckHalf", 1), ("CurvyNeckHalf", 1), ("VNeckHalf", 1),
                                         ("SquareNeckHalf", 2), ("TrapezoidNeckHalf", 2),
                                         ("CircleArcNeckHalf", 1), ("Bezier2NeckHalf", 1)])
def test_every_neckline_is_cut_and_labelled(style, edges):
    result = build(**{"collar.f_collar": style, "collar.b_collar": style})
    assert not errors(result)
    for name in ("right_ftorso", "right_btorso"):
        labelled = [e for e in panels(result)[name].edges if e.label == "right_collar"]
        assert len(labelled) == edges


@pytest.mark.parametrize("shape,edges", [("ArmholeCurve", 1), ("ArmholeSquare", 2), ("ArmholeAngle", 2)])
def test_every_sleeveless_armhole_is_cut_and_labelled(shape, edges):
    result = build(**{"sleeve.armhole_shape": shape, "meta.upper": "Shirt"})
    assert not errors(result)
    for name in ("right_ftorso", "left_btorso"):
        tag = name.split("_")[0]
        assert len([e for e in panels(result)[name].edges if e.label == f"{tag}_armhole"]) == edges


def test_square_armhole_is_exactly_incl_by_depth():
    back = panels(build(**{"sleeve.armhole_shape": "ArmholeSquare"}))["right_btorso"]
    arm = [k for k, e in enumerate(back.edges) if e.label == "right_armhole"]
    assert len(arm) == 2
    start, mid, end = (back.vertices[back.edges[arm[0]].start], back.vertices[back.edges[arm[0]].end],
                       back.vertices[back.edges[arm[1]].end])
    assert abs(mid[1] - start[1]) < 1e-9  # horizontal bottom, then vertical
    assert abs(end[0] - mid[0]) < 1e-9
    assert abs((end[1] - start[1]) - 18.44148) < 1e-4  # c_w (upper.md §14.1)


@pytest.mark.parametrize("style,extra", [("Turtle", {"right_collar_front", "right_collar_back"}),
                                         ("SimpleLapel", {"right_collar_front", "right_collar_back"}),
                                         ("Hood2Panels", {"right_hood"})])
def test_collar_components_make_their_panels(style, extra):
    result = build(**{"collar.component.style": style})
    assert not errors(result)
    names = set(panels(result))
    assert extra <= names
    assert {n.replace("right", "left") for n in extra} <= names


def test_turtle_bands_span_the_neckline():
    result = build(**{"collar.component.style": "Turtle", "collar.component.depth": 7})
    by_name = panels(result)
    band = by_name["right_collar_front"]
    assert band.vertices[2][1] == 7
    front_neck = [e for e in by_name["right_ftorso"].edges if e.label == "right_collar"]
    assert len(front_neck) == 1


def test_folded_lapel_back_is_rotated():
    result = build(**{"collar.component.style": "SimpleLapel", "collar.component.lapel_standing": False})
    by_name = panels(result)
    assert [round(a, 6) for a in by_name["right_collar_back"].rotation] == [90, 45, 0]
    assert [round(a, 6) for a in by_name["left_collar_back"].rotation] == [90, -45, 0]


def test_hood_bottom_meets_the_neckline_length_and_is_horizontal_at_its_ends():
    from d2gc.runtime import geometry as g
    result = build(**{"collar.component.style": "Hood2Panels"})
    by_name = panels(result)
    hood = by_name["right_hood"]
    necks = [e for p in ("right_ftorso", "right_btorso") for e in by_name[p].edges if e.label == "right_collar"]

    def edge_len(panel, e):
        return g.edge_length(panel.vertices[e.start], panel.vertices[e.end], e.curvature)
    neck_lengths = sorted(edge_len(by_name[p], e) for p in ("right_ftorso", "right_btorso")
                          for e in by_name[p].edges if e.label == "right_collar")
    hood_lengths = sorted(edge_len(hood, e) for e in hood.edges[:2])
    assert len(necks) == 2
    for a, b in zip(neck_lengths, hood_lengths):
        assert abs(a - b) < 1e-9
    for e in hood.edges[:2]:
        a, b = hood.vertices[e.start], hood.vertices[e.end]
        for t in (0.0, 1.0):
            tangent = g.edge_tangent(a, b, e.curvature, t)
            assert abs(tangent[1]) < 1e-9 and tangent[0] > 0


def test_strapless_fitted_top_has_no_armhole_or_neckline():
    result = build(**{"shirt.strapless": True})
    assert not errors(result)
    for name in ("right_ftorso", "right_btorso", "left_ftorso"):
        labels = [e.label for e in panels(result)[name].edges if e.label]
        assert labels == ["strapless_top"]
    # darts and side seams only (no shoulder seam), two centre seams
    assert len(result.pattern.stitches) == 2 * (4 + 2) + 2


def test_strapless_is_ignored_by_the_loose_shirt():
    result = build(**{"shirt.strapless": True, "meta.upper": "Shirt"})
    labels = {e.label for e in panels(result)["right_ftorso"].edges if e.label}
    assert labels == {"right_collar", "right_armhole"}


def test_asymmetric_halves_read_the_left_design():
    result = build(**{"left.enable_asym": True, "left.shirt.strapless": True, "collar.component.style": "Turtle",
                      "left.collar.f_collar": "VNeckHalf"})
    assert not errors(result)
    names = set(panels(result))
    assert names == {"right_ftorso", "right_btorso", "left_ftorso", "left_btorso"}  # no collar panels
    left = [e.label for e in panels(result)["left_ftorso"].edges if e.label]
    assert left == ["strapless_top"]


def test_sleeved_halves_hand_their_armholes_to_the_sleeve():
    # the sleeve component (sleeves.d2g) plugs into BodiceHalf's hook; without it the design
    # is refused with a message saying so
    result = build(**{"sleeve.sleeveless": False})
    if result.pattern is None:
        assert any("sleeve" in d.message for d in errors(result))
        return
    names = set(panels(result))
    assert {"right_ftorso", "right_btorso", "left_ftorso", "left_btorso"} <= names
    assert any("sleeve" in n for n in names)


def test_too_wide_neck_on_a_flared_shirt_fails_like_garmentcode():
    # upper.md §12 (b): the neckline no longer fits the shoulder that the armhole leaves
    result = build(**{"meta.upper": "Shirt", "collar.width": 1.0, "shirt.flare": 1.5, "shirt.width": 1.0,
                      "sleeve.connecting_width": 1.0})
    assert result.pattern is None
    problem = [d for d in result.diagnostics if d.code == "geometry-error"]
    assert problem and "neckline does not fit" in problem[0].message
