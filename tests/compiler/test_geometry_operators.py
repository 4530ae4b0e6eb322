"""Edge values, chains and GarmentCode's operators against the construction notes' numbers."""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from d2gc.runtime.geometry import ARC_HALF_CIRCLE_TOL, GeometryError, circle_geometry
from d2gc.pattern.ir import Curvature
from d2gc.runtime.operators import (
    Edge,
    add_dart,
    chain_cells,
    chain_from_verts,
    chain_length,
    chain_linearized,
    close_loop,
    curve_from_tangents,
    curve_match_tangents,
    cut_corner,
    cut_into_edge,
    dart_shape_depth,
    dart_shape_side,
    extend_chain,
    reflect_chain,
    reverse_chain,
    rotate_chain,
    side_with_cut,
    tangent_ray_intersection,
)

coord = st.floats(-100, 100, allow_nan=False, allow_infinity=False)
point = st.tuples(coord, coord)
rel = st.tuples(st.floats(-0.5, 1.5), st.floats(-1, 1))


@st.composite
def segs(draw):
    a, b = draw(point), draw(point)
    if math.dist(a, b) < 1.0:
        b = (a[0] + 5.0, a[1] - 3.0)
    kind = draw(st.sampled_from(["line", "quadratic", "cubic", "circle"]))
    if kind == "line":
        return Edge.line(a, b)
    if kind == "quadratic":
        return Edge.quadratic(a, b, draw(rel))
    if kind == "cubic":
        return Edge.cubic(a, b, draw(rel), draw(rel))
    chord = math.dist(a, b)
    radius = chord / 2 * draw(st.floats(1.05, 5))
    return Edge.arc(a, b, radius, draw(st.booleans()), draw(st.booleans()))


def close_pt(p, q, tol=1e-9):
    return math.dist(p, q) <= tol


# ---------------------------------------------------------------- Edge properties


@settings(max_examples=60, deadline=None)
@given(segs())
def test_reverse_twice_is_identity(seg):
    back = seg.reversed().reversed()
    assert back.start == seg.start and back.end == seg.end
    if seg.curvature is None:
        assert back.curvature is None
    elif seg.kind == "circle":
        assert back.curvature == seg.curvature
    else:
        assert back.kind == seg.kind
        for p, q in zip(back.curvature.params, seg.curvature.params):
            assert p == pytest.approx(q, abs=1e-12)
    assert seg.reversed().length() == pytest.approx(seg.length(), rel=1e-9)
    assert close_pt(seg.reversed().point(0.3), seg.point(0.7), 1e-7)


@settings(max_examples=60, deadline=None)
@given(segs(), point, point)
def test_reflect_twice_is_identity_and_mirrors_points(seg, a, b):
    if math.dist(a, b) < 1e-2:
        return
    once = seg.reflected(a, b)
    twice = once.reflected(a, b)
    assert close_pt(twice.start, seg.start, 1e-9) and close_pt(twice.end, seg.end, 1e-9)
    assert once.length() == pytest.approx(seg.length(), rel=1e-7)
    # the mirrored curve passes through the mirrored points
    from d2gc.runtime.operators import reflect_point

    assert close_pt(once.point(0.4), reflect_point(seg.point(0.4), a, b), 1e-6)


def _snapped_to_half_circle(seg: Edge, piece: Edge) -> bool:
    """GarmentCode rebuilds every arc piece from its chord and the arc's radius (bottoms.md §2.5, §2.7), and
    a chord within |r² − ℓ²/4| < 1e-3 of a diameter is taken as an exact half circle."""
    if seg.kind != "circle":
        return False
    _, r, _, _ = circle_geometry(seg.start, seg.end, *seg.curvature.params)
    chord = math.dist(piece.start, piece.end)
    return abs(r * r - chord * chord / 4) < ARC_HALF_CIRCLE_TOL


