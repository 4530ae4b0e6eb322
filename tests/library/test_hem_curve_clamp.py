"""SkirtManyPanels: a hem curved up across the side seams is clamped, with a warning.

GarmentCode builds panel_curve -0.35 on its default skirt as a self-intersecting pattern (corpus
sweep case). d2gc limits the curve to the deepest one GarmentCode's own check passes, builds the
gores with it and reports garment-hem-curve-clamped (docs/deviations.md). Every curve that
GarmentCode builds cleanly is left as it is.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from d2gc.pipeline import compile_design
from d2gc.inputs.body import default_body, read_body
from d2gc.inputs.design import default_design, read_design
from d2gc.inputs.source import load_path
from shared_data import shared_path

CODE = "garment-hem-curve-clamped"
PARAM = "flare-skirt.skirt-many-panels.panel_curve"
SWEEP_CASE = shared_path("corpus", "sweep") / "sweep_flare_skirt.skirt_many_panels.panel_curve__-0.35"


def _skirt(**values):
    design = default_design().with_values({"meta.upper": None, "meta.wb": None,
                                           "meta.bottom": "SkirtManyPanels", **values})
    return compile_design(design, default_body())


def _hem_sag(result) -> float:
    """The hem's sag over its chord, from the arc's radius (the hem is edge 0 of each gore)."""
    panel = result.pattern.panel("skirt_panel_0")
    hem = panel.edges[0]
    (x0, y0), (x1, y1) = panel.vertices[hem.start], panel.vertices[hem.end]
    chord = math.hypot(x1 - x0, y1 - y0)
    radius = hem.curvature.params[0]
    return (radius - math.sqrt(radius ** 2 - chord ** 2 / 4)) / chord


def _self_intersections(result) -> list[str]:
    return [d.message for d in result.diagnostics if d.code == "pattern-self-intersection"]


def test_the_corner_is_clamped_with_a_warning_and_validates():
    result = _skirt(**{PARAM: -0.35})
    assert result.ok and not _self_intersections(result)
    warnings = [d for d in result.diagnostics if d.code == CODE]
    assert len(warnings) == 1
    w = warnings[0]
    assert w.severity.value == "warning"
    ctx = w.ctx
    assert ctx["param"] == PARAM and ctx["value"] == -0.35
    assert -0.35 < ctx["effective"] < ctx["clean"] < 0
    assert ctx["hem_angle"] > ctx["side_angle"]
    assert f"it takes effect as {ctx['effective']:.3f}" in w.message and PARAM in w.message
    assert PARAM in w.hint and f"{ctx['effective']:.3f}" in w.hint
    # the gores are built with the value the warning names
    assert _hem_sag(result) == pytest.approx(-ctx["effective"], rel=1e-9)
    # the hem leaves its corners at most 1 degree under GarmentCode's limit (0.9 of the arc's angle)
    hem_angle = 2 * math.degrees(math.atan(-2 * ctx["effective"]))
    assert 0.9 * (hem_angle + 1) <= ctx["side_angle"] + 1e-6


@pytest.mark.parametrize("curve", [-0.25, -0.15, 0.0, 0.45])
def test_curves_garmentcode_builds_are_not_clamped(curve):
    result = _skirt(**{PARAM: curve})
    assert result.ok and not [d for d in result.diagnostics if d.code == CODE]
    if curve:
        assert _hem_sag(result) == pytest.approx(abs(curve), rel=1e-9)


@pytest.mark.parametrize("n_panels", [4, 7, 11, 15])
@pytest.mark.parametrize("suns", [0.1, 1.95])
def test_the_deepest_curve_never_crosses_the_side_seams(n_panels, suns):
    result = _skirt(**{PARAM: -0.35, "flare-skirt.skirt-many-panels.n_panels": n_panels,
                       "flare-skirt.suns": suns, "flare-skirt.length": 0.2})
    assert not _self_intersections(result), _self_intersections(result)[:3]


def test_garmentcode_sweep_case_now_validates():
    if not SWEEP_CASE.is_dir():
        pytest.skip(f"GarmentCode's reference corpus is not at {SWEEP_CASE.parent}")
    design, _ = read_design(load_path(str(SWEEP_CASE / "design.yaml"))[0])
    body, _ = read_body(load_path(str(SWEEP_CASE / "body.yaml"))[0])
    result = compile_design(design, body)
    assert result.ok and not _self_intersections(result)
    assert [d.ctx["effective"] for d in result.diagnostics if d.code == CODE] == [-0.319]
