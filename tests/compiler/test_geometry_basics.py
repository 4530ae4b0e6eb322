"""Basic geometry kernel: edge frame, arcs, points, lengths, sampling, Euler angles."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from d2gc.runtime.geometry import (
    GeometryError,
    abs_point,
    arc_c_from_radius,
    arc_from_three_points,
    arc_radius_from_c,
    circle_geometry,
    edge_inverse_length,
    edge_length,
    edge_length_between,
    edge_point,
    edge_tangent,
    euler_xyz_to_matrix,
    matrix_to_euler_xyz,
    rel_point,
    sample_edge,
)
from d2gc.pattern.ir import Curvature
from shared_data import shared_path

CORPUS = shared_path("corpus")

coord = st.floats(-200, 200, allow_nan=False, allow_infinity=False)
point = st.tuples(coord, coord)


def polyline_length(points) -> float:
    return sum(math.dist(a, b) for a, b in zip(points, points[1:]))


def dense_length(start, end, curvature, n=4000) -> float:
    return polyline_length(sample_edge(start, end, curvature, n))


# ---------------------------------------------------------------- edge frame


def test_abs_point_frame():
    assert abs_point((1, 2), (4, 6), (0, 0)) == (1, 2)
    assert abs_point((1, 2), (4, 6), (1, 0)) == (4, 6)
    # w to the left of travel: perp((3, 4)) = (-4, 3)
    assert abs_point((1, 2), (4, 6), (0, 1)) == (-3, 5)
    assert abs_point((1, 2), (4, 6), (0.5, -0.5)) == pytest.approx((1 + 1.5 + 2, 2 + 2 - 1.5))


def test_rel_point_sign_and_values():
    assert rel_point((0, 0), (2, 0), (1, 1)) == pytest.approx((0.5, 0.5))
    assert rel_point((0, 0), (2, 0), (1, -1)) == pytest.approx((0.5, -0.5))
    assert rel_point((0, 0), (2, 0), (3, 0)) == pytest.approx((1.5, 0.0))


@settings(max_examples=200, deadline=None)
@given(point, point, st.tuples(st.floats(-3, 3), st.floats(-3, 3)))
def test_rel_inverts_abs(a, b, rel):
    if math.dist(a, b) < 1e-2:
        return
    u, w = rel_point(a, b, abs_point(a, b, rel))
    assert u == pytest.approx(rel[0], abs=1e-9)
    assert w == pytest.approx(rel[1], abs=1e-9)


# ---------------------------------------------------------------- arcs


def test_circle_geometry_half_circles():
    centre, r, phi0, sweep = circle_geometry((0, 0), (2, 0), 1, False, True)
    assert centre == pytest.approx((1, 0)) and r == 1
    assert phi0 == pytest.approx(math.pi) and sweep == pytest.approx(math.pi)  # ccw via (1, -1)
    assert edge_point((0, 0), (2, 0), Curvature.circle(1, False, True), 0.5) == pytest.approx((1, -1))
    assert edge_point((0, 0), (2, 0), Curvature.circle(1, False, False), 0.5) == pytest.approx((1, 1))


@pytest.mark.parametrize("large", [False, True])
@pytest.mark.parametrize("right", [False, True])
def test_circle_geometry_flags(large, right):
    s, e, r = (3.0, 1.0), (10.0, 5.0), 6.0
    centre, rr, phi0, sweep = circle_geometry(s, e, r, large, right)
    assert rr == r
    assert math.dist(centre, s) == pytest.approx(r) and math.dist(centre, e) == pytest.approx(r)
    assert (abs(sweep) > math.pi) == large
    assert (sweep > 0) == right  # right = counter-clockwise travel
    mid = edge_point(s, e, Curvature.circle(r, large, right), 0.5)
    side = (e[0] - s[0]) * (mid[1] - s[1]) - (e[1] - s[1]) * (mid[0] - s[0])
    assert (side < 0) == right  # midpoint to the right of travel
    # GarmentCode's control-y encoding puts the arc midpoint at abs(0.5, c)
    c = arc_c_from_radius(s, e, r, large, right)
    assert mid == pytest.approx(abs_point(s, e, (0.5, c)), abs=1e-9)
    assert arc_radius_from_c(s, e, c) == (pytest.approx(r), large, right)
    assert edge_length(s, e, Curvature.circle(r, large, right)) == pytest.approx(abs(sweep) * r)


def test_circle_radius_scaled_up_to_half_chord():
    centre, r, _, sweep = circle_geometry((0, 0), (4, 0), 1.0, False, True)
    assert r == pytest.approx(2.0) and centre == pytest.approx((2, 0), abs=1e-12)
    assert abs(sweep) == pytest.approx(math.pi)
    assert edge_length((0, 0), (4, 0), Curvature.circle(1.0, False, True)) == pytest.approx(2 * math.pi)


def test_arc_c_rules():
    # within 1e-3 of a half circle: h = 0 exactly
    assert arc_c_from_radius((0, 0), (2, 0), 1.0 + 1e-4, False, True) == pytest.approx(-(1.0 + 1e-4) / 2)
    with pytest.raises(GeometryError) as err:
        arc_c_from_radius((0, 0), (2, 0), 0.5, False, True)
    assert err.value.reason == "arc-radius-too-small"


def test_arc_from_three_points():
    curv = arc_from_three_points((0, 0), (2, 0), (1, -1))
    assert curv.kind == "circle"
    r, large, right = curv.params
    assert r == pytest.approx(1) and right is True
    curv = arc_from_three_points((0, 0), (2, 0), (1, 3))  # taller than the radius: large arc
    r, large, right = curv.params
    assert large and not right and r == pytest.approx((1 + 9) / 6)


# ---------------------------------------------------------------- lengths


def test_quadratic_length_against_polyline():
    s, e = (0.0, 0.0), (10.0, 0.0)
    for ctrl in [(0.5, 0.3), (0.2, -0.8), (0.9, 0.05), (0.5, 0.0)]:
        curv = Curvature.quadratic(*ctrl)
        assert edge_length(s, e, curv) == pytest.approx(dense_length(s, e, curv), rel=1e-6)


def test_quadratic_collinear_outside_chord():
    # control point on the chord line beyond the end: closed form is NaN, fallback integrates
    curv = Curvature.quadratic(1.5, 0.0)
    length = edge_length((0, 0), (10, 0), curv)
    assert math.isfinite(length)
    assert length == pytest.approx(dense_length((0, 0), (10, 0), curv, 20000), rel=1e-6)


def test_cubic_length_against_polyline():
    s, e = (1.0, 2.0), (20.0, -3.0)
    for c1, c2 in [((0.3, 0.4), (0.7, -0.4)), ((0.1, 1.0), (0.9, 1.0)), ((0.5, 0.0), (0.5, 0.0))]:
        curv = Curvature.cubic(c1, c2)
        assert edge_length(s, e, curv) == pytest.approx(dense_length(s, e, curv), rel=1e-6)


def test_cubic_length_matches_scipy_quad():
    from scipy.integrate import quad

    s, e = (0.0, 0.0), (30.0, 10.0)
    curv = Curvature.cubic((0.2, 0.6), (1.1, -0.7))
    from d2gc.runtime.geometry import bezier_controls, bezier_derivative

    ctrl = bezier_controls(s, e, curv)
    ref, _ = quad(lambda t: math.hypot(*bezier_derivative(ctrl, t)), 0, 1, epsabs=1e-13, limit=200)
    assert edge_length(s, e, curv) == pytest.approx(ref, abs=1e-11)


def test_inverse_length():
    s, e = (0.0, 0.0), (10.0, 3.0)
    for curv in [None, Curvature.quadratic(0.3, 0.6), Curvature.cubic((0.2, 0.5), (0.8, -0.5)),
                 Curvature.circle(8.0, False, True)]:
        total = edge_length(s, e, curv)
        assert edge_inverse_length(s, e, curv, 0.0) == 0.0
        assert edge_inverse_length(s, e, curv, total) == 1.0
        for frac in (0.1, 0.37, 0.5, 0.93):
            t = edge_inverse_length(s, e, curv, frac * total)
            assert edge_length_between(s, e, curv, 0.0, t) == pytest.approx(frac * total, abs=1e-10)
        with pytest.raises(GeometryError):
            edge_inverse_length(s, e, curv, total * 1.01)


def test_sample_edge():
    s, e = (0.0, 0.0), (10.0, 0.0)
    pts = sample_edge(s, e, None, 4)
    assert pts == ((0, 0), (2.5, 0), (5, 0), (7.5, 0), (10, 0))
    curv = Curvature.cubic((0.1, 0.8), (0.5, 0.1))
    by_len = sample_edge(s, e, curv, 10, by_length=True)
    seg = [math.dist(a, b) for a, b in zip(by_len, by_len[1:])]
    assert len(by_len) == 11 and by_len[0] == s and by_len[-1] == e
    # chords of equal arc-length pieces are nearly equal (the curve is gentle)
    assert max(seg) / min(seg) < 1.05
    by_param = sample_edge(s, e, curv, 10)
    assert by_param[5] == pytest.approx(edge_point(s, e, curv, 0.5))
    with pytest.raises(GeometryError):
        sample_edge(s, e, curv, 0)


def test_tangent():
    assert edge_tangent((0, 0), (5, 0), None, 0.3) == (1, 0)
    t0 = edge_tangent((0, 0), (2, 0), Curvature.circle(1, False, True), 0.0)
    assert t0 == pytest.approx((0, -1))  # right-bulging half circle leaves downwards
    t0 = edge_tangent((0, 0), (1, 0), Curvature.quadratic(0.5, 0.5), 0.0)
    assert t0 == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)))


# ---------------------------------------------------------------- corpus


def corpus_specs(limit: int):
    files = sorted(CORPUS.glob("random/*/specification.json"))[:limit]
    if not files:
        pytest.skip(f"GarmentCode corpus not available at {CORPUS}")
    return [json.loads(f.read_text()) for f in files]


def curvature_of(edge) -> Curvature | None:
    c = edge.get("curvature")
    if c is None:
        return None
    if c["type"] == "quadratic":
        return Curvature.quadratic(*c["params"][0])
    if c["type"] == "cubic":
        return Curvature.cubic(*c["params"])
    return Curvature.circle(c["params"][0], bool(c["params"][1]), bool(c["params"][2]))


def test_corpus_curved_edge_lengths_match_polylines():
    checked = {"quadratic": 0, "cubic": 0, "circle": 0}
    for spec in corpus_specs(40):
        for panel in spec["pattern"]["panels"].values():
            verts = panel["vertices"]
            for edge in panel["edges"]:
                curv = curvature_of(edge)
                if curv is None:
                    continue
                s, e = tuple(verts[edge["endpoints"][0]]), tuple(verts[edge["endpoints"][1]])
                exact = edge_length(s, e, curv)
                assert exact == pytest.approx(dense_length(s, e, curv, 2000), rel=1e-5)
                if curv.kind == "circle":
                    centre, r, _, _ = circle_geometry(s, e, *curv.params)
                    # the JSON radius is consistent with the chord (never needs scaling by more
                    # than rounding) and both ends lie on the circle
                    assert r == pytest.approx(curv.params[0], rel=1e-7)
                    assert math.dist(centre, s) == pytest.approx(r, rel=1e-9)
                    assert math.dist(centre, e) == pytest.approx(r, rel=1e-9)
                checked[curv.kind] += 1
    assert all(n > 0 for n in checked.values()), checked


def test_corpus_rotations_roundtrip():
    """Every rotation GarmentCode wrote is reproduced by matrix -> Euler of its own matrix."""
    seen = 0
    for spec in corpus_specs(60):
        for panel in spec["pattern"]["panels"].values():
            rot = panel["rotation"]
            back = matrix_to_euler_xyz(euler_xyz_to_matrix(*rot))
            m1, m2 = np.array(euler_xyz_to_matrix(*rot)), np.array(euler_xyz_to_matrix(*back))
            assert np.abs(m1 - m2).max() < 1e-12
            assert back == pytest.approx(rot, abs=1e-9) or np.abs(m1 - m2).max() < 1e-12
            seen += 1
    assert seen > 100


# ---------------------------------------------------------------- Euler angles


def test_euler_reference_values():
    ident = matrix_to_euler_xyz(euler_xyz_to_matrix(0, 0, 0))
    assert ident == (0.0, 0.0, 0.0) and math.copysign(1, ident[0]) == -1  # written as -0.0
    assert matrix_to_euler_xyz(euler_xyz_to_matrix(0, 107.03, 0)) == pytest.approx((-180, 72.97, 180))
    assert matrix_to_euler_xyz(euler_xyz_to_matrix(0, 107.03, 0))[0] == -180.0
    assert matrix_to_euler_xyz(euler_xyz_to_matrix(0, 107.03, 0))[2] == 180.0


def test_euler_matrix_is_rx_ry_rz():
    a, b, c = map(math.radians, (20.0, -35.0, 50.0))
    rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rz = np.array([[math.cos(c), -math.sin(c), 0], [math.sin(c), math.cos(c), 0], [0, 0, 1]])
    assert np.allclose(np.array(euler_xyz_to_matrix(20, -35, 50)), rx @ ry @ rz, atol=1e-15)


def test_euler_bit_exact_against_scipy():
    from scipy.spatial.transform import Rotation

    rots = list(Rotation.random(500, random_state=7))
    rots += [Rotation.from_euler("XYZ", a, degrees=True)
             for a in [(0, 90, 0), (0, -90, 0), (180, 0, 0), (0, 180, 0), (0, 0, -180), (10, 90, 5)]]
    for r in rots:
        m = r.as_matrix()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # scipy warns about gimbal lock
            expected = Rotation.from_matrix(m).as_euler("XYZ", degrees=True)
        assert np.array(matrix_to_euler_xyz(m)).tobytes() == expected.tobytes()
        rebuilt = Rotation.from_euler("XYZ", expected, degrees=True).as_matrix()
        assert np.abs(np.array(euler_xyz_to_matrix(*expected)) - rebuilt).max() <= 1e-15
