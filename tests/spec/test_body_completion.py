"""Bodies from a few measurements: `body: {height: 170, ...}` is completed from GarmentCode's mean bodies.

The estimator (d2gc.inputs.body_estimate) keeps every given value, estimates the rest within
each measurement's plausible range and says which it estimated (``body-estimated``); a body
without its height is refused (``body-missing-measurement``).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from d2gc.inputs.body import _CONSISTENCY, BY_NAME, MEAN_ALL, MEASUREMENTS, read_body
from d2gc.inputs.body_estimate import BODIES_DIR, SHAPE_PATH, bundled_bodies, complete
from d2gc.inputs.source import load_text
from d2gc.inputs.strategies import body_measurements
from shared_data import shared_path

SHARED_BODIES = shared_path("garmentcode", "bodies")
NAMES = [m.name for m in MEASUREMENTS]

SUBSETS = {
    "the issue's four": {"height": 170, "bust": 92, "waist": 74, "hips": 100},
    "height alone": {"height": 170},
    "short": {"height": 135},
    "tall": {"height": 205},
    "small": {"height": 150, "bust": 78, "waist": 60, "hips": 84},
    "large": {"height": 172, "bust": 128, "waist": 112, "hips": 134},
    "lengths": {"height": 180, "waist_line": 45, "hips_line": 20, "head_l": 28},
    "mixed": {"height": 165, "waist": 70, "arm_length": 55, "shoulder_w": 38},
    "parts of girths": {"height": 168, "underbust": 75, "leg_circ": 70, "waist_back_width": 33},
    "all but one": {k: v for k, v in MEAN_ALL.items() if k != "waist"},
}


def _read(measurements: dict, path: str = "b.yaml"):
    text = "body:\n" + "".join(f"  {k}: {v}\n" for k, v in measurements.items())
    doc, problems = load_text(text, path)
    assert doc is not None and not problems
    return read_body(doc)


def _consistent(values) -> bool:
    return all(holds(values) for _, holds, _ in _CONSISTENCY)


# --- the bundled bodies ------------------------------------------------------------------------

def test_the_bundled_bodies_are_garmentcodes_with_their_licence():
    licence = (BODIES_DIR / "LICENSE").read_text(encoding="utf-8")
    assert licence.startswith("MIT License") and "Maria Korosteleva" in licence
    assert set(bundled_bodies()) == set(SHAPE_PATH)
    assert dict(bundled_bodies()["mean_all"]) == dict(MEAN_ALL)  # the embedded default is the same body
    for name, body in bundled_bodies().items():
        assert sorted(body) == sorted(NAMES), name


def test_the_bundled_bodies_are_byte_copies_of_the_reference():
    if not SHARED_BODIES.is_dir():
        pytest.skip(f"reference material {SHARED_BODIES} is absent")
    for name in SHAPE_PATH:
        assert (BODIES_DIR / f"{name}.yaml").read_bytes() == (SHARED_BODIES / f"{name}.yaml").read_bytes()


@pytest.mark.parametrize("name", SHAPE_PATH)
def test_each_bundled_body_is_reproduced_from_four_measurements(name):
    body = bundled_bodies()[name]
    completion = complete({k: body[k] for k in ("height", "bust", "waist", "hips")})
    assert dict(completion.template) == {name: 1.0}
    for key in NAMES:
        assert completion.values[key] == pytest.approx(body[key], abs=0.05 + 1e-9), key  # estimates are to 0.1


# --- completing --------------------------------------------------------------------------------

@pytest.mark.parametrize("label", SUBSETS)
def test_a_partial_body_is_completed(label):
    given_values = SUBSETS[label]
    body, problems = _read(given_values)
    assert body is not None, problems
    estimated = [n for n in NAMES if n not in given_values]
    assert sorted(body.measurements) == sorted(NAMES)
    assert body.estimated == frozenset(estimated)
    for name, value in given_values.items():
        assert body.measurements[name] == value  # kept exactly, not rounded
    for name, value in body.measurements.items():
        spec = BY_NAME[name]
        assert spec.low <= value <= spec.high, (name, value)
    for name in estimated:
        assert body.measurements[name] * 10 == pytest.approx(round(body.measurements[name] * 10), abs=1e-6)
    assert _consistent(body.measurements)
    [info] = [d for d in problems if d.code == "body-estimated"]
    assert [d.code for d in problems] == ["body-estimated"]
    assert info.severity.value == "info"
    assert list(info.ctx["estimated"]) == estimated
    assert all(name in info.message for name in estimated)
    assert sorted(info.ctx["given"]) == sorted(given_values)
    assert {n: info.ctx["values"][n] for n in estimated} == {n: body.measurements[n] for n in estimated}
    assert info.location.pointer == "/body" and info.location.line == 1
    assert math.isclose(sum(info.ctx["template"].values()), 1.0)


def test_height_alone_scales_the_mean_body():
    completion = complete({"height": 1.2 * MEAN_ALL["height"]})
    assert dict(completion.template) == {"mean_all": 1.0}
    for name in ("head_l", "waist_line", "hips_line", "arm_length", "bust_line"):
        assert completion.values[name] == pytest.approx(1.2 * MEAN_ALL[name], abs=0.05), name
    # girths grow as the square root of height (weight about as height squared)
    for name in ("bust", "waist", "hips", "underbust"):
        assert completion.values[name] == pytest.approx(math.sqrt(1.2) * MEAN_ALL[name], abs=0.05), name
    assert completion.values["arm_pose_angle"] == round(MEAN_ALL["arm_pose_angle"], 1)


def test_an_estimated_girth_follows_the_girths_given():
    # the bust is not given: it follows the waist and the hips, whichever order the groups are in
    small = complete({"height": 170, "waist": 70, "hips": 95}).values
    large = complete({"height": 170, "waist": 120, "hips": 140}).values
    assert large["bust"] > small["bust"] + 30
    for part in ("back_width", "underbust", "waist_back_width", "hip_back_width", "leg_circ"):
        assert large[part] > small[part], part


def test_estimated_parts_stay_smaller_than_their_wholes_and_a_front_longer_than_its_back():
    values = complete({"height": 180, "waist_line": 45}).values
    assert values["waist_over_bust_line"] > values["waist_line"]
    for part, whole in (("waist_back_width", "waist"), ("hip_back_width", "hips"), ("back_width", "bust"),
                        ("underbust", "bust"), ("neck_w", "shoulder_w")):
        assert values[part] < values[whole], part


def test_the_shape_follows_the_proportions_given():
    # a waist much smaller than the hips is mean_female's shape; one close to them mean_male's
    assert dict(complete({"height": 170, "waist": 70, "hips": 100}).template) == {"mean_female": 1.0}
    assert dict(complete({"height": 180, "waist": 98, "hips": 104}).template) == {"mean_male": 1.0}


def test_the_hip_inclination_follows_the_side_slope():
    straight = complete({"height": 170, "waist": 98, "hips": 100}).values["hip_inclination"]
    curved = complete({"height": 170, "waist": 70, "hips": 110}).values["hip_inclination"]
    assert 0 < straight < 3 < 15 < curved


def test_a_full_garmentcode_body_without_vert_bust_line_is_not_estimated():
    full = {k: v for k, v in MEAN_ALL.items() if k != "vert_bust_line"}
    body, problems = _read(full)
    assert problems == [] and body.estimated == frozenset()
    assert "vert_bust_line" not in body.measurements


def test_the_completion_is_deterministic():
    assert complete(SUBSETS["mixed"]) == complete(dict(SUBSETS["mixed"]))


# --- refused ----------------------------------------------------------------------------------

@pytest.mark.parametrize("measurements", [{"bust": 92, "waist": 74, "hips": 100}, {},
                                          {k: v for k, v in MEAN_ALL.items() if k != "height"}])
def test_a_body_without_its_height_is_refused(measurements):
    text = "body:\n" + "".join(f"  {k}: {v}\n" for k, v in measurements.items()) if measurements else "body: {}\n"
    doc, _ = load_text(text, "b.yaml")
    body, problems = read_body(doc)
    assert body is None
    [error] = [d for d in problems if d.is_error]
    assert error.code == "body-missing-measurement"
    assert list(error.ctx["missing"]) == ["height"]
    assert "height" in error.message and "`height: <cm>`" in error.hint
    assert error.location.pointer == "/body" and error.location.line == 1


def test_an_inconsistency_that_comes_from_an_estimate_says_so():
    # head and back given long on a short body: the estimated hip depth leaves no leg
    body, problems = _read({"height": 120, "head_l": 40, "waist_line": 60})
    assert body is None
    [error] = [d for d in problems if d.is_error]
    assert error.code == "body-inconsistent"
    assert "hips_line estimated" in error.message and error.hint == "give hips_line too"
    assert list(error.ctx["estimated"]) == ["hips_line"]


def test_other_errors_are_reported_with_the_missing_height():
    body, problems = _read({"waist": 0.74, "_leg_length": 80})
    assert body is None
    assert sorted(d.code for d in problems) == ["body-derived-ignored", "body-implausible", "body-missing-measurement"]


# --- any subset of a plausible body ------------------------------------------------------------

@settings(max_examples=60, deadline=None, database=None)
@given(body_measurements(), st.sets(st.sampled_from([n for n in NAMES if n != "height"]), max_size=12))
def test_any_subset_of_a_plausible_body_completes_in_range(full, names):
    given_values = {"height": full["height"], **{n: full[n] for n in names}}
    body, problems = _read(given_values)
    assert body is not None, problems
    assert all(body.measurements[n] == v for n, v in given_values.items())
    assert all(BY_NAME[n].low <= v <= BY_NAME[n].high for n, v in body.measurements.items())
    assert [d.code for d in problems] == ["body-estimated"]


def test_a_completed_body_reads_back_as_itself():
    body, _ = _read(SUBSETS["the issue's four"])
    again, problems = _read(dict(body.measurements))
    assert problems == [] and dict(again.measurements) == dict(body.measurements)


def test_the_bundled_yaml_is_garmentcodes_body_format():
    for name in SHAPE_PATH:
        data = yaml.safe_load((BODIES_DIR / f"{name}.yaml").read_text(encoding="utf-8"))
        assert list(data) == ["body"]
