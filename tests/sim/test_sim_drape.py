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


@pytest.mark.slow
def test_same_input_drapes_the_same_way(skirt_pattern, body, skirt_drape):
    again = drape(skirt_pattern, body, OPTIONS)
    assert np.array_equal(again.run.positions, skirt_drape.run.positions)


def test_shirt_drapes_successfully_with_its_seams_shut(shirt_pattern, body):
    # a shirt's side, sleeve and shoulder seams start up to 55 cm apart, across the arms and
    # shoulders: they must close around the body, not through it (docs/drape.md, sewing)
    r = drape(shirt_pattern, body, OPTIONS)
    assert r.success, r.report()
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
    # through itself: self-contact keeps it from doing so, and the seam stays open
    "twisted-stitch": ("seam-open", "drape-seam-open"),
    # the skirt front's waist is 3 times the waistband's: the pattern checks refuse it (3:1 and
    # more) before anything is simulated, as the compiler refuses to emit it
    "seam-3x-length": ("pattern", "pattern-stitch-length-mismatch"),
}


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


def test_garments_draped_in_one_batch_each_drape_in_their_own_frame(skirt_pattern, shirt_pattern, body,
                                                                    skirt_drape):
    # one model, two garments on two copies of the body 4 m apart (the GPU benchmark's --batch),
    # meshed beforehand as the benchmark's worker processes do
    from d2gc.sim.drape import drape_batch, mesh_for_drape

    meshed = [mesh_for_drape(pattern, COARSE_CM) for pattern in (skirt_pattern, shirt_pattern)]
    skirt, shirt = drape_batch([skirt_pattern, shirt_pattern], body, OPTIONS, meshed=meshed)
    assert skirt.timings["meshing_s"] == meshed[0].seconds
    assert skirt.success, skirt.report()
    assert shirt.success, shirt.report()
    for r in (skirt, shirt):
        # positions come back in the garment's own frame, on the body, not on its shifted copy
        centre_x = body.vertices[:, 0].mean()
        assert abs(np.median(r.run.positions[:, 0]) - centre_x) < 0.1
        assert r.timings["batch_size"] == 2.0
    # each garment of a batch is coloured as when alone, so the first one (not shifted) drapes to
    # the very positions of its solo drape
    assert skirt.run.frames == skirt_drape.run.frames
    assert np.array_equal(skirt.run.positions, skirt_drape.run.positions)
    assert skirt.garment.vertex_count == skirt_drape.garment.vertex_count


def test_a_pattern_with_errors_comes_back_as_their_diagnostics_without_meshing(body):
    from d2gc.compiler.ir import Edge, Panel, Pattern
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


def test_preparing_a_batch_keeps_other_threads_from_launching(skirt_pattern, body, monkeypatch):
    # a batch prepared in a thread while another steps must not launch into that one's CUDA
    # graph capture (Warp's stream is the device's): everything it launches, the body queries
    # included, runs under DEVICE_WORK; prepare_batch takes the lock again inside (re-entrant)
    import threading

    import d2gc.sim.queries as queries
    from d2gc.sim.drape import prepare_drapes
    from d2gc.sim.solver import DEVICE_WORK

    seen = {}

    class Probe:
        def __init__(self, *args):
            other = threading.Thread(target=lambda: seen.setdefault("other_got_it", DEVICE_WORK.acquire(blocking=False)))
            other.start()
            other.join()
            raise ImportError("stopped by the test")

    monkeypatch.setattr(queries, "BodyQueries", Probe)
    prepared = prepare_drapes([skirt_pattern], body, OPTIONS)
    assert seen == {"other_got_it": False}
    assert prepared.results[0].reason == "simulator-missing"
    assert DEVICE_WORK.acquire(blocking=False)  # released again
    DEVICE_WORK.release()


def test_a_garment_that_explodes_in_a_batch_is_switched_off_and_the_others_go_on(skirt_pattern, body):
    # the second skirt starts 20 m up: "explosion" (farther than 10 m) at the first frame; its
    # particles are switched off and the first skirt drapes on as if alone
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
    # each garment of a batch is coloured as when alone and is a world of its own, so the one
    # that goes on moves exactly as it does alone (before per-garment colouring: up to 2.4 cm off)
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


