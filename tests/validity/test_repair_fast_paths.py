"""The shortcuts of the repair's attribute path give what the long way gives: the recorder's
reads placed per stack of the same entries are those placed read by read, the parameters the
enriched errors name (found once, for the first of them) are what scanning each one finds, and a
recorder made from a design holds that design's fields, copied."""

from __future__ import annotations

import random

import pytest

from d2gc.diagnostics import Location, make
from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design
from d2gc.inputs.mentions import named_parameters
from d2gc.pipeline import compile_pattern
from d2gc.tools import repair
from d2gc.tools.repair import Read, ReadRecorder, _innermost, _scopes
from d2gc.tools.space import compile_checked

DESIGNS = 80  # fuzz designs of seed 0: more than half fail, most with errors that name no parameter


@pytest.fixture(scope="module")
def cases():
    import fuzz  # bench/, on sys.path through tests/conftest.py

    fuzz.warm_parent(0, [], None)
    bodies = fuzz.body_pool(0)
    return [(fuzz.fuzz_design(0, i), bodies[random.Random(f"body:0:{i}").randrange(len(bodies))])
            for i in range(DESIGNS)]


def _placed_one_by_one(pending) -> list[Read]:
    seen, reads = set(), []
    for path, stack in pending:
        key = (path, _innermost(stack, {}))
        if key not in seen:
            seen.add(key)
            reads.append(Read(path, _scopes(stack, {})))
    return reads


def test_reads_placed_by_stack_are_the_reads_placed_one_by_one(cases):
    compared = 0
    for design, body in cases * 2:  # the second round on the generated code, which shares its stack entries
        recorder = ReadRecorder.of(design)
        compile_pattern(recorder, body, repair=None, validate=False)
        pending = list(recorder._pending)
        assert recorder.reads == _placed_one_by_one(pending)
        compared += len(pending)
    assert compared > 20 * len(cases)


def test_the_enriched_errors_name_what_a_scan_of_each_finds(cases):
    attributed = 0
    for design, body in cases:
        result = compile_checked(design, body, repair="attribute", name="fuzz")
        errors = [d for d in result.diagnostics if d.is_error]
        if not any("repair_search" in d.ctx for d in errors):
            continue
        attributed += 1
        # found when the step enriched them, before anyone asked
        assert all(repair.named_by.known.get(id(d), (None,))[0] is d for d in errors)
        for error in errors:
            assert repair.named_by(error) == named_parameters(error)
    assert attributed > DESIGNS // 5


def test_errors_with_some_of_the_facts_already_are_scanned_each():
    errors = [make("geometry-error", f"the panel front_{k} could not be built", Location(file="skirt.d2g", line=k),
                   **({"suggestions": []} if k == 0 else {})) for k in range(3)]
    enriched = repair._enrich_unnamed(errors, ["skirt.length", "skirt.flare"], [], "hint",
                                      {"compiles": 0, "stopped": "not-searched", "candidates": 0})
    assert [list(d.ctx) for d in enriched][:2] == [["suggestions", "params", "repair_search"],
                                                   ["params", "suggestions", "repair_search"]]
    assert not any(repair.named_by.known.get(id(d), (None,))[0] is d for d in enriched)
    assert [repair.named_by(d) for d in enriched] == [named_parameters(d) for d in enriched] \
        == [("skirt.length", "skirt.flare")] * 3


def test_a_recorder_holds_a_copy_of_the_designs_fields():
    design = default_design().with_values({"meta.upper": "FittedShirt", "shirt.length": 1.4})
    recorder = ReadRecorder.of(design)
    assert (recorder.values, recorder.given, recorder.pointers, recorder.source_format) == \
        (design.values, design.given, design.pointers, design.source_format)
    assert recorder.values is not design.values
    result = compile_checked(design, default_body(), repair="attribute", name="g")
    assert result.pattern is not None and result.pattern.design is design
