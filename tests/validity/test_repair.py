"""Errors that name no design parameter get the parameters involved and a nearby value that builds
(d2gc.tools.repair.attribute, wired into compile_checked and `d2gc compile`)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from d2gc.pipeline import CompileResult
from d2gc.tools.repair import Read, Scope, attribute, grid_step, relevance_tiers
from d2gc.diagnostics import Location, make
from d2gc.tools.space import INFEASIBLE, UNEXPLAINED, classify, compile_checked
from d2gc.inputs.body import Body, default_body
from d2gc.inputs.design import default_design
from d2gc.inputs.params import BY_PATH
from d2gc.inputs.strategies import GARMENTCODE_BODIES

REGRESSIONS = Path(__file__).resolve().parent / "regressions"
DEEP_NECKLINE = {"meta.upper": "FittedShirt", "collar.fc_depth": 2.0}
DEEP_ARMHOLE = {"meta.upper": "FittedShirt", "sleeve.connecting_width": 2.0}


def _errors(result):
    return [d for d in result.diagnostics if d.is_error]


def _builds(design, body) -> bool:
    result = compile_checked(design, body, repair=False)
    return result.pattern is not None and not _errors(result)


def _suggestion_for(errors, param):
    found = [s for s in errors[0].ctx["suggestions"] if s["param"] == param]
    assert found, f"no suggestion for {param}: {errors[0].ctx['suggestions']}"
    return found[0]


@pytest.fixture(scope="module")
def mean_female() -> Body:
    return Body(dict(GARMENTCODE_BODIES["mean_female"]), name="mean_female")


@pytest.fixture(scope="module")
def deep_neckline():
    design = default_design().with_values(DEEP_NECKLINE)
    return design, compile_checked(design, default_body())


def test_deep_neckline_names_fc_depth_and_the_nearest_value_that_builds(deep_neckline):
    design, result = deep_neckline
    errors = _errors(result)
    assert errors and {d.code for d in errors} == {"pattern-self-intersection"}
    for error in errors:
        assert "collar.fc_depth" in error.ctx["params"]
        assert error.hint.startswith("set collar.fc_depth to ")
        assert "(was 2" in error.hint and "the nearest value that builds" in error.hint
    suggestion = _suggestion_for(errors, "collar.fc_depth")
    assert suggestion["from"] == 2.0
    value = suggestion["value"]
    assert BY_PATH["collar.fc_depth"].default < value < 2.0
    assert _builds(design.with_values({"collar.fc_depth": value}), default_body())
    step, digits = grid_step(BY_PATH["collar.fc_depth"])
    # the nearest on the grid: one step further towards the given value does not build
    assert not _builds(design.with_values({"collar.fc_depth": round(value + step, digits)}), default_body())
    assert classify(result)[0] == INFEASIBLE


def test_fitted_shirt_with_a_deep_armhole_on_mean_female_names_the_armhole_depth(mean_female):
    design = default_design().with_values(DEEP_ARMHOLE)
    result = compile_checked(design, mean_female)
    errors = _errors(result)
    assert [d.code for d in errors] == ["geometry-error"]
    assert errors[0].ctx["reason"] == "corner-cut-does-not-fit"  # the kernel's own ctx is kept
    assert list(errors[0].ctx["params"]) == ["sleeve.connecting_width"]
    value = _suggestion_for(errors, "sleeve.connecting_width")["value"]
    assert BY_PATH["sleeve.connecting_width"].default < value < 2.0
    assert _builds(design.with_values({"sleeve.connecting_width": value}), mean_female)
    assert errors[0].ctx["repair_search"]["stopped"] == "done"


def test_the_regression_designs_that_failed_unexplained_now_name_their_parameters():
    from d2gc.inputs.documents import check_path

    checked = check_path(str(REGRESSIONS / "skirt2-at-its-extremes.yaml"))
    body = checked.body or default_body()
    before = compile_checked(checked.design, body, repair=False)
    after = compile_checked(checked.design, body)
    assert classify(before)[0] == UNEXPLAINED
    outcome, _, named, _ = classify(after)
    assert outcome == INFEASIBLE and "skirt.length" in named
    for suggestion in _errors(after)[0].ctx["suggestions"]:
        assert _builds(checked.design.with_values({suggestion["param"]: suggestion["value"]}), body)


def test_attribution_is_deterministic(deep_neckline):
    design, result = deep_neckline
    unattributed = compile_checked(design, default_body(), repair=False)
    first = attribute(design, default_body(), unattributed)
    second = attribute(design, default_body(), unattributed)
    assert [d.to_json() for d in first] == [d.to_json() for d in second]
    assert [d.to_json() for d in first] == [d.to_json() for d in result.diagnostics]


def test_the_search_keeps_to_its_compile_limit_and_its_time_budget(deep_neckline):
    design, _ = deep_neckline
    unattributed = compile_checked(design, default_body(), repair=False)
    calls = []

    def counted(variant):
        calls.append(variant)
        return compile_checked(variant, default_body(), repair=False)

    limited = attribute(design, default_body(), unattributed, max_compiles=3, compile=counted)
    assert len(calls) == 3 and limited[0].ctx["repair_search"]["stopped"] == "compile-limit"
    timed = attribute(design, default_body(), unattributed, budget_s=0.0)
    assert timed[0].ctx["repair_search"]["stopped"] == "time-limit"
    assert timed[0].ctx["repair_search"]["compiles"] == 1  # only the compile that records the reads


def _failing_program(paths, code="geometry-error"):
    """A stand-in compiler: reads ``paths`` and fails whatever their values."""
    def compile(design):
        for path in paths:
            design[path]
        return CompileResult(None, [make(code, "does not fit", Location(file="x.d2g", line=3, column=1))])
    return compile


def test_nothing_repairs_lists_the_parameters_read_and_says_so():
    design = default_design().with_values({"collar.fc_depth": 1.5, "skirt.length": 0.5})
    compile = _failing_program(["collar.fc_depth", "skirt.length"])
    enriched = attribute(design, default_body(), compile(design), compile=compile)
    assert list(enriched[0].ctx["params"]) == ["collar.fc_depth", "skirt.length"]
    assert list(enriched[0].ctx["suggestions"]) == []
    assert enriched[0].hint.startswith("no single-parameter change towards the defaults made the design build")


def test_errors_that_name_a_parameter_and_broken_compilers_leave_the_diagnostics_alone():
    design = default_design().with_values({"collar.fc_depth": 1.5})
    named = CompileResult(None, [make("geometry-error", "collar.fc_depth is too deep", Location())])
    assert attribute(design, default_body(), named, compile=_failing_program([])) == list(named.diagnostics)
    unnamed = _failing_program([])(design)

    def broken(variant):
        raise ZeroDivisionError("a compiler bug")

    assert attribute(design, default_body(), unnamed, compile=broken) == list(unnamed.diagnostics)


def test_relevance_puts_reads_of_the_failing_declaration_first_then_its_callers():
    garment, skirt, panel = Scope("g.d2g", 1, 50, "Garment"), Scope("s.d2g", 1, 40, "Skirt"), \
        Scope("s.d2g", 10, 20, "SkirtPanel")
    reads = [Read("collar.width", (garment,)), Read("skirt.flare", (garment, skirt)),
             Read("skirt.length", (garment, skirt, panel)), Read("meta.bottom", (garment,))]
    assert relevance_tiers(reads, [panel]) == [["skirt.length"], ["skirt.flare", "collar.width"], [],
                                               ["meta.bottom"]]


def test_compile_command_reports_the_repair_and_no_repair_switches_it_off(cli, tmp_path):
    design = tmp_path / "deep.yaml"
    design.write_text("design:\n  meta:\n    upper: FittedShirt\n  collar:\n    fc_depth: 2.0\n", encoding="utf-8")
    with_repair = cli("compile", str(design), "-o", str(tmp_path / "out"), "--diagnostics", "json")
    without = cli("compile", str(design), "-o", str(tmp_path / "out"), "--diagnostics", "json", "--no-repair")
    assert with_repair.code == without.code != 0

    def errors(output):
        return [d for f in json.loads(output)["files"] for d in f["diagnostics"] if d["severity"] == "error"]

    repaired = [d for d in errors(with_repair.out) if d["code"] == "pattern-self-intersection"]
    assert repaired and all("collar.fc_depth" in d["ctx"]["params"] for d in repaired)
    assert all(d["ctx"]["params"] == [] == d["ctx"]["suggestions"] for d in errors(without.out))
    assert not (tmp_path / "out" / "deep" / "deep.json").exists()


def test_reads_are_placed_by_the_evaluators_declaration_stack():
    # ReadRecorder is handed the evaluator's stack of declarations (attach_evaluator), not the
    # Python call stack: every read knows the declarations it happened in, outermost first
    from d2gc.pipeline import compile_design
    from d2gc.tools.repair import ReadRecorder

    recorder = ReadRecorder.of(default_design().with_values({"meta.upper": "FittedShirt"}))
    result = compile_design(recorder, default_body())
    assert result.pattern is not None
    assert recorder.reads and all(r.scopes for r in recorder.reads)
    outermost = {r.scopes[0].name for r in recorder.reads}
    assert len(outermost) == 1  # the garment's entry component holds every read
    nested = [r for r in recorder.reads if len(r.scopes) > 1]
    assert nested and all(a.file.endswith(".d2g") for r in nested for a in r.scopes)
    assert recorder._declarations == []  # balanced: nothing left on the stack after the run



def test_a_read_s_chain_is_the_stack_at_that_read_whatever_stack_came_before():
    """Each first read in a declaration records the stack at that read: under a changed stack,
    with fresh entries, or a declaration with no span on top (which adds no scope)."""
    from types import SimpleNamespace

    from d2gc.lang.ast import Span
    from d2gc.tools.repair import ReadRecorder, _scopes

    module = SimpleNamespace(file="garment.d2g")

    def declaration(name: str, line: int, end: int):
        return SimpleNamespace(name=name, span=Span(line, 1, end, 1))

    recorder = ReadRecorder.of(default_design())
    stack: list = []
    recorder.attach_evaluator(SimpleNamespace(declarations=stack))
    garment, skirt, helper = declaration("Garment", 1, 90), declaration("Skirt", 10, 40), declaration("f", 50, 60)
    unspanned = SimpleNamespace(name="const")
    expected = []
    for entries in ([garment], [garment, skirt], [garment, skirt, unspanned], [garment], [garment, helper],
                    [garment, skirt]):
        stack[:] = [(decl, module) for decl in entries]  # fresh entries every time
        recorder["skirt.length"], recorder["waistband.waist"]
        expected.append(_scopes(stack, {}))
    chains = [r.scopes for r in recorder.reads]
    assert all(chain in expected for chain in chains)
    assert [r.path for r in recorder.reads] == ["skirt.length", "waistband.waist"] * 3  # Garment, Skirt, f
    assert [r.scopes[-1].name for r in recorder.reads][::2] == ["Garment", "Skirt", "f"]
    assert expected[2] == expected[1]  # a declaration without a span adds no scope

def test_named_parameters_are_kept_by_identity_and_agree_with_a_fresh_look_up():
    from d2gc.inputs.mentions import named_parameters
    from d2gc.tools.repair import NamedParameters

    named = NamedParameters(size=2)
    first = make("geometry-error", "skirt.length is too short", Location(file="x.d2g", line=1))
    twin = make("geometry-error", "skirt.length is too short", Location(file="x.d2g", line=1))
    other = make("geometry-error", "no parameter here", Location(file="x.d2g", line=2))
    assert named(first) == named_parameters(first) == ("skirt.length",)
    assert named(first) is named(first)  # the second ask is the kept answer
    assert named(twin) == named(first) and named.known[id(twin)][0] is twin  # equal is not the same
    assert named(other) == () and len(named.known) <= 2  # full: the old entries are dropped


def test_classify_names_what_a_fresh_look_up_names_after_the_repair_step(deep_neckline):
    """The repair step and classify share the look-ups of the same diagnostics: the names are a
    fresh look-up's, for enriched errors and for errors that named parameters already."""
    from d2gc.inputs.mentions import named_parameters
    from d2gc.tools.repair import named_by

    garment_too_long = default_design().with_values({"meta.bottom": "Pants", "pants.length": 1.5})
    for design, enriched in ((deep_neckline[0], True), (garment_too_long, False)):
        result = compile_checked(design, default_body(), repair="attribute")
        errors = _errors(result)
        assert errors and all(("repair_search" in d.ctx) == enriched for d in errors)
        fresh = tuple(dict.fromkeys(p for d in errors for p in named_parameters(d)))
        assert classify(result)[:3] == (INFEASIBLE, tuple(sorted({d.code for d in errors})), fresh)
        named_by.known.clear()
        assert classify(result)[2] == fresh
