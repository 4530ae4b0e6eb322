"""The geometric queries behind the success checks: cloth edges crossing cloth triangles."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("warp", reason="the queries need warp-lang (pip install warp-lang==1.19.0)")

from d2gc.sim.queries import mesh_edges, self_crossing_edges  # noqa: E402


def _sheet(n: int, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """An n x n grid of vertices in the xy plane (metres), two triangles per cell."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    points = np.stack([i.ravel() * spacing, j.ravel() * spacing, np.zeros(n * n)], axis=1)
    corner = (i[:-1, :-1] * n + j[:-1, :-1]).ravel()
    tris = np.concatenate([np.stack([corner, corner + n, corner + 1], axis=1),
                           np.stack([corner + 1, corner + n, corner + n + 1], axis=1)])
    return points, tris


def _rotation(seed: int) -> np.ndarray:
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    return q


def _crossing_reference(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """The same question in float64 by brute force: each edge against every triangle it does
    not share a vertex with, its ends strictly on both sides of the plane, the hit inside."""
    edges = mesh_edges(tris)
    v0, v1, v2 = (points[tris[:, k]] for k in range(3))
    normal = np.cross(v1 - v0, v2 - v0)
    out = np.zeros(len(edges), bool)
    for k, (a, b) in enumerate(edges):
        pa, pb = points[a], points[b]
        side_a = ((pa - v0) * normal).sum(axis=1)
        side_b = ((pb - v0) * normal).sum(axis=1)
        with np.errstate(all="ignore"):  # edges parallel to a plane: no hit, and no opposite sides
            hit = pa + np.outer(side_a / (side_a - side_b), pb - pa)
            inside = np.ones(len(tris), bool)
            for s, e in ((v0, v1), (v1, v2), (v2, v0)):
                inside &= (np.cross(e - s, hit - s) * normal).sum(axis=1) >= 0
        touches = (tris == a).any(axis=1) | (tris == b).any(axis=1)
        out[k] = bool((inside & (side_a * side_b < 0) & ~touches).any())
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_flat_cloth_away_from_the_origin_does_not_cross_itself(seed):
    # a 1 cm grid a metre from the origin, turned arbitrarily: every edge is coplanar with the
    # triangles near it, where float32 intersection parameters are noise (GarmentCode's flat
    # panels at rest gave up to 78 false crossing edges before the plane-side test)
    points, tris = _sheet(40, 0.01)
    placed = points @ _rotation(seed).T + np.array([0.45, 1.05, -0.3])
    assert not self_crossing_edges(placed, tris, np.zeros((0, 2), int)).any()


def test_two_sheets_through_each_other_cross_along_their_line():
    points, tris = _sheet(12, 0.01)
    # the second sheet stands across the first's middle, offset so that no vertex lies in the
    # other's plane
    upright = points[:, [0, 2, 1]] + np.array([0.0013, 0.0547, -0.0503])
    both = np.concatenate([points, upright]) @ _rotation(7).T + np.array([0.2, 1.2, 0.1])
    all_tris = np.concatenate([tris, tris + len(points)])
    crossing = self_crossing_edges(both, all_tris, np.zeros((0, 2), int))
    assert crossing.sum() > 10
    assert np.array_equal(crossing, _crossing_reference(both, all_tris))


def test_sewn_sheets_meeting_at_an_angle_do_not_cross():
    # two sheets sewn along a common line, folded 90 degrees there: their edges at the seam
    # touch the other sheet's triangles through the sewn partners, which count as one vertex
    points, tris = _sheet(10, 0.01)
    folded = points[:, [2, 1, 0]]  # the yz plane: both sheets hold the line x = z = 0
    both = np.concatenate([points, folded]) + np.array([0.3, 0.9, 0.2])
    seam_a = np.flatnonzero(points[:, 0] == 0.0)
    seam_b = len(points) + np.flatnonzero(folded[:, 2] == 0.0)
    seams = np.stack([seam_a, seam_b], axis=1)
    assert np.allclose(both[seams[:, 0]], both[seams[:, 1]])
    all_tris = np.concatenate([tris, tris + len(points)])
    assert not self_crossing_edges(both, all_tris, seams).any()
