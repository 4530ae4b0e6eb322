"""Dense polylines of pattern edges and panel placement, for meshing.

The curve math (GarmentCode's relative Bezier and SVG-style arc encodings, its Euler
convention) is the pattern's (:mod:`d2gc.pattern.shapes`); this module only turns it into
numpy arrays and resamples polylines at equal arc-length steps.
"""

from __future__ import annotations

import numpy as np

from d2gc.pattern import shapes
from d2gc.pattern.ir import Edge, Panel

# Segments of the dense polyline per edge: its length is within 1e-4 of the curve's for
# the edges of the corpus, and it costs little next to the meshing.
DENSE_SEGMENTS = 128


def dense_polyline(panel: Panel, edge: Edge, segments: int = DENSE_SEGMENTS) -> np.ndarray:
    """``segments + 1`` points along the edge's true curve, start and end included (cm)."""
    n = segments if edge.curvature is not None else 1
    return np.asarray(shapes.edge_points(panel, edge, n), dtype=float)


def resample_by_length(poly: np.ndarray, segments: int) -> np.ndarray:
    """``segments + 1`` points at equal arc-length steps along a polyline."""
    step = np.hypot(*np.diff(poly, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(step)])
    targets = np.linspace(0.0, cum[-1], segments + 1)
    out = np.stack([np.interp(targets, cum, poly[:, 0]), np.interp(targets, cum, poly[:, 1])], axis=1)
    out[0], out[-1] = poly[0], poly[-1]
    return out


def polyline_length(poly: np.ndarray) -> float:
    return float(np.hypot(*np.diff(poly, axis=0).T).sum())


def placement_matrix(panel: Panel) -> np.ndarray:
    """The 3x3 rotation that places the panel around the body (R = Rx @ Ry @ Rz of its
    intrinsic XYZ Euler angles, GarmentCode's writer)."""
    return np.asarray(shapes.placement_rotation(panel), dtype=float).reshape(3, 3)
