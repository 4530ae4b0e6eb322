"""The fuzz run's small profile in the normal test run, and the repair modes it uses
(``compile_checked(repair="full" | "attribute" | "off")``)."""

from __future__ import annotations

import random

import pytest

from d2gc.pattern import gcjson
from d2gc.tools.repair import attribute
from d2gc.tools.space import CRASH, HANG, INFEASIBLE, INVALID_AS_VALID, UNEXPLAINED, VALID, classify, compile_checked, \
    repair_mode
from d2gc.inputs.body import default_body
from d2gc.inputs.design import Design, default_design



@pytest.fixture(scope="module")
def fuzz():
    import fuzz  # bench/, on sys.path through tests/conftest.py
    return fuzz


def test_a_small_fuzz_profile_over_the_library_in_attribute_mode(fuzz):
    report = fuzz.fuzz(30, seed=11, workers=2, timeout=20, chunk_size=5, determinism_every=3, repair="attribute")
    outcomes = report["outcomes"]
    assert sum(outcomes.values()) == 30 and report["repair"] == "attribute"
    for bad in (CRASH, HANG, INVALID_AS_VALID, UNEXPLAINED):
        assert outcomes[bad] == 0, (bad, report["examples"])
    assert outcomes[VALID] > 0 and outcomes[INFEASIBLE] > 0  # the profile sees both kinds
    assert report["nondeterministic"] == 0
    assert "repair attribute" in fuzz.format_table(report)


def _fuzz_designs(fuzz, count: int):
    bodies = fuzz.body_pool(0, size=4)
    for index in range(count):
        values = fuzz.design_values(0, index)
        yield Design(values, frozenset(values)), bodies[random.Random(f"b{index}").randrange(len(bodies))]


def test_attribute_mode_records_the_reads_in_the_compile_itself(fuzz):
    """Same pattern bytes as a plain compile, and the same attribution as a separate recording
    compile would give (only the compile count differs: none is spent)."""
    attributed = 0
    for design, body in _fuzz_designs(fuzz, 12):
        off = compile_checked(design, body, repair="off")
        quick = compile_checked(design, body, repair="attribute")
        assert (gcjson.dumps(quick.pattern) if quick.pattern else None) == \
            (gcjson.dumps(off.pattern) if off.pattern else None)
        separate = attribute(design, body, off, search=False)
        for fast, slow in zip(quick.diagnostics, separate, strict=True):
            fast, slow = fast.to_json(), slow.to_json()
            if "repair_search" in slow["ctx"]:
                attributed += 1
                assert fast["ctx"]["repair_search"] == {"compiles": 0, "stopped": "not-searched", "candidates": 0}
                assert slow["ctx"]["repair_search"]["compiles"] == 1
                fast["ctx"].pop("repair_search"), slow["ctx"].pop("repair_search")
                assert fast["ctx"]["suggestions"] == [] and fast["ctx"]["params"]
            assert fast == slow
        assert classify(quick)[0] in (VALID, INFEASIBLE)
        if quick.pattern is not None:
            assert quick.pattern.design is design  # not the recording stand-in
    assert attributed > 0


def test_repair_modes_full_attribute_and_off():
    design = default_design().with_values({"meta.upper": "FittedShirt", "collar.fc_depth": 2.0})
    full = [d for d in compile_checked(design, default_body(), repair="full").diagnostics if d.is_error]
    quick = [d for d in compile_checked(design, default_body(), repair="attribute").diagnostics if d.is_error]
    off = [d for d in compile_checked(design, default_body(), repair=False).diagnostics if d.is_error]
    assert full[0].ctx["suggestions"] and full[0].hint.startswith("set collar.fc_depth to ")
    assert "collar.fc_depth" in quick[0].ctx["params"] and not quick[0].ctx["suggestions"]
    assert quick[0].hint.startswith("the parameters read while building ")
    assert "params" not in off[0].ctx
    assert {d.code for d in full} == {d.code for d in quick} == {d.code for d in off}
    assert repair_mode(True) == "full" and repair_mode(False) == "off" and repair_mode("attribute") == "attribute"
    with pytest.raises(ValueError):
        repair_mode("sometimes")


def test_classify_without_revalidation_agrees_on_compiled_results(fuzz):
    for design, body in _fuzz_designs(fuzz, 10):
        result = compile_checked(design, body, repair="attribute")
        assert classify(result, revalidate=False) == classify(result)


