"""The physics-based edit: tight panels, the parameters that loosen them, the loop, and `d2gc fit`
on a real coarse CPU drape of a deliberately tight pencil skirt."""

import json

import pytest
import yaml

from d2gc.agents.fit import FitOptions, Measured, Tightness, fit, loosened, tight_panels
from d2gc.inputs.design import Design
from d2gc.inputs.params import defaults

TIGHT_SKIRT = {"meta.bottom": "PencilSkirt", "meta.wb": "FittedWB", "pencil-skirt.length": 0.6,
               "pencil-skirt.flare": 0.6, "pencil-skirt.rise": 0.8}


def design_of(values) -> Design:
    return Design({**defaults(), **values}, frozenset(values))


def panel(p99: float, strain95: float = 0.05) -> dict:
    return {"pressure_max": 3 * p99, "pressure_p99": p99, "strain_max": 2 * strain95, "strain_p95": strain95}


def test_tight_panels_are_those_past_either_threshold_tightest_first():
    panels = {"a": panel(30000), "b": panel(1000, 0.3), "c": panel(20000), "d": panel(40000)}
    assert tight_panels(panels, Tightness(25000, 0.2)) == ("d", "a", "b")


def test_loosening_moves_only_the_width_parameters_the_garment_reads():
    design = design_of(TIGHT_SKIRT)
    moves = loosened(design, ["skirt_front", "skirt_back", "wb_front"])
    # the pencil skirt reads pencil-skirt.flare, not skirt.flare (Skirt2's) or flare-skirt.suns
    assert moves == {"pencil-skirt.flare": 0.78, "waistband.waist": 1.2}


def test_loosening_stops_at_the_top_of_the_range_and_steps_integers_by_whole_units():
    assert loosened(design_of({**TIGHT_SKIRT, "pencil-skirt.flare": 1.45}), ["skirt_back"]) == {"pencil-skirt.flare": 1.5}
    assert loosened(design_of({**TIGHT_SKIRT, "pencil-skirt.flare": 1.5}), ["skirt_back"]) == {}
    skirt2 = design_of({"meta.bottom": "Skirt2", "skirt.flare": 0})
    assert loosened(skirt2, ["skirt_front"]) == {"skirt.flare": 4}  # 0..20 cm, a fifth of it


def test_the_left_half_of_an_asymmetric_top_loosens_its_own_parameters():
    top = design_of({"meta.upper": "Shirt", "left.enable_asym": True})
    assert set(loosened(top, ["left_ftorso"])) == {"left.shirt.width", "left.shirt.flare"}
    assert set(loosened(top, ["right_ftorso"])) == {"shirt.width", "shirt.flare"}


class FakeDrape:
    """A measure whose skirt pressure falls as pencil-skirt.flare rises (up to ``floor_at``)."""

    def __init__(self, floor_at: float = 1.5):
        self.floor_at = floor_at
        self.calls: list[float] = []

    def __call__(self, design: Design) -> Measured:
        flare = design["pencil-skirt.flare"]
        self.calls.append(flare)
        p99 = 40000 * (1.6 - min(flare, self.floor_at))
        return Measured(design, {"skirt_front": panel(p99), "wb_front": panel(8000)}, True)


def test_fit_loosens_round_by_round_until_nothing_is_tight():
    drape = FakeDrape()
    result = fit(design_of(TIGHT_SKIRT), drape, FitOptions(rounds=5))
    assert drape.calls == [0.6, 0.78, 0.96, 1.14]  # 40, 32.8, 25.6 kPa, then 18.4 kPa: not tight
    assert result.changes() == {"pencil-skirt.flare": (0.6, 1.14)}
    assert result.after.score < result.before.score and all(r.kept for r in result.rounds)
    assert [d.code for d in result.diagnostics] == []


def test_a_fitted_bodice_has_no_width_parameter():
    # GarmentCode's FittedShirt is drafted to the body: shirt.width and shirt.flare are the Shirt's
    assert loosened(design_of({"meta.upper": "FittedShirt"}), ["right_ftorso"]) == {}


