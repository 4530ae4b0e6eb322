"""Success checks: each failure reason named, in a fixed priority order."""

from __future__ import annotations

import numpy as np
import pytest

from d2gc.diagnostics.codes import registry
from d2gc.sim.checks import CHECK_ORDER, decide, fallen_to_floor_fraction, slit_lengths
from d2gc.sim.drape import FAILURE_CODES
from d2gc.sim.mesh import GarmentMesh, PanelMesh
from d2gc.sim.solver import SimRun

GOOD = {"frames": 100, "moving_fraction": 0.0, "inside_fraction": 0.0, "placed_inside_fraction": 0.0, "body_crossing_fraction": 0.0,
        "seam_crossing_fraction": 0.0, "self_crossing_fraction": 0.0, "seam_gap_max_m": 0.004,
        "seam_open_fraction": 0.0, "top_drop_m": 0.01, "median_drop_m": 0.01,
        "on_floor_fraction": 0.0, "held_drop_m": 0.0, "body_poke_max_m": 0.0, "seam_slit_max_m": 0.0,
        "seam_slit_total_m": 0.0}


def _run(**kw):
    base = dict(positions=np.zeros((3, 3)), frames=100, settled=True, timed_out=False, exploded=False,
                moving_fraction=0.0)
    base.update(kw)
    return SimRun(**base)


def test_a_good_drape_succeeds():
    result = decide(_run(), GOOD)
    assert result.success and result.reasons == ()


@pytest.mark.parametrize("run_kw,measure,reason", [
    ({"exploded": True, "settled": False}, {}, "explosion"),
    ({"timed_out": True, "settled": False}, {}, "timeout"),
    ({}, {"inside_fraction": 0.2}, "penetration"),
    ({}, {"seam_crossing_fraction": 0.5}, "penetration"),
    ({}, {"placed_inside_fraction": 0.3}, "penetration"),
    ({}, {"self_crossing_fraction": 0.05}, "self-intersection"),
    ({}, {"median_drop_m": 0.3}, "slid-off"),
    ({}, {"held_drop_m": 0.12}, "slid-off"),
    ({}, {"seam_open_fraction": 0.5}, "seam-open"),
    ({}, {"seam_slit_max_m": 0.10}, "seam-open"),
    ({}, {"body_poke_max_m": 0.03}, "penetration"),
    ({"settled": False}, {}, "not-settled"),
])
def test_each_failure_has_its_reason(run_kw, measure, reason):
    result = decide(_run(**run_kw), {**GOOD, **measure})
    assert result.reason == reason and not result.success


def test_the_first_reason_in_order_wins_and_all_are_listed():
    result = decide(_run(), {**GOOD, "self_crossing_fraction": 0.05, "inside_fraction": 0.2,
                             "seam_open_fraction": 0.5})
    assert result.reasons == ("penetration", "self-intersection", "seam-open")


def test_a_run_the_frame_cap_stopped_says_so_first():
    # `d2gc drape --frames 20`: the seams are still closing when the cap stops the run; what
    # the checks find on that frame comes after the reason it is no drape yet
    result = decide(_run(settled=False), {**GOOD, "seam_open_fraction": 0.6, "inside_fraction": 0.2})
    assert result.reason == "not-settled"
    assert result.reasons == ("not-settled", "penetration", "seam-open")


def test_the_t_shirt_at_4_cm_fails_for_what_its_pictures_show():
    """examples/t-shirt.yaml at 4 cm: 0.3 % of its edges through the body, all at one sleeve
    (5.3 cm of cloth edge inside the arm: a grey spot in the front picture), no seam pair over
    2 cm apart, and the centre back open by up to 1.5 cm over 12 cm (its measures, rounded)."""
    shirt = {**GOOD, "body_crossing_fraction": 0.0032, "seam_gap_max_m": 0.0146, "seam_open_fraction": 0.0,
             "body_poke_max_m": 0.053, "seam_slit_max_m": 0.13}
    result = decide(_run(), shirt)
    assert result.reasons == ("penetration", "seam-open")


def test_a_failure_says_where_to_look():
    from d2gc.sim.checks import where_it_failed

    found = {**GOOD, "body_poke_max_m": 0.053, "body_poke_depth_m": 0.021, "body_poke_panel": "left_sleeve_f",
             "seam_slit_max_m": 0.131, "seam_slit_panels": ["right_btorso", "left_btorso"]}
    assert where_it_failed(found) == [
        ("the body comes through panel 'left_sleeve_f' (5.3 cm of cloth edge inside it, its deepest cloth "
         "vertex 21 mm inside)"),
        "the seam of 'right_btorso' and 'left_btorso' is open over 13.1 cm"]
    # a poke between cloth vertices outside the body
    assert where_it_failed({**found, "body_poke_depth_m": 0.0, "seam_slit_max_m": 0.0}) == [
        "the body comes through panel 'left_sleeve_f' (5.3 cm of cloth edge inside it, its cloth vertices outside it)"]
    # below the thresholds: nothing to point at
    assert where_it_failed({**found, "body_poke_max_m": 0.007, "seam_slit_max_m": 0.02}) == []