# |r² − ℓ²/4| = r²·cos²(θ/2) < 1e-3 puts a snapped piece's sweep θ within 2·√1e-3 / r of π, so its
# length moves by at most about 2·√1e-3 ≈ 0.063 cm whatever the radius.
HALF_CIRCLE_SNAP_CM = 2 * math.sqrt(ARC_HALF_CIRCLE_TOL) + 1e-6


@settings(max_examples=50, deadline=None)
@given(segs(), st.lists(st.floats(0.05, 1.0), min_size=1, max_size=4), st.sampled_from(["length", "param"]))
# a piece of this near-full arc sweeps 179.8°: GarmentCode (and d2gc) make it an exact half circle
@example(Edge((0.0, 0.0), (5.0, -3.0), Curvature("circle", (12.390772776546262, True, False))),
         [1.0, 0.2578125, 0.2578125, 0.3359375], "length")
def test_split_preserves_length_and_chain(seg, weights, by):
    fractions = [w / sum(weights) for w in weights]
    pieces = seg.split(fractions, by=by)
    assert len(pieces) == len(fractions)
    assert pieces[0].start == seg.start and pieces[-1].end == seg.end
    assert all(p.end == q.start for p, q in zip(pieces, pieces[1:]))
    assert all(p.label is None for p in pieces)
    snapped = [_snapped_to_half_circle(seg, p) for p in pieces]
    slack = HALF_CIRCLE_SNAP_CM * sum(snapped)
    assert sum(p.length() for p in pieces) == pytest.approx(seg.length(), rel=1e-7, abs=slack or 1e-12)
    if by == "length" or seg.kind in ("line", "circle"):
        for piece, f, snap in zip(pieces, fractions, snapped):
            tol = HALF_CIRCLE_SNAP_CM if snap else 1e-9
            assert piece.length() == pytest.approx(f * seg.length(), rel=1e-6, abs=tol)


@settings(max_examples=40, deadline=None)
@given(segs(), point, st.floats(-3.2, 3.2))
def test_rigid_motions_keep_shape(seg, v, angle):
    moved = seg.translated(v).rotated(angle, (1.0, 2.0))
    assert moved.length() == pytest.approx(seg.length(), rel=1e-9)
    assert moved.curvature == seg.curvature


def test_split_examples():
    line = Edge.line((0, 0), (10, 0), label="hem")
    assert [p.end for p in line.split([0.25, 0.75])] == [(2.5, 0), (10, 0)]
    with pytest.raises(GeometryError) as err:
        line.split([0.5, 0.4])
    assert err.value.reason == "split-fractions-do-not-sum-to-one"
    arc = Edge.arc((0, 0), (10, 0), 5.0, False, True)  # half circle
    halves = arc.split([0.5, 0.5])
    # GarmentCode's half circles are ill-conditioned (Heron radius round trip): ~1e-7 cm noise
    assert halves[0].end == pytest.approx((5, -5), abs=1e-6)
    assert all(h.curvature.params[2] is True for h in halves)
    assert halves[0].curvature.params[0] == pytest.approx(5.0, rel=1e-9)
    cubic = Edge.cubic((0, 0), (10, 0), (0.2, 0.5), (0.7, -0.3))
    a, b = cubic.split_at(0.3)
    assert close_pt(a.end, cubic.point(0.3), 1e-12)
    assert close_pt(a.point(0.5), cubic.point(0.15), 1e-9)
    assert close_pt(b.point(0.5), cubic.point(0.65), 1e-9)


def test_edge_refuses_coincident_ends():
    with pytest.raises(GeometryError) as err:
        Edge.line((1.0, 1.0), (1.00005, 0.99995))
    assert err.value.reason == "edge-ends-coincide"


