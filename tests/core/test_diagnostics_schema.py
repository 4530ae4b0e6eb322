"""The diagnostics JSON against its published schema (schemas/diagnostics.schema.json), and the
repair fields every diagnostic carries in one shape: ``ctx.params``, ``ctx.suggestions``
(``{param, value, from}``) and ``pointer``."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import jsonschema
import pytest

from d2gc.diagnostics import Diagnostic, Location, Severity, make
from d2gc.diagnostics.render import json_report
from d2gc.diagnostics.report_schema import diagnostics_schema

REPO = Path(__file__).resolve().parents[2]
CASES = REPO / "tests" / "cases" / "inputs"
VALIDATOR = jsonschema.Draft202012Validator(diagnostics_schema())
DIAGNOSTIC = jsonschema.Draft202012Validator({"$defs": diagnostics_schema()["$defs"], "$ref": "#/$defs/diagnostic"})


def _problems(report: dict) -> list[str]:
    return [f"{'/'.join(map(str, e.absolute_path))}: {e.message}" for e in VALIDATOR.iter_errors(report)]


def _diagnostics(report: dict) -> list[dict]:
    return [d for f in report["files"] for d in f["diagnostics"]]


def test_the_committed_schema_is_the_generated_one():
    committed = json.loads((REPO / "schemas" / "diagnostics.schema.json").read_text(encoding="utf-8"))
    assert committed == diagnostics_schema()
    jsonschema.Draft202012Validator.check_schema(committed)


def test_every_corpus_report_follows_the_schema(cli):
    inputs = sorted(p for p in CASES.iterdir() if p.is_file() and not p.name.endswith(".expected.json"))
    assert len(inputs) > 80
    seen = 0
    for path in inputs:
        result = cli("validate", "--format", "json", str(path))
        report = json.loads(result.out)
        assert _problems(report) == [], path.name
        for d in _diagnostics(report):
            assert d["pointer"] == d["location"]["pointer"], path.name
            seen += 1
    assert seen > 100


def test_a_design_value_out_of_range_suggests_the_nearest_value(cli, tmp_path):
    design = tmp_path / "d.yaml"
    design.write_text("design:\n  meta: {upper: Shirt}\n  shirt: {length: 9}\n  sleeve: {armhole_shape: armholesquare}\n")
    report = json.loads(cli("validate", "--format", "json", str(design)).out)
    assert _problems(report) == []
    by_code = {d["code"]: d for d in _diagnostics(report)}
    length = by_code["out-of-range"]
    assert length["pointer"] == "/design/shirt/length"
    assert length["ctx"]["params"] == ["shirt.length"]
    assert length["ctx"]["suggestions"] == [{"param": "shirt.length", "value": 3.5, "from": 9}]
    option = by_code["option-not-allowed"]
    assert option["ctx"]["suggestions"] == [{"param": "sleeve.armhole_shape", "value": "ArmholeSquare",
                                             "from": "armholesquare"}]


def test_a_compile_error_in_the_garment_program_points_into_the_design(cli, tmp_path):
    design = tmp_path / "long.yaml"
    design.write_text("design:\n  meta: {upper: Shirt, wb: StraightWB, bottom: Skirt2}\n"
                      "  shirt: {length: 3.0}\n  skirt: {length: 0.95}\n")
    result = cli("compile", "--diagnostics", "json", "-o", str(tmp_path / "out"), str(design))
    report = json.loads(result.out)
    assert result.code == 1 and _problems(report) == []
    [error] = [d for d in _diagnostics(report) if d["code"] == "garment-too-long"]
    assert error["location"]["file"].endswith("garment.d2g") and error["location"]["pointer"] is None
    assert error["pointer"] == "/design/shirt/length" == error["related"][0]["pointer"]
    assert error["ctx"]["params"] == ["shirt.length", "waistband.width", "skirt.length"]
    assert [s["param"] for s in error["ctx"]["suggestions"]] == ["skirt.length", "shirt.length"]
    assert all(set(s) == {"param", "value", "from"} and s["value"] < s["from"] for s in error["ctx"]["suggestions"])


def test_a_pair_suggestion_follows_the_schema():
    pair = {"param": "collar.fc_depth", "value": 0.4, "from": 1.2,
            "with": [{"param": "skirt.length", "value": 0.5, "from": 0.9}]}
    d = Diagnostic("geometry-error", Severity.ERROR, "cannot build the collar",
                   Location(file="library/collar.d2g", line=3), "set collar.fc_depth",
                   {"params": ["collar.fc_depth", "skirt.length"], "suggestions": [pair]},
                   (Location(file="d.yaml"), Location(file="d.yaml", line=4, pointer="/design/collar/fc_depth")))
    out = d.to_json()
    assert list(DIAGNOSTIC.iter_errors(out)) == []
    assert out["pointer"] == "/design/collar/fc_depth"
    assert d.params == ("collar.fc_depth", "skirt.length") and d.suggestions[0]["with"][0]["param"] == "skirt.length"
    report = json.loads(json_report([{"path": "d.yaml", "kind": "design", "diagnostics": [d]}]))
    assert _problems(report) == []
    assert pickle.loads(pickle.dumps(d)) == d  # diagnostics come back from worker processes


def test_the_lint_report_holds_the_same_diagnostics(cli):
    # d2gc lint's JSON has its own envelope; each diagnostic in it is #/$defs/diagnostic
    result = cli("lint", str(REPO / "tests" / "cases" / "programs"), "--no-corners", "--format", "json")
    found = json.loads(result.out)["diagnostics"]
    assert result.code == 1 and len(found) > 10
    assert [list(DIAGNOSTIC.iter_errors(d)) for d in found] == [[] for _ in found]


def test_every_diagnostic_has_both_repair_entries_first():
    d = make("unknown-key", "unknown design parameter 'sleeve.lenght'", Location(pointer="/design/sleeve/lenght"),
             key="sleeve.lenght", candidates=["sleeve.length"])
    out = d.to_json()
    assert list(out["ctx"]) == ["params", "suggestions", "key", "candidates"]
    assert out["ctx"]["params"] == [] and out["ctx"]["suggestions"] == [] and d.params == () and d.suggestions == ()
    assert Diagnostic("unknown-key", Severity.ERROR, "x").pointer is None


@pytest.mark.parametrize("ctx", [
    {"params": "shirt.length"},
    {"params": [1, 2]},
    {"suggestions": ["sleeve.length"]},  # close names belong in ctx.candidates
    {"suggestions": {"skirt.length": 0.5}},  # the old garment-too-long mapping
    {"suggestions": [{"param": "skirt.length", "value": 0.5}]},
    {"suggestions": [{"param": "skirt.length", "value": 0.5, "from": 0.9, "why": "x"}]},
    {"suggestions": [{"param": "a.b", "value": 1, "from": 2, "with": [{"param": "c.d", "value": 1}]}]},
], ids=["params-text", "params-numbers", "names", "mapping", "no-from", "extra-key", "bad-with"])
def test_a_stray_shape_is_refused_where_it_is_made(ctx):
    with pytest.raises(ValueError, match="ctx.(params|suggestions) must be"):
        make("out-of-range", "x", **ctx)


def test_close_names_are_candidates_in_every_producer(cli, tmp_path):
    design = tmp_path / "typo.yaml"
    design.write_text("design:\n  sleeve: {lenght: 0.5}\n")
    [d] = [d for d in _diagnostics(json.loads(cli("validate", "--format", "json", str(design)).out))
           if d["code"] == "unknown-key"]
    assert "sleeve.length" in d["ctx"]["candidates"] and d["ctx"]["suggestions"] == []
