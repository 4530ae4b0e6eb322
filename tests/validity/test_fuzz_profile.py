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