def test_linearize_defaults():
    assert Edge.line((0, 0), (4, 0)).linearize() == ()
    assert Edge.line((0, 0), (4, 0)).linearize(3) == ((1, 0), (2, 0), (3, 0))
    quad = Edge.quadratic((0, 0), (10, 0), (0.5, 0.5))
    pts = quad.linearize()
    assert len(pts) == 9
    full = [quad.start, *pts, quad.end]
    steps = [math.dist(p, q) for p, q in zip(full, full[1:])]
    assert max(steps) / min(steps) < 1.02  # arc-length uniform
    arc = Edge.arc((0, 0), (2, 0), 1.0, False, False)
    assert arc.linearize(1)[0] == pytest.approx((1, 1))


def test_arc_constructors():
    arc = Edge.arc_from_angle((0, 0), (2, 0), math.pi / 2, right=True)
    r, large, right = arc.curvature.params
    assert r == pytest.approx(math.sqrt(2)) and not large and right
    assert arc.length() == pytest.approx(math.sqrt(2) * math.pi / 2)
    through = Edge.arc_through((0, 0), (4, 0), (2, 2))
    assert through.curvature.params[0] == pytest.approx(2) and through.point(0.5) == pytest.approx((2, 2))
    rel_q = Edge.arc_through((0, 0), (4, 0), (0.5, -0.5), relative=True)
    assert rel_q.point(0.5) == pytest.approx((2, -2))
    # with_ends keeps GarmentCode's control y: the arc scales with its chord
    bigger = arc.with_ends((0, 0), (4, 0))
    assert bigger.curvature.params[0] == pytest.approx(2 * math.sqrt(2))


def test_bezier_constructors_absolute_and_relative():
    a = Edge.cubic((0, 0), (10, 0), (2, 3), (8, -1), relative=False)
    (u1, w1), (u2, w2) = a.curvature.params
    assert (u1, w1, u2, w2) == pytest.approx((0.2, 0.3, 0.8, -0.1))
    assert a.controls()[1] == pytest.approx((2, 3))
    q = Edge.quadratic((0, 0), (0, 10), (0.5, 0.2))
    assert q.controls()[1] == pytest.approx((-2, 5))


# ---------------------------------------------------------------- chains


def test_chain_helpers():
    loop = chain_from_verts([(0, 0), (4, 0), (4, 3)], loop=True)
    assert len(loop) == 3 and chain_cells(loop) == ((0, 0), (4, 0), (4, 3))
    assert chain_length(loop) == pytest.approx(12)
    assert close_loop(chain_from_verts([(0, 0), (4, 0), (4, 3)])) == loop
    rev = reverse_chain(loop)
    assert chain_cells(rev) == ((0, 0), (4, 3), (4, 0))
    rot = rotate_chain(chain_from_verts([(1, 1), (2, 1)]), math.pi / 2)
    assert rot[0].start == (1, 1) and rot[0].end == pytest.approx((1, 2))
    mirrored = reflect_chain(chain_from_verts([(1, 1), (2, 3)]), (0, 0), (0, 1))
    assert mirrored[0].start == pytest.approx((-1, 1)) and mirrored[0].end == pytest.approx((-2, 3))
    assert len(chain_linearized(loop)) == 3
    assert len(chain_linearized(loop, 3)) == 12


def test_side_with_cut_and_darts():
    side = side_with_cut((0, 0), (0, 10), 0.2, 0.1)
    assert chain_cells(side) == ((0, 0), (0, 2), (0, 9), (0, 10))
    assert len(side_with_cut((0, 0), (0, 10))) == 1
    dart = dart_shape_side(3, 10)
    assert chain_cells(dart)[1] == pytest.approx((1.5, -9.886859966642595))
    assert chain_cells(dart_shape_depth(3, 10))[1] == (1.5, -10)
    with pytest.raises(GeometryError) as err:
        dart_shape_side(4, 1.5)
    assert err.value.reason == "dart-not-a-triangle"


def test_extend_chain_stretches_along_chord():
    chain = (Edge.cubic((0, 0), (10, 0), (0.3, 0.2), (0.6, -0.2)),)
    out = extend_chain(chain, 1.2)
    assert out[0].end == pytest.approx((12, 0)) and out[0].curvature == chain[0].curvature