def _stitched_strips(gaps_cm, step_cm: float = 4.0) -> tuple[GarmentMesh, np.ndarray]:
    """Two strips sewn along one edge of len(gaps_cm) pairs, ``step_cm`` apart at rest, and
    positions (m) in which pair i lies gaps_cm[i] apart."""
    n = len(gaps_cm)
    uv = np.stack([np.arange(n) * step_cm, np.zeros(n)], axis=1)
    tris = np.array([[0, 1, 2]]) if n >= 3 else np.zeros((0, 3), dtype=int)
    strips = tuple(PanelMesh(name, uv, tris, (np.arange(n),), np.zeros((n, 3))) for name in ("a", "b"))
    garment = GarmentMesh(strips, (0, n), np.stack([np.arange(n), n + np.arange(n)], axis=1), step_cm,
                          stitch_starts=(0,))
    x = np.zeros((2 * n, 3))
    x[:n, 0] = x[n:, 0] = uv[:, 0] / 100
    x[n:, 2] = np.asarray(gaps_cm) / 100
    return garment, x


def test_a_slit_is_measured_along_the_stitch_to_where_it_closes():
    # the gap changes linearly between pairs: 0 -> 1 cm opens past 0.6 cm 40 % of the way
    garment, x = _stitched_strips([0.0, 1.0, 1.0, 0.0, 0.0])
    assert slit_lengths(x, garment, 0.006) == pytest.approx([0.016 + 0.04 + 0.016])
    assert slit_lengths(x, garment, 0.008) == pytest.approx([0.008 + 0.04 + 0.008])


def test_two_slits_on_one_stitch_are_two():
    garment, x = _stitched_strips([1.0, 1.0, 0.0, 0.0, 2.0])
    assert sorted(slit_lengths(x, garment, 0.006)) == pytest.approx([0.028, 0.04 + 0.016])


def test_a_seam_shut_to_a_hairline_has_no_slit():
    # the 4 cm skirts: every seam within 7 mm, a line in the pictures but no opening
    from d2gc.sim.checks import Thresholds

    garment, x = _stitched_strips([0.5, 0.3, 0.65, 0.4, 0.2, 0.68])
    assert len(slit_lengths(x, garment, Thresholds().slit_gap_m)) == 0


def test_every_failure_reason_has_a_registered_code():
    assert set(FAILURE_CODES) == set(CHECK_ORDER)
    table = registry()
    for code in FAILURE_CODES.values():
        assert table[code].explanation


def test_a_hood_dropping_onto_the_head_is_not_a_slide():
    # the garment's top fell 11 cm (a hood placed above the head) but the garment did not
    result = decide(_run(), {**GOOD, "top_drop_m": 0.11, "median_drop_m": -0.01})
    assert result.success


def test_a_hem_drafted_to_the_floor_has_not_fallen_but_cloth_dropping_onto_it_has():
    floor = 0.0
    start = np.array([0.03, 0.5, 1.0, 0.6])  # a hem 3 cm above the floor, cloth higher up
    settled = np.array([0.005, 0.45, 0.98, 0.55])  # the hem touches the floor, the rest hangs
    assert fallen_to_floor_fraction(start, settled, floor) == 0.0
    slid = np.array([0.005, 0.01, 0.98, 0.01])  # two vertices fell 50-60 cm onto the floor
    assert fallen_to_floor_fraction(start, slid, floor) == 0.5


def test_a_gown_whose_hem_hangs_to_the_floor_has_not_slid():
    """random/dev_1168 at 1 cm (H200, session 12): 1.9 % of its cloth more than 10 cm lower at the
    body's lowest point, its median 1.8 cm higher, its waist and top 6.5 cm lower: it sits right."""
    result = decide(_run(), {**GOOD, "on_floor_fraction": 0.019, "median_drop_m": -0.018, "held_drop_m": 0.065})
    assert result.success


def _box(half: float) -> tuple[np.ndarray, np.ndarray]:
    """A cube centred at the origin, triangles wound outwards."""
    v = np.array([[x, y, z] for x in (-half, half) for y in (-half, half) for z in (-half, half)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return v, np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])


