"""anny's arms posed to GarmentCode's arm_pose_angle, and a cached fit meeting its goals.

These reuse anny's disk cache (the first anny build takes ~70 s and writes ~1 GB) and the
fitted-body cache: without them they skip, saying how to fill them; the full fit is the slow
test of test_fitted_body_fit.py.
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest
import yaml

from simcase import SHARED

pytest.importorskip("torch", reason="anny needs torch (pip install torch==2.13.0)")
pytest.importorskip("anny", reason="the fitted body needs anny (pip install anny==0.6.2)")

from d2gc.sim import fitted_body as fb  # noqa: E402

mb = importlib.import_module("d2gc.sim.measure_body")
MAIN = ("height", "bust", "underbust", "waist", "hips", "leg_circ")


def _mean_all_yaml():
    path = SHARED / "garmentcode" / "bodies" / "mean_all.yaml"
    if not path.exists():
        pytest.skip("GarmentCode bodies not available (needs ../shared)")
    return yaml.safe_load(path.read_text())["body"]


@pytest.fixture(scope="module")
def shape():
    if not any((fb.cache_dir() / "anny").rglob("*.safetensors")):
        pytest.skip(f"anny's cache under {fb.cache_dir() / 'anny'} is empty: fit a body once to build it")
    fit = fb.cached_fit(_mean_all_yaml())
    if fit is None:
        # the claims are the fitted mean_all's: anny's neutral shape turns its measured arm line
        # 10.7 degrees for 12 of the bones (session 10), outside the 1 degree asserted below
        pytest.skip(f"no cached fit of mean_all under {fb.cache_dir()}: run the slow fit test once "
                    "(python -m pytest -m slow tests/sim/test_fitted_body_fit.py)")
    return fit.parameters["phenotypes"], fit.parameters["local_changes"]


@pytest.fixture(scope="module")
def posed(shape):
    phenotypes, local = shape
    goal = _mean_all_yaml()["arm_pose_angle"] + mb.GARMENTCODE_OFFSET["arm_pose_angle"]
    angle = fb.pose_arms(lambda a: mb.measure_limbs(fb.anny_mesh(phenotypes, local, a))[0]["arm_pose_angle"], goal)
    mesh = fb.anny_mesh(phenotypes, local, angle)
    return goal, angle, mesh, mb.measure_limbs(mesh)


def test_arms_hang_at_the_pose_angle(posed):
    goal, _, _, (values, arms) = posed
    assert values["arm_pose_angle"] == pytest.approx(goal, abs=2 * fb.POSE_TOLERANCE_DEG)
    assert arms["left"].pose_angle == pytest.approx(arms["right"].pose_angle, abs=0.5)
    # GarmentCode's frame: Y up, feet on the floor, arms to +x (left) and -x (right)
    assert arms["left"].wrist[0] > 0.3 and arms["right"].wrist[0] < -0.3


def test_posed_arms_are_straight_in_the_frontal_plane(posed, shape):
    _, angle, _, _ = posed
    joints = fb.arm_joints(*shape, angle)
    for upper, lower, wrist in fb.ARM_BONES.values():
        s, e, w = joints[upper], joints[lower], joints[wrist]
        a, b = (e - s) / np.linalg.norm(e - s), (w - e) / np.linalg.norm(w - e)
        assert a @ b == pytest.approx(1.0, abs=1e-6)  # elbow straight
        assert abs(a[2]) < 1e-6  # no forward tilt
        assert np.degrees(np.arctan2(-a[1], abs(a[0]))) == pytest.approx(angle, abs=1e-4)


def test_turning_the_arm_bones_turns_the_measured_arm_line_as_much(posed, shape):
    """What the fit relies on to pose a body whose arm_pose_angle is not the reference one."""
    goal, angle, _, _ = posed
    for turn in (-12.0, 12.0):
        values, _ = mb.measure_limbs(fb.anny_mesh(*shape, angle + turn))
        assert values["arm_pose_angle"] - goal == pytest.approx(turn, abs=1.0)


def test_posing_moves_only_the_arms_and_keeps_the_mesh_closed(posed, shape):
    _, angle, mesh, _ = posed
    other = fb.anny_mesh(*shape, angle + 10.0)
    assert mb.is_watertight(mesh) and mb.is_watertight(other)
    moved = np.linalg.norm(other.vertices - mesh.vertices, axis=1) > 1e-5
    assert moved.any()
    legs_and_trunk = (mesh.vertices[:, 1] < 1.1) & (np.abs(mesh.vertices[:, 0]) < 0.2)
    assert not moved[legs_and_trunk].any()


def test_cached_mean_all_fit_meets_the_goals():
    fit = fb.cached_fit(_mean_all_yaml())
    if fit is None:
        pytest.skip("mean_all is not fitted in the cache yet (the slow test fits it: pytest -m slow)")
    res = fit.residuals
    assert set(res) == set(fb.FITTED)
    assert all(abs(res[k]) < 1.0 for k in MAIN), res
    assert all(abs(res[k]) < 1.0 for k in ("neck_w", "wrist", "arm_length", "shoulder_w")), res
    assert abs(res["arm_pose_angle"]) < 0.5, res
    assert mb.is_watertight(fit.mesh)
    assert abs(fit.mesh.vertices[:, 1].min()) < 1e-9