def test_the_re_check_validates_the_pattern_as_written(fuzz):
    """Fuzz design 3510 of seed 0 (a fitted shirt over a skirt) compiles with no error: at the
    written precision its skirt panels' corners meet, unrounded they cross by a hair. The
    compile's verdict is on the written pattern; the run's re-check once validated the unrounded
    one and counted the design as invalid-emitted-as-valid."""
    ctx = fuzz._Context(0, [], None, 1, "attribute")
    record = fuzz.run_one(ctx, 3510)  # determinism_every=1: this design is re-validated
    assert record["outcome"] == VALID, record
    values = fuzz.design_values(0, 3510)
    body = ctx.bodies[random.Random("body:0:3510").randrange(len(ctx.bodies))]
    result = compile_checked(Design(values, frozenset(values)), body, repair="attribute")
    assert classify(result) == classify(result, revalidate=False) == (VALID, (), (), None)


def test_the_full_mode_record_carries_a_suggestion_the_run_verifies(fuzz):
    design = default_design().with_values({"meta.upper": "FittedShirt", "collar.fc_depth": 2.0})
    ctx = fuzz._Context(0, [], None, 0, "full")
    facts = fuzz.repair_facts(compile_checked(design, default_body(), repair="full"))
    assert facts["searched"] and facts["search"]["stopped"] == "done"
    first = facts["suggestions"][0]
    assert first["param"] == "collar.fc_depth" and isinstance(first, dict)
    assert fuzz.suggestion_builds(ctx, design, default_body(), first)
    assert not fuzz.suggestion_builds(ctx, design, default_body(), {**first, "value": 2.0})
    assert fuzz.repair_facts(compile_checked(design, default_body(), repair="attribute")) == {}


def test_repair_quality_counts_verified_singles_and_pairs(fuzz):
    single = {"param": "a", "value": 1, "from": 2}
    pair = {**single, "with": [{"param": "b", "value": 0, "from": 1}]}
    records = [{"outcome": INFEASIBLE, "searched": True, "suggestions": [single], "verified": True, "search": {}},
               {"outcome": INFEASIBLE, "searched": True, "suggestions": [pair], "verified": True, "search": {}},
               {"outcome": INFEASIBLE, "searched": True, "suggestions": [],
                "search": {"stopped": "done", "pairs": "none-repairs"}},
               {"outcome": INFEASIBLE}, {"outcome": VALID}]
    quality = fuzz.repair_quality(records)
    assert (quality["infeasible"], quality["searched"], quality["verified"], quality["verified_pairs"]) == (4, 3, 2, 1)
    assert quality["verified_share_of_infeasible"] == 0.5 and quality["verified_share_of_searched"] == 0.6667
    assert quality["unrepaired_pairs"] == {"none-repairs": 1}


def test_a_worker_collects_once_a_chunk_and_freezes_what_its_first_chunk_left(fuzz):
    """The automatic collector is off in a worker (it ran after every compile); cycles are
    still collected, at the end of each chunk, and the first chunk's survivors are frozen."""
    import gc

    was_enabled, frozen_before = gc.isenabled(), gc.get_freeze_count()
    try:
        collector = fuzz.ChunkCollector()
        assert not gc.isenabled()
        for chunk in range(2):
            cycle: list = []
            cycle.append(cycle)
            del cycle
            assert collector.chunk_done() >= 1  # the chunk's cyclic garbage is found
            if chunk == 0:
                frozen = gc.get_freeze_count()
                assert frozen > frozen_before
            else:
                assert gc.get_freeze_count() == frozen  # later chunks collect only
    finally:
        gc.unfreeze()
        if was_enabled:
            gc.enable()


def test_the_whole_run_s_cpu_time_counts_the_parent_and_the_workers_processes(fuzz):
    before = fuzz.ProcessesCpu((1.0, 2.0))
    after = fuzz.ProcessesCpu((1.5, 6.5))
    figures = after.since(before).per_design(1000, 2)
    assert figures == {"parent_cpu_ms_per_design": 0.5, "run_cpu_ms_per_design": 5.0,
                       "designs_per_second_idle_cores_whole_run": 400.0}
    assert fuzz.ProcessesCpu((0.0, 0.0)).per_design(10, 2) == {}
    report = fuzz.fuzz(8, seed=3, workers=2, timeout=20, chunk_size=4, determinism_every=0)
    assert report["run_cpu_ms_per_design"] > 0 and report["parent_cpu_ms_per_design"] >= 0
    assert "CPU time per design of the whole run" in fuzz.format_table(report)


