"""Measuring the neck, shoulders and arms of a body mesh; checked on GarmentCode's mean_all.obj."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
import yaml

from d2gc.sim.bodymesh import BodyMesh, read_body_mesh

from simcase import SHARED

# d2gc.sim re-exports the function measure_body, which hides the module of that name.
mb = importlib.import_module("d2gc.sim.measure_body")

# How far d2gc's tape-measure definitions may land from GarmentCode's landmark ones on mean_all.
DEFINITION_TOLERANCE = {"neck_w": 1.0, "wrist": 0.5, "arm_length": 0.6, "shoulder_w": 1.2, "arm_pose_angle": 3.0,
                        "height": 0.1, "bust": 2.6, "underbust": 2.8, "waist": 0.5, "hips": 0.5, "leg_circ": 0.8}


def _box(height=1.7) -> BodyMesh:
    v = np.array([[x, y, z] for x in (-0.2, 0.2) for y in (0.0, height) for z in (-0.1, 0.1)], dtype=float)
    quads = np.array([(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]) - 1
    return BodyMesh(v, np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]]))


@pytest.fixture(scope="module")
def mean_all(body_obj_path):
    body = read_body_mesh(body_obj_path)
    values, arms = mb.measure_limbs(body)
    return body, {**values, **mb.measure_body(body)}, arms


@pytest.fixture(scope="module")
def mean_all_yaml():
    return yaml.safe_load((SHARED / "garmentcode" / "bodies" / "mean_all.yaml").read_text())["body"]


def test_plane_section_of_a_box_is_its_outline():
    loops = mb.plane_loops(_box(), (0.0, 0.8, 0.0), (1.0, 0.0, 0.0))
    assert len(loops) == 1
    assert mb.loop_girth(loops[0], (1.0, 0.0, 0.0)) == pytest.approx(2 * (1.7 + 0.2), abs=1e-9)
    tilted = mb.plane_loops(_box(), (0.0, 0.8, 0.0), (0.0, 1.0, 1.0))  # 45 degrees through the box
    assert mb.loop_girth(tilted[0], (0.0, 1.0, 1.0)) == pytest.approx(2 * 0.4 + 2 * 0.2 * np.sqrt(2), abs=1e-9)


def test_a_body_without_arms_gets_nan_not_an_exception():
    values, arms = mb.measure_limbs(_box())
    assert set(values) == set(mb.LIMB_MEASUREMENTS) and arms == {}
    assert all(np.isnan(v) for v in values.values())


def test_watertight_detects_a_hole():
    box = _box()
    assert mb.is_watertight(box)
    assert not mb.is_watertight(BodyMesh(box.vertices, box.triangles[1:]))
    flipped = box.triangles.copy()
    flipped[0] = flipped[0, ::-1]
    assert not mb.is_watertight(BodyMesh(box.vertices, flipped))


def test_mean_all_is_watertight(mean_all):
    assert mb.is_watertight(mean_all[0])


def test_mean_all_limbs_agree_with_garmentcode(mean_all, mean_all_yaml):
    _, measured, _ = mean_all
    for name, tolerance in DEFINITION_TOLERANCE.items():
        assert abs(measured[name] - mean_all_yaml[name]) < tolerance, (name, measured[name], mean_all_yaml[name])


def test_offsets_are_what_mean_all_measures(mean_all, mean_all_yaml):
    """GARMENTCODE_OFFSET is d2gc's measure minus GarmentCode's value on mean_all: re-derive it."""
    _, measured, _ = mean_all
    assert set(mb.GARMENTCODE_OFFSET) == set(mb.TORSO_MEASUREMENTS + mb.LIMB_MEASUREMENTS)
    for name, offset in mb.GARMENTCODE_OFFSET.items():
        assert measured[name] - mean_all_yaml[name] == pytest.approx(offset, abs=0.01), name


def test_mean_all_arms_are_mirror_images(mean_all):
    _, _, arms = mean_all
    left, right = arms["left"], arms["right"]
    assert left.shoulder[0] > 0.1 and right.shoulder[0] < -0.1
    assert left.length == pytest.approx(right.length, abs=0.015)
    assert left.pose_angle == pytest.approx(right.pose_angle, abs=1.0)
    assert left.wrist_girth == pytest.approx(right.wrist_girth, abs=0.01)
    # the wrist hangs below and outside the shoulder, on the arm line
    assert left.wrist[1] < left.shoulder[1] - 0.3 and left.wrist[0] > left.shoulder[0] + 0.3