@pytest.mark.slow
def test_switching_off_settled_garments_of_a_batch_changes_no_result(skirt_pattern, shirt_pattern, body):
    # the shirt settles ~50 frames before the skirt; from then on only the skirt's particles take
    # part, and every garment's positions, frames and measures stay bit for bit the same
    from dataclasses import replace

    from d2gc.sim.drape import drape_batch

    pair = [skirt_pattern, shirt_pattern]
    kept_on = replace(OPTIONS, sim=replace(OPTIONS.sim, switch_off_settled=False))
    switched = drape_batch(pair, body, OPTIONS)
    running = drape_batch(pair, body, kept_on)
    assert switched[0].run.frames != switched[1].run.frames
    for a, b in zip(switched, running):
        assert a.run.frames == b.run.frames
        assert np.array_equal(a.run.positions, b.run.positions)
        assert a.checks.measures == b.checks.measures


def test_a_compacted_batch_goes_on_with_the_garments_still_moving(skirt_pattern, shirt_pattern, body):
    # no frame runs: the batch is built, the shirt (garment 1) marked as ended, and the skirt moved
    # into a model of its own, with its positions, velocities and position history
    from d2gc.sim import solver as S
    from d2gc.sim.mesh import mesh_pattern

    garments = [mesh_pattern(p, COARSE_CM) for p in (skirt_pattern, shirt_pattern)]
    none = np.zeros(0, dtype=int)
    batch = S.prepare_batch(garments, body, [none, none], SimOptions())
    live = S._Live(batch, [0, 1])
    skirt = garments[0].vertex_count
    x = batch.stepper.positions()
    v = np.random.default_rng(0).normal(size=x.shape).astype(np.float32)
    batch.stepper.set_state(x, v)
    ended = {1: "settled"}
    assert live.worth_compacting(ended, 0.5)  # the skirt has 41 % of the vertices
    assert not live.worth_compacting(ended, 0.3)
    assert not live.worth_compacting({}, 0.5)  # nothing ended: nothing to gain
    history = live.compact(ended, [x, x + 1.0])
    assert live.ids == [0] and live.batch.count == 1 and live.batch.model.particle_count == skirt
    assert np.array_equal(live.batch.stepper.positions(), x[:skirt])
    assert np.array_equal(live.batch.stepper.s1.particle_qd.numpy(), v[:skirt])
    assert [h.shape for h in history] == [(skirt, 3)] * 2 and np.array_equal(history[1], x[:skirt] + 1.0)
    assert not live.worth_compacting(ended, 0.5)  # one garment left: nothing to compact
    # the shirt going on alone keeps its place, 4 m along x: the very same coordinates
    other = S._Live(batch, [0, 1])
    other.compact({0: "settled"}, [x])
    assert other.ids == [1] and other.batch.shifts == [S.BATCH_SPACING_M]
    assert np.array_equal(other.batch.stepper.positions(), x[skirt:])


@pytest.mark.slow
def test_compacting_a_batch_changes_no_result(skirt_pattern, shirt_pattern, body):
    # the skirt (41 % of the vertices) goes on alone once the shirt has settled, in a model of its
    # own where it keeps its place 4 m along x
    from dataclasses import replace

    from d2gc.sim.drape import drape_batch

    pair = [shirt_pattern, skirt_pattern]
    never = replace(OPTIONS, sim=replace(OPTIONS.sim, compact_below=0.0))
    for a, b in zip(drape_batch(pair, body, OPTIONS), drape_batch(pair, body, never)):
        assert a.run.frames == b.run.frames and a.success == b.success
        # not always to the bit: the skirt's vertices are numbered from 0 in its own model, and the
        # self-contact detection's tree, built over other triangles, lists its contacts in another
        # order (float32 sums); measured: 4 micrometres
        assert np.abs(a.run.positions - b.run.positions).max() < 1e-4
