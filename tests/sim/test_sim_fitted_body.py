"""anny fitted to body measurements: the main girths and the height within 1 cm, cached."""

from __future__ import annotations

import pytest
import yaml

from simcase import SHARED


@pytest.mark.slow
def test_anny_fitted_to_mean_all_matches_its_measurements(tmp_path, monkeypatch):
    pytest.importorskip("torch", reason="anny needs torch (pip install torch==2.13.0)")
    pytest.importorskip("anny", reason="the fitted body needs anny (pip install anny==0.6.2)")
    path = SHARED / "garmentcode" / "bodies" / "mean_all.yaml"
    if not path.exists():
        pytest.skip("GarmentCode bodies not available (needs ../shared)")
    from d2gc.sim.fitted_body import FITTED, fitted_body

    monkeypatch.setenv("D2GC_CACHE_DIR", str(tmp_path))
    measurements = yaml.safe_load(path.read_text())["body"]
    fit = fitted_body(measurements)
    assert set(fit.residuals) == set(FITTED)
    for name, residual in fit.residuals.items():
        assert abs(residual) < 1.0, (name, residual)
    assert abs(fit.mesh.vertices[:, 1].min()) < 1e-9  # feet on the floor, Y up
    again = fitted_body(measurements)
    assert again.cached and again.residuals == pytest.approx(fit.residuals, abs=1e-6)