# ---------------------------------------------------------------- bottoms.md Appendix A


CURVE_VECTORS = [
    ((0, 34.1265), (2.0254, 57.6065), (0, 1), None, (0.5, 0), (0.4980467694277791, 0.042961828799256384)),
    ((-7.7611, 0), (0, 34.1265), None, (0, 1), (0.75, 0), (0.7528660905386234, -0.05620356734948348)),
    ((48.66, 34.1265), (43.487, 0), (0, -1), None, (0.25, 0), (0.2474816165388018, 0.0375140222102108)),
    ((24.33, 36.1543), (30.4125, 16.773), (0, -1), (1, 0), (0.5, -0.5), (0.910340037688813, -0.2856932995994076)),
    ((30.4125, 16.773), (25.4025, 0), None, (-3.01, -16.773), (0.3, 0), (0.3012220151875846, -0.07908237435798571)),
]


@pytest.mark.parametrize("start,end,tan0,tan1,guess,expected", CURVE_VECTORS)
def test_curve_from_tangents_reproduces_garmentcode(start, end, tan0, tan1, guess, expected):
    seg = curve_from_tangents(start, end, tan0, tan1, guess)
    assert seg.kind == "quadratic"
    # GarmentCode's BFGS iterates; its numpy/BLAS decides their last bits by machine, hence 1e-9
    assert seg.curvature.params[0] == pytest.approx(expected, abs=1e-9)


_FITS_SCRIPT = """
from d2gc.runtime.operators import Edge, curve_from_tangents, curve_match_tangents
for start, end, tan0, tan1, guess in {vectors!r}:
    print(repr(curve_from_tangents(start, end, tan0, tan1, guess).curvature.params))
curve = Edge.cubic((0, 0), (20, 4), (0.3, 0.25), (0.7, 0.1))
print(repr(curve_match_tangents(curve, (1, 1), (1, -0.4), 23.0).controls()))
"""


def _openblas_core_types() -> list[str | None]:
    """The machine's setting (None) and the OpenBLAS kernels this CPU can run; builds without
    dynamic dispatch ignore the setting, which is harmless here. OPENBLAS_CORETYPE is never
    unset: where a machine sets it, an older OpenBLAS left to choose may pick a broken kernel."""
    cpuinfo = Path("/proc/cpuinfo")
    flags = set(cpuinfo.read_text().split()) if cpuinfo.is_file() else set()
    kernels = {"Prescott": "sse3", "Haswell": "avx2", "SkylakeX": "avx512f"}
    return [None] + [core for core, flag in kernels.items() if flag in flags or core == "Prescott"]


def test_curve_fits_have_the_same_bits_under_every_blas_kernel():
    """The fits are plain-float arithmetic in a fixed order, so the machine's BLAS cannot
    change a bit of them (it did: the two-tangent vector differed with OPENBLAS_CORETYPE)."""
    script = _FITS_SCRIPT.format(vectors=[v[:5] for v in CURVE_VECTORS])
    outputs = {}
    for core in _openblas_core_types():
        env = dict(os.environ)
        if core is not None:
            env["OPENBLAS_CORETYPE"] = core
        done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                              timeout=120)
        assert done.returncode == 0, done.stderr
        outputs[core] = done.stdout
    assert len(set(outputs.values())) == 1, outputs


def test_tangent_ray_intersection_is_the_two_tangent_optimum():
    p = tangent_ray_intersection((24.33, 36.1543), (30.4125, 16.773), (0, -1), (1, 0))
    assert p == pytest.approx((0.910340037688813, -0.2856932995994076), abs=2e-6)
    assert tangent_ray_intersection((0, 0), (1, 0), (1, 0), (1, 0)) is None


