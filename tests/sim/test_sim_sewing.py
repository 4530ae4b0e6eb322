"""Sewing in the solver: seam springs that close gradually, and self-contact that ignores
the vertices a seam joins (plain numpy on stand-ins for newton's model arrays)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from d2gc.sim.solver import SimOptions, _seam_contact_filters, _set_seam_rest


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
    model = SimpleNamespace(particle_count=8, tri_indices=_Array(tris), edge_indices=_Array(edges))
    return model, np.array([[2, 4], [3, 5]])


def test_a_seam_vertex_ignores_the_triangles_at_its_partner():
    model, seams = _two_panels()
    vertex_map, _ = _seam_contact_filters(model, seams)
    assert vertex_map[2] == {2}  # vertex 4 is in triangle 2 only
    assert vertex_map[5] == {1}  # vertex 3 is in triangle 1 only
    assert vertex_map[3] == {2, 3}  # vertex 5 is in triangles 2 and 3
    assert 0 not in vertex_map and 6 not in vertex_map  # unsewn vertices keep every contact


def test_an_edge_at_a_seam_ignores_the_edges_at_the_partners():
    model, seams = _two_panels()
    _, edge_map = _seam_contact_filters(model, seams)
    assert edge_map == {0: {2, 3}, 1: {2}, 2: {0, 1}, 3: {0}}


def test_no_seams_no_filters():
    model, _ = _two_panels()
    assert _seam_contact_filters(model, np.zeros((0, 2), dtype=int)) == ({}, {})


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
