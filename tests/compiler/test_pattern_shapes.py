"""Pattern geometry in IR terms: panel edges as points, panel placement rotations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from d2gc.pattern import ir, shapes
from d2gc.pattern.ir import Curvature, Edge, Panel
from d2gc.runtime import geometry


def _panel(curvature=None, rotation=(0.0, 0.0, 0.0)) -> Panel:
    vertices = ((0.0, 0.0), (2.0, 0.0), (2.0, 3.0))
    return Panel("p", vertices, (Edge(0, 1, curvature), Edge(1, 2), Edge(2, 0)), rotation=rotation)


def test_the_ir_curvature_is_the_geometry_kernels():
    assert ir.Curvature is geometry.Curvature
    assert Curvature.circle(1, 0, 1) == Curvature("circle", (1.0, False, True))


def test_straight_edge_points_run_from_its_start_vertex_to_its_end_vertex():
    panel = _panel()
    assert shapes.edge_points(panel, panel.edges[1], 3) == ((2.0, 0.0), (2.0, 1.0), (2.0, 2.0), (2.0, 3.0))
    assert shapes.edge_points(panel, panel.edges[2], 1) == ((2.0, 3.0), (0.0, 0.0))


def test_arc_edge_points_lie_on_its_circle():
    # radius 1 over a chord of 2: a half circle, below the chord (right of travel)
    panel = _panel(Curvature.circle(1.0, False, True))
    points = shapes.edge_points(panel, panel.edges[0], 8)
    assert len(points) == 9 and points[0] == (0.0, 0.0) and points[-1] == (2.0, 0.0)
    assert [math.dist(p, (1.0, 0.0)) for p in points] == pytest.approx([1.0] * 9)
    assert points[4] == pytest.approx((1.0, -1.0))


def _spread(points) -> float:
    """(longest - shortest) / mean of the chords between consecutive points."""
    steps = np.hypot(*np.diff(np.asarray(points), axis=0).T)
    return (steps.max() - steps.min()) / steps.mean()


def test_edge_points_by_length_are_equally_spaced_along_the_curve():
    panel = _panel(Curvature.quadratic(0.2, 0.6))
    edge = panel.edges[0]
    # equal arc-length steps give chords equal up to the curvature's second order
    assert _spread(shapes.edge_points(panel, edge, 400, by_length=True)) < 1e-5
    assert _spread(shapes.edge_points(panel, edge, 40, by_length=True)) < 1e-3
    assert _spread(shapes.edge_points(panel, edge, 40)) > 0.5  # the curve parameter is not arc length here


def _rx(a):
    c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@pytest.mark.parametrize("rotation", [(0.0, 0.0, 0.0), (0.0, 90.0, 0.0), (30.0, -45.0, 120.0), (-170.0, 10, 5)])
def test_placement_rotation_is_rx_ry_rz_of_the_panels_euler_angles(rotation):
    matrix = np.asarray(shapes.placement_rotation(_panel(rotation=rotation)))
    assert matrix == pytest.approx(_rx(rotation[0]) @ _ry(rotation[1]) @ _rz(rotation[2]), abs=1e-12)
