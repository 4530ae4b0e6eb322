"""The pair search (d2gc.tools.repair): when no single parameter's change repairs a design,
a pair of the most relevant parameters may; both values are suggested, and they build."""

from __future__ import annotations

from d2gc.pipeline import CompileResult
from d2gc.tools.repair import PAIR_COMPILES, Budget, Search, attribute, pair_pool
from d2gc.diagnostics import Location, make
from d2gc.inputs.body import default_body
from d2gc.inputs.design import default_design

READS = ["collar.width", "collar.fc_depth", "skirt.length", "shirt.length"]


def _ctx(diagnostic) -> dict:
    return diagnostic.to_json()["ctx"]  # plain lists and dicts (ctx itself is frozen)


def _program(fails, reads=READS, calls=None):
    """A stand-in compiler: reads ``reads`` and fails when ``fails(design)``."""
    def compile(design):
        if calls is not None:
            calls.append(dict(design.values))
        for path in reads:
            design[path]
        if fails(design):
            return CompileResult(None, [make("geometry-error", "does not fit", Location(file="x.d2g", line=3,
                                                                                         column=1))])
        return CompileResult(object(), [])
    return compile


def _too_deep_and_too_long(design) -> bool:
    # either alone fails: only a pair of changes repairs
    return design["collar.fc_depth"] > 1.0 or design["skirt.length"] > 0.5


BROKEN = {"collar.fc_depth": 1.8, "skirt.length": 0.9, "collar.width": 0.9, "shirt.length": 3.0}


def test_a_pair_is_suggested_when_no_single_change_repairs():
    design = default_design().with_values(BROKEN)
    compile = _program(_too_deep_and_too_long)
    [error] = attribute(design, default_body(), compile(design), compile=compile)
    [suggestion] = _ctx(error)["suggestions"]
    assert (suggestion["param"], suggestion["value"], suggestion["from"]) == ("collar.fc_depth", 1.0, 1.8)
    assert suggestion["with"] == [{"param": "skirt.length", "value": 0.5, "from": 0.9}]
    assert list(_ctx(error)["params"]) == ["collar.fc_depth", "skirt.length"]
    assert _ctx(error)["repair_search"]["pairs"] == "found"
    assert error.hint.startswith("set collar.fc_depth to 1 (was 1.8) together with skirt.length to 0.5 (was 0.9)")
    # the suggested values build, together (and are the nearest on the grid: one step up fails)
    repaired = design.with_values({"collar.fc_depth": 1.0, "skirt.length": 0.5})
    assert compile(repaired).pattern is not None
    assert compile(design.with_values({"collar.fc_depth": 1.0, "skirt.length": 0.51})).pattern is None


def test_the_pair_search_is_deterministic_and_spends_a_bounded_number_of_compiles():
    design = default_design().with_values(BROKEN)
    runs = []
    for _ in range(2):
        calls: list[dict] = []
        compile = _program(_too_deep_and_too_long, calls=calls)
        runs.append(([d.to_json() for d in attribute(design, default_body(), compile(design), compile=compile)],
                     calls))
    assert runs[0] == runs[1]
    single_search = runs[0][0][0]["ctx"]["repair_search"]["candidates"]
    assert len(runs[0][1]) - 1 <= 1 + single_search + PAIR_COMPILES  # the failing compile, phase 1, searches


def test_a_design_that_nothing_repairs_stops_within_the_pair_budget():
    design = default_design().with_values(BROKEN)
    calls: list[dict] = []
    compile = _program(lambda d: True, calls=calls)
    first = compile(design)
    calls.clear()
    [error] = attribute(design, default_body(), first, compile=compile, pair_compiles=4)
    search = _ctx(error)["repair_search"]
    assert _ctx(error)["suggestions"] == [] and search["pairs"] == "budget-spent"
    assert len(calls) == search["compiles"] <= 1 + search["candidates"] + 4
    [unbounded] = attribute(design, default_body(), first, compile=compile)
    assert _ctx(unbounded)["repair_search"]["pairs"] == "none-repairs"  # 4 parameters: all 6 pairs tried
    assert unbounded.hint.startswith("no single-parameter change towards the defaults made the design build")


def test_no_pair_search_when_a_single_change_repairs_or_when_switched_off():
    design = default_design().with_values(BROKEN)
    single = _program(lambda d: d["collar.fc_depth"] > 1.0)
    [error] = attribute(design, default_body(), single(design), compile=single)
    assert "pairs" not in _ctx(error)["repair_search"]
    assert [s["param"] for s in _ctx(error)["suggestions"]] == ["collar.fc_depth"]
    paired = _program(_too_deep_and_too_long)
    [off] = attribute(design, default_body(), paired(design), compile=paired, pair_compiles=0)
    assert _ctx(off)["suggestions"] == [] and "pairs" not in _ctx(off)["repair_search"]


def test_the_pool_puts_the_smallest_set_that_repaired_as_a_whole_first():
    design = default_design().with_values({"collar.fc_depth": 1.8, "collar.bc_depth": 1.8})
    both_collar = _program(lambda d: d["collar.fc_depth"] > 1.0 or d["collar.bc_depth"] > 1.0,
                           reads=["shirt.length", "skirt.length", "collar.fc_depth", "collar.bc_depth"])
    search = Search(design, lambda v: both_collar(v).pattern is not None, Budget(50, 10.0))
    assert search.to_defaults(["collar.fc_depth", "collar.bc_depth"]) is True
    assert search.to_defaults(["collar.fc_depth"]) is False
    found = search.smallest_repairing_set()
    assert found == ("collar.bc_depth", "collar.fc_depth")
    pool = pair_pool(["shirt.length", "skirt.length", "collar.fc_depth", "collar.bc_depth"], found, 3)
    assert pool == ["collar.fc_depth", "collar.bc_depth", "shirt.length"]
    assert search.repairing_pair(pool) == ("collar.fc_depth", "collar.bc_depth")


def test_the_library_design_only_a_pair_repairs_gets_both_values_and_they_build():
    from pathlib import Path

    from d2gc.tools.space import INFEASIBLE, classify, compile_checked
    from d2gc.inputs.documents import check_path

    checked = check_path(str(Path(__file__).resolve().parent / "regressions" / "turtle-collar-deep-back-pair.yaml"))
    design, body = checked.design, default_body()

    def builds(changes) -> bool:
        result = compile_checked(design.with_values(changes), body, repair="off")
        return result.pattern is not None and not any(d.is_error for d in result.diagnostics)

    result = compile_checked(design, body)
    errors = [d for d in result.diagnostics if d.is_error]
    assert errors and classify(result)[0] == INFEASIBLE
    first = _ctx(errors[0])
    [suggestion] = first["suggestions"]
    assert first["repair_search"]["pairs"] == "found" and first["repair_search"]["stopped"] == "done"
    assert (suggestion["param"], suggestion["value"], suggestion["from"]) == ("collar.component.style", None, "Turtle")
    [other] = suggestion["with"]
    assert other["param"] == "collar.bc_depth" and other["from"] == 2.0 and 0.0 < other["value"] < 2.0
    assert set(first["params"]) == {"collar.component.style", "collar.bc_depth"}
    assert builds({"collar.component.style": None, "collar.bc_depth": other["value"]})
    assert not builds({"collar.component.style": None}) and not builds({"collar.bc_depth": 0.0})
    assert "together with collar.bc_depth" in errors[0].hint
