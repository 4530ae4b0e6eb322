"""Coplanar overlapping panels are moved apart into layers before the drape (d2gc.sim.layers)."""

from __future__ import annotations

import numpy as np
import pytest

from d2gc.pattern.ir import Edge, Panel, Pattern
from d2gc.sim.layers import LAYER_GAP_CM, layer_shifts, overlapping_pairs, separate_layers
from d2gc.sim.mesh import mesh_pattern

from simcase import CORPUS


def _rect(name, w, h, translation, rotation=(0.0, 0.0, 0.0)):
    verts = ((0.0, 0.0), (w, 0.0), (w, h), (0.0, h))
    return Panel(name, verts, tuple(Edge(i, (i + 1) % 4) for i in range(4)), translation, rotation)


def _garment(*panels):
    return mesh_pattern(Pattern("p", panels, ()), 2.0)


def _depth(garment, name):
    panel = next(p for p in garment.panels if p.name == name)
    return float(np.ptp(panel.positions[:, 2])), float(panel.positions[:, 2].mean())


def test_two_coplanar_overlapping_panels_are_spread_one_gap_apart_the_higher_outside():
    # a lower tier whose top lies over the upper tier's hem, both facing +z at z = 20 cm
    upper = _rect("upper", 40.0, 30.0, (0.0, 60.0, 20.0))
    lower = _rect("lower", 40.0, 30.0, (0.0, 40.0, 20.0))
    garment = _garment(upper, lower)
    assert [(i, j) for i, j, _ in overlapping_pairs(garment)] == [(0, 1)]
    assert overlapping_pairs(garment)[0][2] == pytest.approx(400.0, rel=1e-6)  # a 40 x 10 cm band
    separated = separate_layers(garment)
    assert dict(separated.layer_shifts_cm) == {"upper": LAYER_GAP_CM / 2, "lower": -LAYER_GAP_CM / 2}
    flat_u, z_u = _depth(separated, "upper")
    flat_l, z_l = _depth(separated, "lower")
    assert flat_u == flat_l == 0.0  # moved, not tilted
    assert (z_u, z_l) == pytest.approx((20.0 + LAYER_GAP_CM / 2, 20.0 - LAYER_GAP_CM / 2))
    assert overlapping_pairs(separated, LAYER_GAP_CM * 0.99) == []
    # nothing but the placement changes
    for a, b in zip(garment.panels, separated.panels):
        assert np.array_equal(a.uv, b.uv) and np.array_equal(a.triangles, b.triangles)
        assert np.allclose(a.positions[:, :2], b.positions[:, :2])


def test_panels_that_only_touch_or_lie_apart_are_left_where_they_are():
    left = _rect("left", 20.0, 30.0, (-20.0, 60.0, 20.0))
    right = _rect("right", 20.0, 30.0, (0.0, 60.0, 20.0))  # side by side: they share an edge
    behind = _rect("behind", 40.0, 30.0, (-20.0, 60.0, 20.0 - 3 * LAYER_GAP_CM))  # parallel, 3 gaps back
    garment = _garment(left, right, behind)
    assert overlapping_pairs(garment) == [] and layer_shifts(garment) == {}
    assert separate_layers(garment) is garment


def test_panels_facing_opposite_ways_move_along_their_own_normals_to_the_right_side():
    # a back panel (facing -z: rotated half a turn about y) lying in the plane of a front panel:
    # the higher one ends up on the +z side of the group's first panel either way
    front = _rect("front", 40.0, 30.0, (0.0, 40.0, 20.0))
    back = _rect("back", 40.0, 30.0, (40.0, 60.0, 20.0), rotation=(0.0, 180.0, 0.0))
    garment = _garment(front, back)
    separated = separate_layers(garment)
    assert _depth(separated, "back")[1] == pytest.approx(20.0 + LAYER_GAP_CM / 2)
    assert _depth(separated, "front")[1] == pytest.approx(20.0 - LAYER_GAP_CM / 2)


def test_a_chain_of_overlaps_takes_as_few_layers_as_its_colouring_needs():
    # three tiers, each overlapping the next only: the top and bottom tier share a layer
    tiers = [_rect(f"tier{k}", 40.0, 30.0, (0.0, 60.0 - 25.0 * k, 20.0)) for k in range(3)]
    shifts = dict(separate_layers(_garment(*tiers)).layer_shifts_cm)
    assert shifts == {"tier0": LAYER_GAP_CM / 2, "tier1": -LAYER_GAP_CM / 2, "tier2": LAYER_GAP_CM / 2}


def test_corpus_levels_skirt_tiers_are_separated():
    spec = CORPUS / "random" / "dev_1108" / "specification.json"
    if not spec.exists():
        pytest.skip("corpus not available (needs ../shared)")
    from d2gc.pattern.gcjson import read_pattern_file

    pattern, _ = read_pattern_file(str(spec))
    separated = separate_layers(mesh_pattern(pattern, 4.0))
    # each tier's lower neighbour starts over its hem: upper tiers out, lower tiers in
    assert dict(separated.layer_shifts_cm) == {"skirt_front": 0.5, "skirt_back": 0.5,
                                               "skirt_front_0": -0.5, "skirt_back_0": -0.5}
