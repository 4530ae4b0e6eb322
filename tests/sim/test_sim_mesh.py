"""Panel meshing: target edge length, true curves, triangle quality, stitch vertex matching."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from d2gc.pattern import shapes
from d2gc.pattern.ir import Curvature, Edge, EdgeRef, Panel, Pattern, Stitch
from d2gc.sim.curves import dense_polyline
from d2gc.sim.mesh import MeshingError, mesh_pattern, triangle_angles_deg


def _rect(name, w, h, translation=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0), top=None):
    verts = ((0.0, 0.0), (w, 0.0), (w, h), (0.0, h))
    edges = (Edge(0, 1), Edge(1, 2), Edge(2, 3, top), Edge(3, 0))
    return Panel(name, verts, edges, translation, rotation)


def test_rectangle_mesh_has_target_edge_length_and_good_angles():
    g = mesh_pattern(Pattern("r", (_rect("a", 30.0, 20.0),), ()), 2.0)
    p = g.panels[0]
    tris = p.triangles
    lengths = np.linalg.norm(p.uv[tris] - p.uv[np.roll(tris, 1, axis=1)], axis=2)
    assert 1.4 < np.median(lengths) < 2.6
    assert triangle_angles_deg(p.uv, tris).min() >= 20.0
    e1, e2 = p.uv[tris[:, 1]] - p.uv[tris[:, 0]], p.uv[tris[:, 2]] - p.uv[tris[:, 0]]
    area = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]).sum() / 2
    assert area == pytest.approx(600.0, rel=1e-9)


def test_curved_edge_vertices_lie_on_the_true_curve():
    curve = Curvature.quadratic(0.5, 0.3)
    panel = Panel("c", ((0.0, 0.0), (20.0, 0.0), (20.0, 15.0), (0.0, 15.0)),
                  (Edge(0, 1, curve), Edge(1, 2), Edge(2, 3), Edge(3, 0)))
    g = mesh_pattern(Pattern("c", (panel,), ()), 1.0)
    ids = g.panels[0].edge_vertices[0]
    pts = g.panels[0].uv[ids]
    dense = np.asarray(shapes.edge_points(panel, panel.edges[0], 4000))
    dist = np.min(np.linalg.norm(pts[:, None] - dense[None], axis=2), axis=1)
    assert dist.max() < 1e-2
    steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert steps.max() - steps.min() < 0.05  # equal arc-length steps along the curve


def test_stitched_sides_have_equal_counts_and_keep_their_own_rest_lengths():
    long_side = _rect("long", 30.0, 10.0)
    short_side = _rect("short", 10.0, 10.0, translation=(0.0, 20.0, 0.0))
    stitch = Stitch(EdgeRef("long", 2), EdgeRef("short", 0))  # a 3:1 gathered seam
    g = mesh_pattern(Pattern("g", (long_side, short_side), (stitch,)), 1.0)
    a = g.global_edge_vertices(0, 2)
    b = g.global_edge_vertices(1, 0)
    assert len(a) == len(b) == 31
    uv = g.uvs()
    assert np.linalg.norm(np.diff(uv[a], axis=0), axis=1).sum() == pytest.approx(30.0)
    assert np.linalg.norm(np.diff(uv[b], axis=0), axis=1).sum() == pytest.approx(10.0)
    # default orientation: the start of one edge meets the end of the other
    assert (g.seam_pairs[0] == [a[0], b[-1]]).all()
    assert len(g.seam_pairs) == 31


def test_right_wrong_stitch_pairs_start_with_start():
    s = Stitch(EdgeRef("a", 0), EdgeRef("b", 0), right_wrong=True)
    g = mesh_pattern(Pattern("rw", (_rect("a", 10.0, 5.0), _rect("b", 10.0, 5.0)), (s,)), 1.0)
    assert (g.seam_pairs[0] == [g.global_edge_vertices(0, 0)[0], g.global_edge_vertices(1, 0)[0]]).all()


def test_placement_applies_rotation_then_translation():
    panel = _rect("p", 10.0, 10.0, translation=(5.0, 100.0, -3.0), rotation=(0.0, 90.0, 0.0))
    g = mesh_pattern(Pattern("p", (panel,), ()), 2.0)
    rot = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # 90 degrees about y
    uv = g.panels[0].uv
    expect = np.c_[uv, np.zeros(len(uv))] @ rot.T + [5.0, 100.0, -3.0]
    assert np.allclose(g.panels[0].positions, expect)


def test_self_crossing_outline_is_a_meshing_error():
    bow = Panel("bow", ((0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)),
                (Edge(0, 1), Edge(1, 2), Edge(2, 3), Edge(3, 0)))
    with pytest.raises(MeshingError) as err:
        mesh_pattern(Pattern("bow", (bow,), ()), 1.0)
    assert err.value.panel == "bow"


def test_corpus_skirt_and_shirt_mesh_with_matching_seams(skirt_pattern, shirt_pattern):
    for pattern in (skirt_pattern, shirt_pattern):
        g = mesh_pattern(pattern, 2.0)
        for s in pattern.stitches:
            ia = [p.name for p in pattern.panels].index(s.a.panel)
            ib = [p.name for p in pattern.panels].index(s.b.panel)
            assert len(g.panels[ia].edge_vertices[s.a.edge]) == len(g.panels[ib].edge_vertices[s.b.edge])
        angles = triangle_angles_deg(g.uvs(), g.triangles()).min(axis=1)
        assert (angles < 20.0).mean() < 0.01
        assert g.vertex_count == len(np.unique(g.triangles()))


def _interior_edge_violations(uv: np.ndarray, tris: np.ndarray) -> int:
    """Interior edges whose far vertex lies clearly inside the other triangle's circumcircle."""
    sides = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    far = np.concatenate([tris[:, 2], tris[:, 0], tris[:, 1]])
    owner = np.tile(np.arange(len(tris)), 3)
    key = np.sort(sides, axis=1) @ np.array([len(uv), 1])
    order = np.argsort(key, kind="stable")
    k = key[order]
    pair = np.nonzero(k[1:] == k[:-1])[0]
    a, b = order[pair], order[pair + 1]
    bad = 0
    for t, d in ((owner[a], far[b]), (owner[b], far[a])):
        rel = uv[tris[t]] - uv[d][:, None, :]
        m = np.concatenate([rel, (rel ** 2).sum(axis=2, keepdims=True)], axis=2)
        bad += int((np.linalg.det(m) > 1e-6).sum())  # counter-clockwise triangles: > 0 is inside
    return bad


