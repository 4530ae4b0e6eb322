"""The fitted waistband is two annulus sectors narrowing to the waist: on a body whose front takes
more of the waist than of the hips (inside every measurement range) a sector would need a negative
radius; the body is refused with body-not-buildable naming the way out, not drawn metres long."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

import d2gc

MEAN = yaml.safe_load((Path(__file__).resolve().parents[2] / "examples" / "mean-body.yaml").read_text())
MEAN = MEAN.get("body", MEAN)
# 39 % of the waist at the back (the range allows 36-64 %): the front's share of the waist exceeds its
# share of the hips, so the band would have to widen upwards
NARROW_BACK = {**MEAN, "waist_back_width": 33.0}


@pytest.mark.parametrize("bottom", ["PencilSkirt", "Pants", "SkirtCircle"])
def test_a_waistband_that_would_widen_upwards_is_a_body_not_buildable(bottom):
    result = d2gc.compile({"design": {"meta": {"bottom": bottom, "wb": "FittedWB"}}, "body": NARROW_BACK})
    errors = [d for d in result.diagnostics if d.is_error]
    assert [d.code for d in errors] == ["body-not-buildable"]
    assert "fitted waistband's front" in errors[0].message
    assert "StraightWB" in errors[0].hint


def test_the_same_body_takes_a_straight_waistband():
    result = d2gc.compile({"design": {"meta": {"bottom": "PencilSkirt", "wb": "StraightWB"}}, "body": NARROW_BACK})
    assert result.ok


def test_a_body_with_room_for_the_cone_still_gets_the_fitted_waistband():
    result = d2gc.compile({"design": {"meta": {"bottom": "PencilSkirt", "wb": "FittedWB"}},
                           "body": {**MEAN, "waist_back_width": 35.0}})
    assert result.ok
