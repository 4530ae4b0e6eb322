"""Pattern geometry in IR terms: an edge of a panel as points, a panel's placement rotation.

Readers of a pattern that only need its shapes (the drape) ask here instead of the geometry
kernel (:mod:`d2gc.runtime.geometry`), whose functions take bare end points and curvatures;
the curve and rotation conventions are the kernel's (GarmentCode's), unchanged.
"""

from __future__ import annotations

from d2gc.pattern.ir import Edge, Panel, Point2
from d2gc.runtime import geometry
from d2gc.runtime.geometry import Matrix3


def edge_points(panel: Panel, edge: Edge, segments: int, *, by_length: bool = False) -> tuple[Point2, ...]:
    """``segments + 1`` points along the panel's edge (panel frame, cm), both ends included,
    uniform in the curve parameter or, with ``by_length``, in arc length."""
    start, end = panel.vertices[edge.start], panel.vertices[edge.end]
    return geometry.sample_edge(start, end, edge.curvature, segments, by_length=by_length)


def placement_rotation(panel: Panel) -> Matrix3:
    """The rotation that places the panel's plane around the body: R = Rx·Ry·Rz of its
    intrinsic XYZ Euler angles (degrees), so a panel point p goes to R·p + translation."""
    return geometry.euler_xyz_to_matrix(*map(float, panel.rotation))
