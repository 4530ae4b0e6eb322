"""Dense polylines of pattern edges and panel placement, for meshing.

The curve math (GarmentCode's relative Bezier and SVG-style arc encodings, its Euler
convention) is :mod:`d2gc.runtime.geometry`'s; this module only turns it into numpy
arrays and resamples polylines at equal arc-length steps.
"""

from __future__ import annotations

import numpy as np

from d2gc.runtime import geometry
from d2gc.pattern.ir import Edge, Panel

# Segments of the dense polyline per edge: its length is within 1e-4 of the curve's for
# the edges of the corpus, and it costs little next to the meshing.
DENSE_SEGMENTS = 128


def dense_polyline(panel: Panel, edge: Edge, segments: int = DENSE_SEGMENTS) -> np.ndarray:
    """``segments + 1`` points along the edge's true curve, start and end included (cm)."""
    a, b = panel.vertices[edge.start], panel.vertices[edge.end]
    n = segments if edge.curvature is not None else 1
    return np.asarray(geometry.sample_edge(a, b, edge.curvature, n), dtype=float)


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


def rotation_matrix(rotation_deg) -> np.ndarray:
    """Intrinsic XYZ Euler angles in degrees -> R = Rx @ Ry @ Rz (GarmentCode's writer)."""
    return np.asarray(geometry.euler_xyz_to_matrix(*map(float, rotation_deg)), dtype=float).reshape(3, 3)
