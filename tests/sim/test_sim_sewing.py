"""Sewing in the solver: seam springs that close gradually, and self-contact that ignores
the vertices a seam joins (plain numpy on stand-ins for newton's model arrays)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from d2gc.sim.solver import SimOptions, _set_seam_rest, contact_filters


class _Array:
    """The two methods of a Warp array the helpers use."""

    def __init__(self, values):
        self.values = np.asarray(values)

    def numpy(self):
        return self.values

    def assign(self, values):
        self.values = np.asarray(values)


def _two_panels():
    # panel A: triangles (0,1,2), (1,3,2); panel B: (4,5,6), (5,7,6); seam: 2-4 and 3-5
    tris = np.array([[0, 1, 2], [1, 3, 2], [4, 5, 6], [5, 7, 6]])
    # edges as newton stores them: (opposite, opposite or -1, v0, v1); 2-3 and 4-5 are sewn
    edges = np.array([[1, -1, 2, 3], [0, 3, 1, 2], [6, -1, 4, 5], [4, 7, 5, 6]])
    return tris, edges, np.array([[2, 4], [3, 5]])


def _rows(m) -> dict[int, set[int]]:
    """The non-empty rows of a 0/1 sparse matrix as sets of column ids."""
    return {i: set(m.indices[m.indptr[i]:m.indptr[i + 1]].tolist())
            for i in range(m.shape[0]) if m.indptr[i + 1] > m.indptr[i]}


def _seam_only(tris, edges, seams):
    return contact_filters(8, tris, edges, seams, rings=1)


def test_a_seam_vertex_ignores_the_triangles_at_its_partner():
    vertex_tris, _ = _seam_only(*_two_panels())
    rows = _rows(vertex_tris)
    assert rows[2] == {2}  # vertex 4 is in triangle 2 only
    assert rows[5] == {1}  # vertex 3 is in triangle 1 only
    assert rows[3] == {2, 3}  # vertex 5 is in triangles 2 and 3
    assert 0 not in rows and 6 not in rows  # unsewn vertices keep every contact


def test_an_edge_at_a_seam_ignores_the_edges_at_the_partners():
    _, edge_edges = _seam_only(*_two_panels())
    assert _rows(edge_edges) == {0: {2, 3}, 1: {2}, 2: {0, 1}, 3: {0}}


def test_no_seams_and_no_rings_no_filters():
    tris, edges, _ = _two_panels()
    assert _seam_only(tris, edges, np.zeros((0, 2), dtype=int)) == (None, None)


def test_two_rings_ignore_what_the_neighbours_touch_but_not_what_touches_the_primitive():
    # a strip of three triangles: t0 (0,1,2), t1 (1,3,2), t2 (2,3,4)
    tris = np.array([[0, 1, 2], [1, 3, 2], [2, 3, 4]])
    ends = [(0, 1), (1, 2), (2, 0), (1, 3), (3, 2), (3, 4), (4, 2)]  # edges e0..e6
    edges = np.array([[-1, -1, a, b] for a, b in ends])
    vertex_tris, edge_edges = contact_filters(5, tris, edges, np.zeros((0, 2), dtype=int), rings=2)
    rows = _rows(vertex_tris)
    assert rows[0] == {1, 2}  # the triangles of its neighbours 1 and 2, less its own t0
    assert rows[1] == {2}
    assert rows[4] == {0, 1}
    edge_rows = _rows(edge_edges)
    assert edge_rows[0] == {4, 5, 6}  # edges at 2 and 3, less those at 0 or 1
    assert edge_rows[5] == {0, 1, 2}


def test_seam_rest_lengths_shrink_linearly_to_zero_over_the_ramp():
    model = SimpleNamespace(spring_rest_length=_Array(np.zeros(2)))
    start = np.array([0.5, 0.1])
    opts = SimOptions(seam_ramp_frames=4)
    seen = []
    for frame in range(5):
        _set_seam_rest(model, start, frame, opts)
        seen.append(model.spring_rest_length.numpy().copy())
    assert np.allclose(seen[0], start * 0.75)
    assert np.allclose(seen[1], start * 0.5)
    assert np.allclose(seen[3], 0.0) and np.allclose(seen[4], 0.0)


def test_without_a_ramp_seams_have_zero_rest_length_at_once():
    model = SimpleNamespace(spring_rest_length=_Array(np.ones(2)))
    _set_seam_rest(model, np.array([0.5, 0.1]), 0, SimOptions(seam_ramp_frames=0))
    assert np.allclose(model.spring_rest_length.numpy(), 0.0)