def test_edges_through_the_body_that_share_a_vertex_make_one_poke(wp):
    from d2gc.sim.checks import body_pokes
    from d2gc.sim.queries import BodyQueries

    queries = BodyQueries(*_box(0.1))
    # two edges through the box meeting at a vertex (one poke), one apart from them (another)
    x = np.array([[-0.15, 0.0, 0.0], [0.15, 0.0, 0.0], [-0.15, 0.0, 0.05], [0.0, -0.15, -0.05],
                  [0.0, 0.15, -0.05], [0.3, 0.3, 0.3]])
    edges = np.array([[0, 1], [1, 2], [3, 4], [1, 5]])
    crossing = queries.segments_through(x[edges[:, 0]], x[edges[:, 1]])
    assert crossing.tolist() == [True, True, True, False]
    pokes = sorted(p.length_m for p in body_pokes(x, edges, crossing, queries))
    # each edge has 20 cm inside the box: measured on 8 samples, 3/4 of its 30 cm
    assert pokes == pytest.approx([0.225, 0.45], abs=0.02)


def _ridge() -> tuple[np.ndarray, np.ndarray]:
    """A prism along z whose cross-section is the triangle (-0.1, 0), (0.1, 0), (0, 0.1): a ridge
    along y = 0.1 - |x|, triangles wound outwards."""
    v = np.array([[x, y, z] for z in (-0.1, 0.1) for x, y in ((-0.1, 0.0), (0.1, 0.0), (0.0, 0.1))])
    tris = [(0, 2, 1), (3, 4, 5), (0, 1, 4), (0, 4, 3), (1, 2, 5), (1, 5, 4), (2, 0, 3), (2, 3, 5)]
    return v, np.array(tris)


def _cloth_over_the_ridge(sunk_m: float) -> tuple[GarmentMesh, np.ndarray, np.ndarray]:
    """A strip of cloth across the ridge: 4 columns (x = -3, -1, 1, 3 cm) of 5 rows, its vertices
    1 mm outside the faces, the two middle columns then moved ``sunk_m`` down into the body;
    the grid's edges and diagonals. The edges between the middle columns cut the ridge's crest."""
    cols, rows = np.array([-0.03, -0.01, 0.01, 0.03]), np.linspace(-0.02, 0.02, 5)
    x = np.array([[c, 0.1 - abs(c) + 0.001 * np.sqrt(2.0), z] for z in rows for c in cols])
    x[np.isin(np.arange(len(x)) % 4, (1, 2)), 1] -= sunk_m
    at = lambda i, j: 4 * i + j  # row i, column j
    tris = np.array([t for i in range(4) for j in range(3)
                     for t in ((at(i, j), at(i, j + 1), at(i + 1, j + 1)), (at(i, j), at(i + 1, j + 1), at(i + 1, j)))])
    uv = x[:, [0, 2]] * 100
    panel = PanelMesh("collar", uv, tris, (np.arange(4),), np.zeros((len(x), 3)))
    garment = GarmentMesh((panel,), (0,), np.zeros((0, 2), dtype=int), 1.0)
    from d2gc.sim.queries import mesh_edges

    return garment, x, mesh_edges(tris)


def test_cloth_lying_on_a_ridge_is_told_from_cloth_sunk_into_it_by_its_depth(wp):
    """Cloth on a sharply curved part of the body (a high collar under the jaw at 1 cm) has its
    vertices on the surface while its straight edges cut the body: a poke by length, none by
    depth. Sunk 2 cm into the body, the same cloth is a poke by both."""
    from d2gc.sim.checks import Thresholds, _pokes, body_pokes
    from d2gc.sim.queries import BodyQueries

    queries = BodyQueries(*_ridge())
    assert queries.signed_distance(np.array([[0.0, 0.05, 0.0]]))[0] < 0.0
    by_depth = Thresholds(poke_depth_m=0.005)
    garment, x, edges = _cloth_over_the_ridge(0.0)
    crossing = queries.segments_through(x[edges[:, 0]], x[edges[:, 1]])
    (on,) = body_pokes(x, edges, crossing, queries)
    assert on.length_m > Thresholds().poke_length_m and on.depth_m == 0.0
    measured = _pokes(x, edges, queries, garment, True, by_depth)
    assert measured["body_poke_max_m"] == 0.0 and measured["body_poke_panel"] is None
    assert measured["body_poke_shallow_max_m"] == pytest.approx(on.length_m)
    # the default counts every patch: the depth is reported, the verdict left to the length
    assert _pokes(x, edges, queries, garment, True)["body_poke_max_m"] == pytest.approx(on.length_m)

    garment, x, edges = _cloth_over_the_ridge(0.02)
    measured = _pokes(x, edges, queries, garment, True, by_depth)
    # 2 cm below a face of slope 1 is 2 / sqrt(2) cm from it
    assert measured["body_poke_depth_m"] == pytest.approx(0.02 / np.sqrt(2.0) - 0.001, abs=0.001)
    assert measured["body_poke_max_m"] > by_depth.poke_length_m and measured["body_poke_panel"] == "collar"
    assert measured["body_poke_shallow_max_m"] == 0.0
