"""Success checks: each failure reason named, in a fixed priority order."""

from __future__ import annotations

import numpy as np
import pytest

from d2gc.codes import registry
from d2gc.sim.checks import CHECK_ORDER, decide, fallen_to_floor_fraction
from d2gc.sim.drape import FAILURE_CODES
from d2gc.sim.solver import SimRun

GOOD = {"frames": 100, "moving_fraction": 0.0, "inside_fraction": 0.0, "placed_inside_fraction": 0.0, "body_crossing_fraction": 0.0,
        "seam_crossing_fraction": 0.0, "self_crossing_fraction": 0.0, "seam_gap_max_m": 0.004,
        "seam_open_fraction": 0.0, "top_drop_m": 0.01, "median_drop_m": 0.01,
        "on_floor_fraction": 0.0, "held_drop_m": 0.0}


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
    ({"settled": False}, {}, "not-settled"),
])
def test_each_failure_has_its_reason(run_kw, measure, reason):
    result = decide(_run(**run_kw), {**GOOD, **measure})
    assert result.reason == reason and not result.success


def test_the_first_reason_in_order_wins_and_all_are_listed():
    result = decide(_run(settled=False), {**GOOD, "self_crossing_fraction": 0.05, "inside_fraction": 0.2})
    assert result.reasons == ("penetration", "self-intersection", "not-settled")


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