def test_cut_into_straight_edge_appendix_a():
    cut = cut_into_edge(dart_shape_side(3, 10), Edge.line((0, 0), (40, 0)), 15, right=True)
    expected = [(0, 0), (13.50000020449694, 0), (15.00000020449694, -9.886859966642595),
                (16.500000204496942, 0), (40, 0)]
    cells = chain_cells(cut.edges)
    assert len(cells) == 5
    assert all(close_pt(p, q, 1e-6) for p, q in zip(cells, expected))  # GarmentCode's L-BFGS-B residual
    assert len(cut.shape) == 2 and len(cut.leftovers) == 2
    assert cut.edges[0].end == cut.shape[0].start and cut.shape[-1].end == cut.edges[-1].start


def test_cut_into_arc_edge_appendix_a():
    base = Edge.arc((30, 0), (-30, 0), 45, False, False)
    cut = cut_into_edge(dart_shape_depth(6, 12), base, 20, right=True)
    expected = [(30, 0), (15.514886622479464, -8.699817131908716), (9.258989931239155, 1.9708790304102433),
                (9.757394700065799, -10.388392496925455), (-30, 0)]
    assert all(close_pt(p, q, 1e-6) for p, q in zip(chain_cells(cut.edges), expected))
    assert [s.arc_c() for s in cut.leftovers] == pytest.approx([0.04735688873071018, 0.1208086744315859], abs=1e-8)


def test_cut_into_edge_failures():
    with pytest.raises(GeometryError) as err:
        cut_into_edge(dart_shape_side(3, 10), Edge.line((0, 0), (40, 0)), 1.0)
    assert err.value.reason == "cut-offset-outside-edge"
    assert err.value.numbers["offset"] == 1.0


def test_cut_into_edge_left_side_and_snap():
    cut = cut_into_edge(dart_shape_side(4, 5), Edge.line((0, 0), (20, 0)), 2.0, right=False)
    assert cut.edges[0].start == (0, 0) and len(cut.leftovers) == 1  # snapped to the start cell
    tip = cut.shape[0].end
    assert tip[1] > 0  # left of travel


def test_add_dart_sides_have_equal_length():
    dart = add_dart(dart_shape_side(3, 10), Edge.cubic((0, 0), (40, 0), (0.3, 0.1), (0.7, 0.1)), 20)
    a, b = dart.sides
    assert a.length() == pytest.approx(b.length(), rel=1e-9)
    assert dart.cut.residual < 1e-12


# ---------------------------------------------------------------- cut_corner


def test_cut_corner_straight_panel():
    # back-like loop, clockwise: side A->S (up), shoulder S->N: the loop passes lower then upper
    side = Edge.line((-20, 0), (-20, 40))
    shoulder = Edge.line((-20, 40), (0, 45))
    shape = (Edge.cubic((0, 0), (6, 15), (0.2, -0.35), (0.5, -0.2)),)
    cut = cut_corner(shape, (side, shoulder))
    p1, p2 = cut.shape[0].start, cut.shape[-1].end
    assert p1[0] == pytest.approx(-20) and 0 < p1[1] < 40
    assert p2 == pytest.approx((p1[0] + 6, p1[1] + 15))
    assert p2[1] == pytest.approx(40 + 0.25 * 6)  # on the shoulder line
    assert cut.edges[0] == Edge.line((-20, 0), p1)
    assert cut.edges[-1].end == (0, 45) and cut.kept == (cut.edges[0], cut.edges[-1])


def test_cut_corner_reversed_loop_and_swapped_input():
    side = Edge.line((-20, 40), (-20, 0))
    shoulder = Edge.line((0, 45), (-20, 40))
    shape = chain_from_verts([(0, 0), (6, 0), (6, 15)])
    cut = cut_corner(shape, (side, shoulder))  # given in reverse loop order
    assert cut.edges[0].start == (0, 45) and cut.edges[-1].end == (-20, 0)
    assert cut.shape[0].start[1] > cut.shape[-1].end[1]  # shape runs high -> low with the loop
    assert cut.kept[0].end == (-20, 0) and cut.kept[1].start == (0, 45)


