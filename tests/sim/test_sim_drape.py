"""The drape end to end on CPU at a coarse resolution: success on good patterns, the right
failure reason on patterns built to fail, outputs and pictures, determinism.

The default set drapes the corpus skirt and shirt once each (kernel compilation included,
about 1.5 minutes on 2 cores); the pants, determinism and the built-to-fail patterns are
``slow``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("warp", reason="the drape needs warp-lang (pip install warp-lang==1.19.0)")
pytest.importorskip("newton", reason="the drape needs newton (pip install newton==1.8.0)")

from d2gc.sim.bodymesh import read_body_mesh  # noqa: E402
from d2gc.sim.drape import DrapeOptions, drape, write_drape  # noqa: E402
from d2gc.sim.solver import SimOptions  # noqa: E402

from drape_variants import VARIANTS  # noqa: E402

COARSE_CM = 4.0
OPTIONS = DrapeOptions(COARSE_CM, SimOptions(max_frames=200))


@pytest.fixture(scope="module")
def body(body_obj_path):
    return read_body_mesh(body_obj_path)


@pytest.fixture(scope="module")
def skirt_drape(skirt_pattern, body):
    return drape(skirt_pattern, body, OPTIONS)


def test_skirt_drapes_successfully_and_sits_on_the_body(skirt_drape, body):
    r = skirt_drape
    assert r.success, r.report()
    x = r.run.positions
    assert np.isfinite(x).all()
    # the waistband sits at the waist: its top within a few cm of where it was placed
    assert r.checks.measures["top_drop_m"] < 0.08
    # the garment wraps the body: cloth on every side of the body's axis
    centre = body.vertices[:, [0, 2]].mean(0)
    assert (x[:, 2] > centre[1]).any() and (x[:, 2] < centre[1]).any()
    assert r.checks.measures["seam_gap_max_m"] < 0.02
    # the waistband is the tightest part: it carries the most pressure
    panels = {p.name: p for p in r.maps.panels}
    assert panels["wb_front"].pressure_mean > panels["skirt_front"].pressure_mean


def test_outputs_are_written(skirt_drape, body, tmp_path):
    write_drape(skirt_drape, body, tmp_path)
    for name in ("drape.obj", "drape.glb", "report.json", "front.png", "back.png", "front_strain.png",
                 "back_strain.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["success"] is True and report["failure_reason"] is None
    assert set(report["panels"]) == {"skirt_front", "skirt_back", "wb_front", "wb_back"}
    assert report["vertex_count"] == skirt_drape.garment.vertex_count
    # the settings it ran with, those chosen by the resolution filled in (4 cm: 6 substeps)
    settings = report["settings"]
    assert settings["substeps"] == 6 and settings["self_contact_detection"] == "pre_post"
    assert settings["strain_limit"] == 0.0 and settings["solver"] == "vbd"


@pytest.mark.slow
def test_same_input_drapes_the_same_way(skirt_pattern, body, skirt_drape):
    again = drape(skirt_pattern, body, OPTIONS)
    assert np.array_equal(again.run.positions, skirt_drape.run.positions)


@pytest.fixture(scope="module")
def shirt_drape(shirt_pattern, body):
    return drape(shirt_pattern, body, OPTIONS)


def test_shirt_at_4_cm_closes_around_the_body_and_fails_for_what_its_pictures_show(shirt_drape):
    # a shirt's side, sleeve and shoulder seams start up to 55 cm apart, across the arms and
    # shoulders: they must close around the body, not through it (docs/drape.md, sewing)
    r = shirt_drape
    m = r.checks.measures
    assert m["seam_crossing_fraction"] == 0.0 and m["inside_fraction"] == 0.0
    assert m["seam_open_fraction"] == 0.0
    # it hangs from the shoulders: its top stays where it was placed (within 5 cm)
    assert abs(m["top_drop_m"]) < 0.05
    # the sleeves are on the arms: their cloth lies outside the torso's width
    sleeves = [i for i, p in enumerate(r.garment.panels) if "sleeve" in p.name]
    x = r.run.positions
    for i in sleeves:
        o, n = r.garment.offsets[i], len(r.garment.panels[i].uv)
        assert np.abs(x[o:o + n, 0]).mean() > 0.2
    # but at 4 cm its pictures show the left arm through the sleeve (a grey spot) and the centre
    # front and back seams open by up to 1.7 cm, where less than 1 % of its edges cross the
    # body and no seam pair is 2 cm apart: the local checks find both (docs/drape.md)
    assert m["body_crossing_fraction"] < 0.01 and m["body_poke_max_m"] > 0.015
    assert m["seam_slit_max_m"] > 0.04
    assert r.checks.reasons == ("penetration", "seam-open")


@pytest.mark.slow
def test_pants_drape_and_settle(body):
    from simcase import PANTS_CASE, load_case

    r = drape(load_case(PANTS_CASE), body, OPTIONS)
    assert r.success, r.report()
    assert r.run.settled and r.run.frames < OPTIONS.sim.max_frames


EXPECTED = {  # variant -> (failure reason, code of the first diagnostic)
    "stitch-across-body": ("penetration", "drape-penetration"),
    "panel-inside-body": ("penetration", "drape-penetration"),
    # the side seam sewn start-to-start is a half twist, which can close only by the cloth passing
    # through itself: self-contact keeps it from doing so, and the seam stays open (seam-open);
    # the cloth bunched at that side is pulled against the leg, a poke of 1.6 cm at the back hem
    # (docs/drape.md), which comes first
    "twisted-stitch": ("penetration", "drape-penetration"),
    # the skirt front's waist is 3 times the waistband's: the pattern checks refuse it (3:1 and
    # more) before anything is simulated, as the compiler refuses to emit it
    "seam-3x-length": ("pattern", "pattern-stitch-length-mismatch"),
}


ALSO_FOUND = {"twisted-stitch": ("seam-open",)}  # variant -> reasons it must list besides the first


@pytest.mark.parametrize("variant", ["seam-3x-length"])
def test_patterns_with_pattern_errors_are_refused_before_simulating(variant, skirt_pattern, body):
    r = drape(VARIANTS[variant](skirt_pattern), body, OPTIONS)
    assert (r.success, r.reason, r.run) == (False, *EXPECTED[variant][:1], None)
    assert [d.code for d in r.diagnostics] == [EXPECTED[variant][1]]
    assert r.report()["failure_reason"] == "pattern"


@pytest.mark.slow
@pytest.mark.parametrize("variant", sorted(set(VARIANTS) - {"seam-3x-length"}))
def test_patterns_built_to_fail_fail_for_the_right_reason(variant, skirt_pattern, body):
    r = drape(VARIANTS[variant](skirt_pattern), body, OPTIONS)
    assert not r.success
    assert r.reason == EXPECTED[variant][0], r.report()
    assert r.diagnostics and r.diagnostics[0].code == EXPECTED[variant][1]
    assert set(ALSO_FOUND.get(variant, ())) <= set(r.checks.reasons), r.report()


def test_garments_draped_in_one_batch_each_drape_exactly_as_alone(skirt_pattern, shirt_pattern, body,
                                                                  skirt_drape, shirt_drape):
    # the GPU benchmark's --batch: each garment in a model of its own, on the body where both
    # stand, meshed beforehand as the benchmark's worker processes do; the skirt comes second (in
    # session 8's one model for the batch it stood 4 m along x, where float32 is 5 times coarser)
    from d2gc.sim.drape import drape_batch, mesh_for_drape

    pair = (shirt_pattern, skirt_pattern)
    meshed = [mesh_for_drape(pattern, COARSE_CM) for pattern in pair]
    shirt, skirt = drape_batch(pair, body, OPTIONS, meshed=meshed)
    assert skirt.timings["meshing_s"] == meshed[1].seconds
    for batched, alone in ((shirt, shirt_drape), (skirt, skirt_drape)):
        assert (batched.success, batched.reason) == (alone.success, alone.reason), batched.report()
        assert batched.timings["batch_size"] == 2.0
        # its own frames (the one that settles first stops there), to the very positions of its solo drape
        assert batched.run.frames == alone.run.frames
        assert np.array_equal(batched.run.positions, alone.run.positions)
        assert batched.checks.measures == alone.checks.measures
    assert shirt.run.frames != skirt.run.frames


def test_a_pattern_with_errors_comes_back_as_their_diagnostics_without_meshing(body):
    from d2gc.pattern.ir import Edge, Panel, Pattern
    from d2gc.sim.drape import drape_batch

    bow = Panel("bow", ((0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)),
                (Edge(0, 1), Edge(1, 2), Edge(2, 3), Edge(3, 0)))
    (result,) = drape_batch([Pattern("bow", (bow,), ())], body, OPTIONS)
    assert not result.success and result.reason == "pattern" and result.garment is None
    # the bow tie's outline crosses itself, and its two lobes enclose no net area
    assert [d.code for d in result.diagnostics] == ["pattern-self-intersection", "pattern-panel-area-zero"]
    assert all(d.is_error for d in result.diagnostics)
    assert result.report()["failure_reason"] == "pattern"


def test_a_pattern_the_mesher_gives_up_on_comes_back_as_a_diagnostic_without_simulating(
        skirt_pattern, body, monkeypatch):
    # a pattern the checks pass but the mesher cannot mesh (its refinement gives up): stood in
    # for by a mesher that raises, since no such pattern is known
    import importlib

    from d2gc.sim.mesh import MeshingError

    drape_module = importlib.import_module("d2gc.sim.drape")  # the module; d2gc.sim.drape is also the function

    def gives_up(pattern, resolution_cm):
        raise MeshingError("skirt_front", "the outline's segments could not be recovered by refinement")

    monkeypatch.setattr(drape_module, "mesh_pattern", gives_up)
    (result,) = drape_module.drape_batch([skirt_pattern], body, OPTIONS)
    assert not result.success and result.reason == "meshing" and result.run is None
    assert [d.code for d in result.diagnostics] == ["drape-meshing-failed"]
    assert result.diagnostics[0].ctx["panel"] == "skirt_front"


def test_preparing_a_garment_keeps_other_threads_from_launching(skirt_pattern, body, monkeypatch):
    # a garment prepared while another thread steps must not launch into that one's CUDA graph
    # capture (Warp's stream is the device's): everything it launches, the body queries included,
    # runs under DEVICE_WORK; prepare_garment takes the lock again inside (re-entrant)
    import threading

    import d2gc.sim.queries as queries
    from d2gc.sim.drape import drape_batch
    from d2gc.sim.solver import DEVICE_WORK

    seen = {}

    class Probe:
        def __init__(self, *args):
            other = threading.Thread(target=lambda: seen.setdefault("other_got_it", DEVICE_WORK.acquire(blocking=False)))
            other.start()
            other.join()
            raise ImportError("stopped by the test")

    monkeypatch.setattr(queries, "BodyQueries", Probe)
    (result,) = drape_batch([skirt_pattern], body, OPTIONS)
    assert seen == {"other_got_it": False}
    assert result.reason == "simulator-missing" and result.run is None
    assert [d.code for d in result.diagnostics] == ["drape-simulator-missing"]
    assert DEVICE_WORK.acquire(blocking=False)  # released again
    DEVICE_WORK.release()


def test_a_garment_that_explodes_in_a_batch_ends_and_the_others_go_on(skirt_pattern, body):
    # the second skirt starts 20 m up: "explosion" (farther than 10 m) at the first frame; no more
    # of its frames run and the first skirt drapes on as if alone
    from dataclasses import replace as _replace

    from d2gc.sim.mesh import mesh_pattern
    from d2gc.sim.solver import simulate_batch

    flung = _replace(skirt_pattern, panels=tuple(
        _replace(p, translation=(p.translation[0], p.translation[1] + 2000.0, p.translation[2]))
        for p in skirt_pattern.panels))
    garments = [mesh_pattern(skirt_pattern, COARSE_CM), mesh_pattern(flung, COARSE_CM)]
    none = np.zeros(0, dtype=int)
    kept, gone = simulate_batch(garments, body, [none, none], SimOptions(max_frames=6))
    assert gone.exploded and gone.frames == 1 and np.isfinite(gone.positions).all()
    assert not kept.exploded and kept.frames == 6
    assert np.isfinite(kept.positions).all() and np.abs(kept.positions).max() < 3.0
    (alone,) = simulate_batch(garments[:1], body, [none], SimOptions(max_frames=6))
    # each garment of a batch is a model of its own, so the one that goes on moves exactly as alone
    assert np.array_equal(kept.positions, alone.positions)


def test_sewing_frames_can_take_their_own_substep_count(skirt_pattern, body):
    from d2gc.sim.mesh import mesh_pattern
    from d2gc.sim.solver import simulate

    garment = mesh_pattern(skirt_pattern, COARSE_CM)
    none = np.zeros(0, dtype=int)
    base = simulate(garment, body, none, SimOptions(max_frames=3))
    fewer = simulate(garment, body, none, SimOptions(max_frames=3, sew_substeps=2))
    assert np.isfinite(fewer.positions).all()
    assert not np.array_equal(base.positions, fewer.positions)  # the sewing frames ran 2 substeps, not 6
    assert np.abs(base.positions - fewer.positions).max() < 0.05


def test_deterministic_contact_sums_are_an_option_off_by_default_and_change_no_physics(skirt_pattern, body):
    # newton's run-to-run mode gathers the contact forces per particle instead of adding them with
    # atomics; it is off by default (on CUDA it defeats the frames' graph capture); on CPU either
    # way drapes the same cloth, up to float rounding
    from d2gc.sim.mesh import mesh_pattern
    from d2gc.sim.solver import simulate

    assert not SimOptions().deterministic
    garment = mesh_pattern(skirt_pattern, COARSE_CM)
    none = np.zeros(0, dtype=int)
    gathered = simulate(garment, body, none, SimOptions(max_frames=3, deterministic=True))
    atomic = simulate(garment, body, none, SimOptions(max_frames=3))
    assert np.isfinite(atomic.positions).all()
    assert np.abs(gathered.positions - atomic.positions).max() < 1e-3


def test_draping_side_by_side_refills_a_slot_as_a_garment_ends(skirt_pattern, shirt_pattern, body):
    # one slot for three jobs: the bow tie's pattern errors come back without taking it, the skirt
    # and then the shirt drape in it, each as it does alone (a few frames only)
    from d2gc.pattern.ir import Edge, Panel, Pattern
    from d2gc.sim.drape import DrapeJob, drape_side_by_side

    few = DrapeOptions(COARSE_CM, SimOptions(max_frames=4))
    bow = Pattern("bow", (Panel("bow", ((0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)),
                                (Edge(0, 1), Edge(1, 2), Edge(2, 3), Edge(3, 0))),), ())
    jobs = [DrapeJob(skirt_pattern, body), DrapeJob(bow, body), DrapeJob(shirt_pattern, body)]
    got = list(drape_side_by_side(jobs, few, slots=1))
    assert sorted(k for k, _ in got) == [0, 1, 2]
    results = dict(got)
    assert results[1].reason == "pattern" and results[1].run is None
    assert [k for k, _ in got].index(0) < [k for k, _ in got].index(2)  # one slot: the skirt first
    for k, pattern in ((0, skirt_pattern), (2, shirt_pattern)):
        alone = drape(pattern, body, few)
        assert results[k].run.frames == alone.run.frames == 4
        assert np.array_equal(results[k].run.positions, alone.run.positions)
        assert results[k].timings["steps_s"] > 0.0 and "batch_size" not in results[k].timings
