"""The sleeve cap rule and the evening of the openings (d2gc/runtime/builtins/sleeves.py)."""

import math

import numpy as np
import pytest

from d2gc.runtime.builtins import sleeves as bs
from d2gc.runtime.operators import Edge

# The t-shirt on mean_all (sleeves.md §3, §4): armhole widths, depth, rest angle, mix.
TSHIRT_FRONT = (10.158015, 18.44148, 0.378347, 0.1)
TSHIRT_BACK = (7.8015525, 18.44148, 0.378347, 0.1)
# GarmentCode's own front cap for it (sleeves.md §4.3), to within its chaotic optimiser.
GC_FRONT_CAP = [(10.158015, 18.441480), (10.131968, 7.233427), (4.259776, 4.332387), (1.595246, -3.100210)]

CASES = [TSHIRT_FRONT, TSHIRT_BACK,
         (10.158015, 18.44148, math.radians(45), 0.1), (10.158015, 18.44148, 0.378347, -0.9),
         (10.158015, 18.44148, 0.378347, 0.8), (6.0, 30.0, 0.378347, 0.1), (17.07, 45.25, 0.378, 0.1),
         (3.0, 25.0, math.radians(50), 0.8), (15.0, 12.0, math.radians(10), -0.9)]


def _targets(incl, depth, rest, mix):
    u = np.array([-math.sin(rest), -math.cos(rest)])
    blend = (1 - mix) * u + (np.array([0.0, -mix]) if mix > 0 else np.array([mix, 0.0]))
    return u, blend / np.linalg.norm(blend)


def _unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


@pytest.mark.parametrize("case", CASES)
def test_cap_meets_length_and_tangents_exactly(case):
    q = np.array(bs.solve_cap(*case))
    incl, depth, rest, mix = case
    u, tau1 = _targets(*case)
    target = bs.cubic_length(bs.projection_points(incl, depth))
    assert abs(bs.cubic_length(q) - target) < 1e-9
    assert np.allclose(q[0], (incl, depth))
    assert np.allclose(_unit(q[1] - q[0]), (0.0, -1.0), atol=1e-12)
    assert np.allclose(_unit(q[3] - q[2]), tau1, atol=1e-12)
    assert np.allclose(_unit(q[3] - q[0]), u, atol=1e-12)  # the end slides along the rest direction


@pytest.mark.parametrize("case", CASES)
def test_cap_is_a_minimum_of_its_objective(case):
    frame = bs._CapFrame(*case)
    q = np.array(bs.solve_cap(*case))
    l0, l1 = np.linalg.norm(q[1] - q[0]), np.linalg.norm(q[3] - q[2])
    best = frame.objective(np.array([l0]), np.array([l1]))[0]
    ring = np.array([(math.cos(a), math.sin(a)) for a in np.linspace(0, 2 * math.pi, 12, endpoint=False)])
    for radius in (1e-3, 1e-2, 1e-1):
        around = frame.objective(l0 + radius * ring[:, 0], l1 + radius * ring[:, 1])
        assert np.all(around >= best - 1e-12)


def test_cap_is_deterministic():
    first = bs.solve_cap(*TSHIRT_FRONT)
    bs.solve_cap.cache_clear()
    assert bs.solve_cap(*TSHIRT_FRONT) == first


def test_tshirt_cap_is_close_to_garmentcodes():
    ours = Edge.cubic(*[bs.solve_cap(*TSHIRT_FRONT)[i] for i in (0, 3, 1, 2)], relative=False)
    theirs = Edge.cubic(*[GC_FRONT_CAP[i] for i in (0, 3, 1, 2)], relative=False)
    a = np.array([ours.point(t) for t in np.linspace(0, 1, 200)])
    b = np.array([theirs.point(t) for t in np.linspace(0, 1, 200)])
    gap = np.linalg.norm(a[:, None] - b[None], axis=-1)
    assert max(gap.min(0).max(), gap.min(1).max()) < 0.2  # cm; GarmentCode moves by up to 1.7 cm itself


def test_bad_armhole_is_a_geometry_error():
    with pytest.raises(bs.GeometryError):
        bs.solve_cap(0.0, 18.0, 0.4, 0.1)


def _opening(case):
    q = bs.solve_cap(*case)
    return Edge.cubic(q[0], q[3], q[1], q[2], relative=False).reversed()


def test_evening_moves_the_front_top_to_the_back():
    fronts, backs = bs.even_openings(_opening(TSHIRT_FRONT), _opening(TSHIRT_BACK))
    assert len(fronts) == 1 and len(backs) == 2
    chord_f = np.subtract(fronts[-1].end, fronts[0].start)
    chord_b = np.subtract(backs[-1].end, backs[0].start)
    assert np.allclose(chord_f, chord_b, atol=1e-9)
    assert 0.3 < backs[1].length() < 0.9  # the moved piece (GarmentCode: 0.560 cm)
    # each opening turns about its underarm point (sleeves.md §5 step 6), by a small angle
    assert fronts[0].start == _opening(TSHIRT_FRONT).start and backs[0].start == _opening(TSHIRT_BACK).start
    assert 0 < chord_f[0] < chord_f[1]


def test_evening_is_skipped_for_equal_widths():
    front = _opening(TSHIRT_FRONT)
    fronts, backs = bs.even_openings(front, _opening(TSHIRT_FRONT))
    assert fronts == (front,) and len(backs) == 1


def test_evening_without_intersection_only_turns():
    # a back wider than the front: nothing to move (GarmentCode's no-split case, sleeves.md §5)
    fronts, backs = bs.even_openings(_opening(TSHIRT_BACK), _opening(TSHIRT_FRONT))
    assert len(fronts) == 1 and len(backs) == 1
    assert abs(fronts[0].length() - _opening(TSHIRT_BACK).length()) < 1e-9