def test_cut_corner_does_not_fit():
    side = Edge.line((-20, 0), (-20, 10))
    shoulder = Edge.line((-20, 10), (0, 15))
    shape = chain_from_verts([(0, 0), (6, 30)])
    with pytest.raises(GeometryError) as err:
        cut_corner(shape, (side, shoulder))
    assert err.value.reason == "corner-cut-does-not-fit"


# ---------------------------------------------------------------- curve_match_tangents


def test_curve_match_tangents_tshirt_front():
    """sleeves.md §4.3 t-shirt front cap; GarmentCode's optimum is chaotic, compare to mm."""
    t = (10.158015, 18.441480)
    target = Edge.cubic((0, 0), t, (0.2, -0.35), (0.5, -0.2)).length()
    assert target == pytest.approx(23.557029, abs=1e-6)
    u = (-0.369385, -0.929276)
    d = math.hypot(*t)
    init = Edge.cubic(t, (t[0] + d * u[0], t[1] + d * u[1]), (0.2, -0.35), (0.5, 0.2))
    fit = curve_match_tangents(init, (0, -1), (-0.334583, -0.942366), target)
    q = fit.controls()
    assert q[0] == t
    assert math.dist(q[3], (1.595246, -3.100210)) < 0.15  # end point within 1.5 mm
    assert fit.length() == pytest.approx(target, abs=0.02)
    assert math.degrees(math.acos(max(-1, min(1, fit.tangent(0)[1] * -1)))) < 3
    ref = Edge.cubic(t, (1.595246, -3.100210), (10.131968, 7.233427), (4.259776, 4.332387), relative=False)
    dist = max(min(math.dist(fit.point(i / 50), ref.point(j / 200)) for j in range(201)) for i in range(51))
    assert dist < 0.6  # cm: GarmentCode's own answer moves this much under 1-ulp changes


def test_split_halves_of_a_cusp_like_cubic_keep_its_length():
    from d2gc.pattern.ir import Curvature

    seg = Edge(start=(0.0, 0.0), end=(5.0, -3.0),
              curvature=Curvature(kind="cubic", params=((1.0, 0.0), (1.34375, 0.0))), label=None)
    pieces = seg.split([0.5, 0.5], by="length")
    assert sum(p.length() for p in pieces) == pytest.approx(seg.length(), rel=1e-7)


@pytest.mark.parametrize("params", [((1.0, 0.0), (1.34375, 0.0)), ((0.2, 0.0), (1.6, 0.0)), ((-0.3, 0.0), (1.2, 0.0)),
                                    ((1.0, 1e-6), (1.34375, 0.0)), ((1.0, 1e-4), (1.34375, -1e-4)),
                                    ((1.0, 0.002), (1.34375, -0.001)), ((1.0, 0.02), (1.34375, 0.0))])
def test_length_of_a_cubic_that_runs_back_along_its_chord(params):
    # the speed has a kink (or a needle-thin dip) where the curve turns back; the adaptive rule
    # used to straddle it and lose 7e-6 of the length
    from d2gc.pattern.ir import Curvature

    seg = Edge(start=(0.0, 0.0), end=(5.0, -3.0), curvature=Curvature(kind="cubic", params=params), label=None)
    pts = [seg.point(i / 200_000) for i in range(200_001)]
    polyline = sum(math.dist(p, q) for p, q in zip(pts, pts[1:]))
    assert seg.length() == pytest.approx(polyline, rel=1e-8)


def test_length_of_a_quadratic_that_runs_back_along_its_chord():
    from d2gc.runtime.geometry import bezier_length

    ctrl = ((0.0, 0.0), (6.0, 0.0), (4.0, 0.0))  # turns back at x = 4.5
    assert bezier_length(ctrl) == pytest.approx(4.5 + 0.5, rel=1e-12)
