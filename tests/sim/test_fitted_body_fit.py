"""The full fit of anny to a GarmentCode body (slow: 5-10 minutes on two cores), then cached."""

from __future__ import annotations

import importlib

import pytest
import yaml

from simcase import SHARED

mb = importlib.import_module("d2gc.sim.measure_body")
MAIN = ("height", "bust", "underbust", "waist", "hips", "leg_circ")
LIMBS = ("neck_w", "wrist", "arm_length", "shoulder_w")


@pytest.mark.slow
@pytest.mark.parametrize("name", ["mean_male"])
def test_anny_fitted_to_a_garmentcode_body_meets_the_goals(name, tmp_path, monkeypatch):
    pytest.importorskip("torch", reason="anny needs torch (pip install torch==2.13.0)")
    pytest.importorskip("anny", reason="the fitted body needs anny (pip install anny==0.6.2)")
    path = SHARED / "garmentcode" / "bodies" / f"{name}.yaml"
    if not path.exists():
        pytest.skip("GarmentCode bodies not available (needs ../shared)")
    from d2gc.sim import fitted_body as fb

    monkeypatch.setenv("ANNY_CACHE_DIR", str(fb.cache_dir() / "anny"))  # keep anny's own cache
    monkeypatch.setenv("D2GC_CACHE_DIR", str(tmp_path))
    measurements = yaml.safe_load(path.read_text())["body"]
    fit = fb.fitted_body(measurements)
    res = fit.residuals
    assert not fit.cached and set(res) == set(fb.FITTED)
    assert all(abs(res[k]) < 1.0 for k in MAIN + LIMBS), res
    assert abs(res["arm_pose_angle"]) < 0.5, res
    assert mb.is_watertight(fit.mesh)
    assert abs(fit.mesh.vertices[:, 1].min()) < 1e-9
    again = fb.fitted_body(measurements)
    assert again.cached and again.residuals == pytest.approx(res, abs=1e-6)
    assert again.mesh.vertices == pytest.approx(fit.mesh.vertices, abs=2e-6)