def test_the_determinism_check_tells_apart_a_changed_diagnostic_or_byte(fuzz):
    from dataclasses import replace

    from d2gc.pipeline import CompileResult

    design = default_design().with_values({"meta.upper": "FittedShirt", "collar.fc_depth": 2.0})
    first, again = (compile_checked(design, default_body(), repair="attribute") for _ in range(2))
    assert first.diagnostics is not again.diagnostics and fuzz.compiled_alike(first, again)
    error = next(d for d in again.diagnostics if d.is_error)
    ctx = dict(error.ctx)
    ctx["params"] = list(reversed(ctx["params"]))  # the same parameters in another order
    other = [replace(d, ctx=ctx) if d is error else d for d in again.diagnostics]
    assert not fuzz.compiled_alike(first, CompileResult(again.pattern, other))
    assert not fuzz.compiled_alike(first, CompileResult(again.pattern, [replace(error, hint="another hint")]))

    pants = default_design().with_values({"meta.bottom": "Pants"})
    built, rebuilt = (compile_checked(pants, default_body(), repair="attribute") for _ in range(2))
    assert built.pattern is not None and fuzz.compiled_alike(built, rebuilt)
    panel = rebuilt.pattern.panels[0]
    moved = replace(panel, translation=(panel.translation[0] + 1e-9, *panel.translation[1:]))
    shifted = CompileResult(replace(rebuilt.pattern, panels=(moved, *rebuilt.pattern.panels[1:])), rebuilt.diagnostics)
    assert not fuzz.compiled_alike(built, shifted)
    assert not fuzz.compiled_alike(built, CompileResult(None, rebuilt.diagnostics))


def _valid_pants():
    result = compile_checked(default_design().with_values({"meta.bottom": "Pants"}), default_body(), repair="attribute")
    assert classify(result) == (VALID, (), (), None)
    return result


def test_classify_catches_a_pattern_whose_json_does_not_read_back_equal(monkeypatch):
    result = _valid_pants()
    written = gcjson.dumps(result.pattern)
    first_x = written.index("0.0", written.index('"vertices"'))  # the first panel's first corner
    altered = written[:first_x] + "0.5" + written[first_x + 3:]  # moved by 5 mm in the text only
    monkeypatch.setattr(gcjson, "dumps", lambda pattern, **_: altered)
    assert classify(result, revalidate=False) == (INVALID_AS_VALID, (), (), "the JSON does not read back equal")


def test_classify_catches_a_pattern_written_as_json_the_reader_refuses(monkeypatch):
    result = _valid_pants()
    written = gcjson.dumps(result.pattern)
    monkeypatch.setattr(gcjson, "dumps", lambda pattern, **_: written.replace('"stitches"', '"stitches_"', 1))
    outcome, codes, _, reason = classify(result, revalidate=False)
    assert (outcome, reason) == (INVALID_AS_VALID, "the JSON does not read back equal") and codes


def test_classify_catches_a_pattern_reported_valid_that_fails_the_re_validation():
    from dataclasses import replace

    from d2gc.pipeline import CompileResult

    result = _valid_pants()
    panel = result.pattern.panels[0]
    bow_tie = (panel.vertices[1], panel.vertices[0], *panel.vertices[2:])  # two corners swapped
    broken = replace(result.pattern, panels=(replace(panel, vertices=bow_tie), *result.pattern.panels[1:]))
    reported_ok = CompileResult(broken, list(result.diagnostics))
    assert classify(reported_ok) == (INVALID_AS_VALID, ("pattern-self-intersection",), (), "validation fails on re-check")


def test_the_determinism_check_reads_the_text_classify_wrote_and_writes_the_second(fuzz, monkeypatch):
    from dataclasses import replace

    from d2gc.pipeline import CompileResult

    built, rebuilt = _valid_pants(), _valid_pants()  # classified: each one's text written once
    written = []
    dumps = gcjson.dumps
    monkeypatch.setattr(gcjson, "dumps", lambda pattern, **kw: written.append(pattern) or dumps(pattern, **kw))
    assert classify(built, revalidate=False)[0] == VALID and written == [built.pattern]
    assert fuzz.compiled_alike(built, rebuilt) and written == [built.pattern, rebuilt.pattern]
    panel = rebuilt.pattern.panels[0]
    moved = replace(panel, translation=(panel.translation[0] + 1e-9, *panel.translation[1:]))
    shifted = CompileResult(replace(rebuilt.pattern, panels=(moved, *rebuilt.pattern.panels[1:])), rebuilt.diagnostics)
    assert not fuzz.compiled_alike(built, shifted)
    assert fuzz.compiled_alike(shifted, shifted) and written[-2:] == [shifted.pattern] * 2  # not kept: written