def test_relaxed_meshes_are_delaunay_inside_every_panel(shirt_pattern):
    g = mesh_pattern(shirt_pattern, 2.0)
    for p in g.panels:
        assert _interior_edge_violations(p.uv, p.triangles) == 0, p.name



def test_missing_boundary_segments_are_found():
    from d2gc.sim.mesh import _missing_boundary_edges

    # a square loop 0-1-2-3 with a centre point 4: the fan lacks side 2-3
    tris = np.array([[0, 1, 4], [1, 2, 4], [3, 0, 4]])
    assert _missing_boundary_edges(tris, 4).tolist() == [2]
    assert _missing_boundary_edges(np.array([[0, 1, 2], [0, 2, 3]]), 4).tolist() == []


@pytest.mark.parametrize("controls", [((0.6, 0.0), (1.2, 0.15)), ((0.6, 0.0), (1.3, 0.2)), ((0.7, 0.0), (1.25, 0.1))])
def test_curve_overshooting_a_corner_is_cut_at_the_crossing(controls):
    # the side's curve runs past the top corner and crosses the top edge near it (GarmentCode
    # draws such collar curves: corpus random/dev_1109 left_btorso at 1 cm)
    panel = Panel("p", ((0.0, 0.0), (20.0, 0.0), (20.0, 20.0), (0.0, 20.0)),
                  (Edge(0, 1), Edge(1, 2, Curvature.cubic(*controls)), Edge(2, 3), Edge(3, 0)))
    g = mesh_pattern(Pattern("p", (panel,), ()), 1.0)
    p = g.panels[0]
    assert [len(ids) for ids in p.edge_vertices] == [21, len(p.edge_vertices[1]), 21, 21]
    e1, e2 = p.uv[p.triangles[:, 1]] - p.uv[p.triangles[:, 0]], p.uv[p.triangles[:, 2]] - p.uv[p.triangles[:, 0]]
    area = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]).sum() / 2
    outline = shapely.Polygon(np.concatenate([dense_polyline(panel, e)[:-1] for e in panel.edges]))
    assert area == pytest.approx(shapely.make_valid(outline).area, rel=0.01)  # less the cut-off loop
    assert g.vertex_count == len(np.unique(g.triangles()))


def test_meshing_outcomes_survive_pickling_for_meshing_in_other_processes():
    """The GPU benchmark meshes the next batch in worker processes: both outcomes must cross."""
    import pickle

    from d2gc.sim.drape import mesh_for_drape

    bow = Panel("bow", ((0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)),
                (Edge(0, 1), Edge(1, 2), Edge(2, 3), Edge(3, 0)))
    failed = pickle.loads(pickle.dumps(mesh_for_drape(Pattern("bow", (bow,), ()), 1.0)))
    # the bow tie's outline crosses itself: the pattern checks say so before the mesher is tried
    assert failed.garment is None and failed.reason == "pattern"
    assert failed.failures and failed.failures[0].code == "pattern-self-intersection"
    rect = Pattern("rect", (_rect("a", 20.0, 10.0),), ())
    meshed = pickle.loads(pickle.dumps(mesh_for_drape(rect, 2.0)))
    direct = mesh_pattern(rect, 2.0)
    assert meshed.failures == () and meshed.reason is None and meshed.seconds >= 0.0
    np.testing.assert_array_equal(meshed.garment.triangles(), direct.triangles())
    np.testing.assert_array_equal(meshed.garment.positions(), direct.positions())