def test_a_round_that_does_not_help_is_not_kept():
    drape = FakeDrape(floor_at=0.6)  # loosening changes nothing
    result = fit(design_of(TIGHT_SKIRT), drape, FitOptions(rounds=3))
    assert result.changes() == {} and len(result.rounds) == 1 and not result.rounds[0].kept
    assert [d.code for d in result.diagnostics] == ["fit-not-improved"]


def test_a_design_that_is_not_tight_is_left_alone():
    drape = FakeDrape()
    result = fit(design_of({**TIGHT_SKIRT, "pencil-skirt.flare": 1.2}), drape)
    assert drape.calls == [1.2] and result.changes() == {}
    assert [d.code for d in result.diagnostics] == ["fit-nothing-tight"]


def test_a_tight_panel_with_nothing_left_to_raise_is_reported():
    result = fit(design_of({**TIGHT_SKIRT, "pencil-skirt.flare": 1.5}), lambda d: Measured(d, {"skirt_front": panel(9e4)}))
    assert [d.code for d in result.diagnostics] == ["fit-nothing-to-loosen"]


def test_fit_refuses_a_design_that_does_not_parse(cli, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("design:\n  pencil-skirt:\n    flare: 7\n")
    result = cli("fit", str(bad))
    assert result.code == 1 and "out-of-range" in result.err


def test_fit_usage_errors_exit_2(cli, tmp_path):
    source = tmp_path / "skirt.yaml"
    source.write_text("design:\n  meta:\n    bottom: PencilSkirt\n")
    assert cli("fit", str(source), "--rounds", "0").code == 2
    assert cli("fit", str(source), "--resolution", "0").code == 2
    assert cli("fit", str(tmp_path / "absent.yaml")).code == 2
    refused = cli("fit", str(source), "-o", str(source))
    assert refused.code == 2 and "refusing to overwrite" in refused.err
    assert source.read_text() == "design:\n  meta:\n    bottom: PencilSkirt\n"


def test_the_area_quantile_ignores_a_spike_on_a_small_area():
    np = pytest.importorskip("numpy")
    from d2gc.sim.maps import area_quantile

    pressure = np.array([1000.0, 1200.0, 900.0, 160000.0])
    area = np.array([0.3, 0.3, 0.395, 0.005])  # the spike on half a percent of the panel
    assert area_quantile(pressure, area, 0.99) == 1200.0
    assert area_quantile(pressure, area, 0.999) == 160000.0
    assert area_quantile(pressure, area, 0.0) == 900.0


@pytest.mark.slow
def test_d2gc_fit_lowers_the_contact_pressure_of_a_tight_pencil_skirt(cli, tmp_path):
    """Two coarse CPU drapes (about 30 s): the measured acceptance of `d2gc fit`."""
    pytest.importorskip("warp")
    pytest.importorskip("newton")
    source = tmp_path / "tight.yaml"
    source.write_text(yaml.safe_dump({"design": {"meta": {"bottom": "PencilSkirt", "wb": "FittedWB"},
                                                 "pencil-skirt": {"length": 0.6, "flare": 0.6, "rise": 0.8}}}))
    out, report = tmp_path / "fitted.yaml", tmp_path / "report.json"
    result = cli("fit", str(source), "--resolution", "4", "-o", str(out), "--report", str(report))
    assert result.code == 0, result.err
    numbers = json.loads(report.read_text())
    assert numbers["after"]["max_pressure_pa"] < numbers["before"]["max_pressure_pa"]
    assert numbers["after"]["score_pa"] < numbers["before"]["score_pa"]
    assert numbers["changes"]["pencil-skirt.flare"]["from"] == 0.6
    assert yaml.safe_load(out.read_text())["design"]["pencil-skirt"]["flare"] > 0.6
    assert "largest contact pressure" in result.out and f"wrote {out}" in result.out
