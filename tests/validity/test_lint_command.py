"""`d2gc lint`: corner sweeps, design files, exit codes, and the SARIF / GitHub / JSON formats."""

import json
import re
from pathlib import Path

import jsonschema
import pytest
import yaml

from d2gc.diagnostics.codes import registry
from d2gc.diagnostics import Diagnostic, Location, Severity
from d2gc.tools.lint import LintOptions, lint_paths
from d2gc.cli.lint_command import github_annotation, sarif_log

REPO = Path(__file__).resolve().parents[2]

# The parts of the SARIF 2.1.0 schema (OASIS, sarif-schema-2.1.0.json) for every object d2gc
# writes: property names (additionalProperties false, as the official schema has), required
# members, enums and minimums, so a misspelt or misplaced member fails here.
_MESSAGE_STRING = {"type": "object", "required": ["text"], "additionalProperties": False,
                   "properties": {"text": {"type": "string"}, "markdown": {"type": "string"},
                                  "properties": {"type": "object"}}}
_LEVEL = {"enum": ["none", "note", "warning", "error"]}
_REGION = {"type": "object", "additionalProperties": False, "properties": {
    "startLine": {"type": "integer", "minimum": 1}, "startColumn": {"type": "integer", "minimum": 1},
    "endLine": {"type": "integer", "minimum": 1}, "endColumn": {"type": "integer", "minimum": 1},
    "charOffset": {"type": "integer"}, "charLength": {"type": "integer"}, "byteOffset": {"type": "integer"},
    "byteLength": {"type": "integer"}, "snippet": {"type": "object"}, "message": {"type": "object"},
    "sourceLanguage": {"type": "string"}, "properties": {"type": "object"}}}
_LOCATION = {"type": "object", "additionalProperties": False, "properties": {
    "id": {"type": "integer"}, "message": {"type": "object"}, "annotations": {"type": "array"},
    "relationships": {"type": "array"}, "properties": {"type": "object"},
    "physicalLocation": {"type": "object", "additionalProperties": False,
                         "anyOf": [{"required": ["artifactLocation"]}, {"required": ["address"]}],
                         "properties": {
                             "address": {"type": "object"}, "region": _REGION, "contextRegion": _REGION,
                             "properties": {"type": "object"},
                             "artifactLocation": {"type": "object", "additionalProperties": False, "properties": {
                                 "uri": {"type": "string", "format": "uri-reference"},
                                 "uriBaseId": {"type": "string"}, "index": {"type": "integer"},
                                 "description": {"type": "object"}, "properties": {"type": "object"}}}}},
    "logicalLocations": {"type": "array", "items": {"type": "object", "additionalProperties": False, "properties": {
        "name": {"type": "string"}, "index": {"type": "integer"}, "fullyQualifiedName": {"type": "string"},
        "decoratedName": {"type": "string"}, "parentIndex": {"type": "integer"}, "kind": {"type": "string"},
        "properties": {"type": "object"}}}}}}
_RULE = {"type": "object", "required": ["id"], "additionalProperties": False, "properties": {
    "id": {"type": "string"}, "deprecatedIds": {"type": "array"}, "guid": {"type": "string"},
    "deprecatedGuids": {"type": "array"}, "name": {"type": "string"}, "deprecatedNames": {"type": "array"},
    "shortDescription": _MESSAGE_STRING, "fullDescription": _MESSAGE_STRING, "messageStrings": {"type": "object"},
    "defaultConfiguration": {"type": "object", "additionalProperties": False, "properties": {
        "enabled": {"type": "boolean"}, "level": _LEVEL, "rank": {"type": "number"},
        "parameters": {"type": "object"}, "properties": {"type": "object"}}},
    "helpUri": {"type": "string"}, "help": _MESSAGE_STRING, "relationships": {"type": "array"},
    "properties": {"type": "object"}}}
_RESULT = {"type": "object", "required": ["message"], "additionalProperties": False, "properties": {
    "ruleId": {"type": "string"}, "ruleIndex": {"type": "integer", "minimum": -1}, "rule": {"type": "object"},
    "kind": {"enum": ["notApplicable", "pass", "fail", "review", "open", "informational"]}, "level": _LEVEL,
    "message": {"type": "object", "anyOf": [{"required": ["text"]}, {"required": ["id"]}],
                "properties": {"text": {"type": "string"}}},
    "locations": {"type": "array", "items": _LOCATION}, "analysisTarget": {"type": "object"},
    "guid": {"type": "string"}, "correlationGuid": {"type": "string"}, "occurrenceCount": {"type": "integer"},
    "partialFingerprints": {"type": "object"}, "fingerprints": {"type": "object"}, "stacks": {"type": "array"},
    "codeFlows": {"type": "array"}, "relatedLocations": {"type": "array"}, "suppressions": {"type": "array"},
    "baselineState": {"type": "string"}, "rank": {"type": "number"}, "fixes": {"type": "array"},
    "properties": {"type": "object"}}}
SARIF_SUBSET = {
    "type": "object", "required": ["version", "runs"], "additionalProperties": False,
    "properties": {
        "$schema": {"type": "string"}, "version": {"const": "2.1.0"}, "properties": {"type": "object"},
        "inlineExternalProperties": {"type": "array"},
        "runs": {"type": "array", "minItems": 1, "items": {
            "type": "object", "required": ["tool"],
            "properties": {
                "columnKind": {"enum": ["utf16CodeUnits", "unicodeCodePoints"]},
                "results": {"type": "array", "items": _RESULT},
                "tool": {"type": "object", "required": ["driver"], "additionalProperties": False, "properties": {
                    "extensions": {"type": "array"}, "properties": {"type": "object"},
                    "driver": {"type": "object", "required": ["name"], "properties": {
                        "name": {"type": "string"}, "version": {"type": "string"},
                        "semanticVersion": {"type": "string"}, "informationUri": {"type": "string"},
                        "rules": {"type": "array", "items": _RULE}}}}}}}},
    },
}

ANNOTATION = re.compile(r"^::(error|warning|notice) (?P<props>[^:]*)::(?P<message>.*)$")


def _lint(cli, *argv):
    result = cli("lint", *argv)
    assert "Traceback" not in result.err and "internal error" not in result.err, result.err
    return result


def test_clean_library_exits_0_and_sweeps_its_corners(cli, tube_library):
    result = _lint(cli, str(tube_library), "--format", "json")
    assert result.code == 0, result.out
    report = json.loads(result.out)
    summary = report["summary"]
    assert summary["errors"] == 0 and summary["built_garment_types"] == ["-+-+Skirt2"]
    # every other garment type is refused by fail(...): reported as infos, not errors
    refused = [d for d in report["diagnostics"] if d["code"] == "lint-garment-type-not-built"]
    assert refused and all(d["severity"] == "info" for d in refused)
    assert summary["compiles"] > len(refused) + 4  # the base designs plus the corners of what they read


def test_corner_sweep_covers_every_read_parameter(tube_library):
    from d2gc.tools.lint import _Sweep, _sweep_corners, LintResult
    from d2gc.inputs.body import default_body
    from d2gc.inputs.design import default_design
    from d2gc.tools.space import corner_values
    from d2gc.inputs.params import BY_PATH

    result = LintResult()
    sweep = _Sweep(tube_library / "garment.d2g", tube_library, default_body(), result)
    base = default_design().with_values({"meta.bottom": "Skirt2"})
    compiled, reads = sweep.compile(base)
    assert compiled.ok and {"skirt.length", "skirt.ruffle"} <= reads
    before = result.compiles
    _sweep_corners(sweep, base, "-+-+Skirt2", reads)
    expected = sum(1 for p in reads - {"meta.upper", "meta.wb", "meta.bottom"}
                   for v in corner_values(BY_PATH[p]) if v != base[p])
    assert result.compiles - before == expected
    assert not result.diagnostics


def test_failing_corner_is_an_error_at_the_program_span(cli, broken_tube_library):
    result = _lint(cli, str(broken_tube_library), "--format", "json")
    assert result.code == 1
    failures = [d for d in json.loads(result.out)["diagnostics"] if d["code"] == "lint-corner-fails"]
    assert failures, result.out
    first = failures[0]
    assert first["ctx"]["param"] == "skirt.length" and first["ctx"]["value"] == -0.2
    assert first["ctx"]["garment_type"] == "-+-+Skirt2"
    assert first["location"]["file"].endswith("tube_parts.d2g") and first["location"]["line"] >= 1


def test_component_corners_build_each_bool_both_ways(tube_library):
    parts = tube_library / "tube_parts.d2g"
    # with long = false the tube is 0 cm high: only the component sweep can find it
    parts.write_text(parts.read_text(encoding="utf-8").replace("else 20 cm", "else 0 cm"), encoding="utf-8")
    result = lint_paths([tube_library], LintOptions(entry_corners=False))
    found = [d for d in result.diagnostics if d.code == "lint-component-corner-fails"]
    assert [(d.ctx["component"], d.ctx["param"], d.ctx["value"]) for d in found] == [("Tube", "long", False)]
    assert found[0].location.file.endswith("tube_parts.d2g")


def test_design_files_in_the_folder_must_compile(cli, tube_library):
    designs = tube_library / "designs"
    designs.mkdir()
    (designs / "fine.yaml").write_text("design:\n  meta:\n    bottom: Skirt2\n", encoding="utf-8")
    (designs / "upper.yaml").write_text("design:\n  meta:\n    upper: Shirt\n    bottom: Skirt2\n",
                                        encoding="utf-8")
    (tube_library / "notes.yaml").write_text("title: not a design\n", encoding="utf-8")
    result = _lint(cli, str(tube_library), "--format", "json", "--no-corners")
    report = json.loads(result.out)
    assert result.code == 1
    failed = [d for d in report["diagnostics"] if d["code"] == "lint-design-fails"]
    assert len(failed) == 1 and failed[0]["ctx"]["design"].endswith("upper.yaml")
    # the location is the parameter the refusal names, in the design file
    assert failed[0]["location"]["file"].endswith("upper.yaml") and failed[0]["location"]["line"] == 3
    assert report["summary"]["documents"] == 2  # notes.yaml is neither a design nor a body


def test_exit_codes(cli, tube_library, tmp_path):
    assert _lint(cli, str(tube_library)).code == 0
    missing = _lint(cli, str(tmp_path / "absent"))
    assert missing.code == 2 and "file-not-found" in missing.out
    empty = tmp_path / "empty"
    empty.mkdir()
    nothing = _lint(cli, str(empty))
    assert nothing.code == 0 and "lint-nothing-found" in nothing.out
    (tube_library / "garment.d2g").write_text("component Garment( {\n", encoding="utf-8")
    assert _lint(cli, str(tube_library)).code == 1
    assert cli("lint").code == 2  # usage: no folder


def test_sarif_output_is_structurally_valid(cli, broken_tube_library, tmp_path):
    out = tmp_path / "lint.sarif"
    result = _lint(cli, str(broken_tube_library), "--format", "sarif", "-o", str(out))
    assert result.code == 1 and result.out == ""
    log = json.loads(out.read_text(encoding="utf-8"))
    jsonschema.validate(log, SARIF_SUBSET)
    run = log["runs"][0]
    rules = run["tool"]["driver"]["rules"]
    assert [r["id"] for r in rules] == list(registry())
    assert all(r["help"]["text"] and r["shortDescription"]["text"] for r in rules)
    results = run["results"]
    assert {r["ruleId"] for r in results} >= {"lint-corner-fails", "lint-garment-type-not-built"}
    for r in results:
        assert rules[r["ruleIndex"]]["id"] == r["ruleId"]
        assert r["level"] in ("error", "warning", "note")
        for loc in r["locations"]:
            region = loc["physicalLocation"].get("region")
            if region:
                assert region["startLine"] >= 1 and region["startColumn"] >= 1
                assert region.get("endLine", region["startLine"]) >= region["startLine"]
    corner = next(r for r in results if r["ruleId"] == "lint-corner-fails")
    assert corner["level"] == "error"
    assert corner["locations"][0]["physicalLocation"]["artifactLocation"]["uri"].endswith("tube_parts.d2g")


def test_sarif_of_a_diagnostic_without_a_file_has_no_location():
    d = Diagnostic("lint-nothing-found", Severity.WARNING, "nothing", Location())
    log = sarif_log([d])
    jsonschema.validate(log, SARIF_SUBSET)
    assert log["runs"][0]["results"][0]["locations"] == []


def test_github_annotations(cli, broken_tube_library):
    result = _lint(cli, str(broken_tube_library), "--format", "github")
    assert result.code == 1
    lines = result.out.splitlines()
    annotations = [ANNOTATION.match(line) for line in lines[:-1]]
    assert annotations and all(annotations), lines
    corner = next(m for m in annotations if "title=lint-corner-fails" in m["props"])
    props = dict(p.split("=", 1) for p in corner["props"].split(","))
    assert props["file"].endswith("tube_parts.d2g") and int(props["line"]) >= 1 and int(props["col"]) >= 1
    assert corner.group(1) == "error"
    assert lines[-1].startswith("d2gc lint: ")


def test_github_annotation_escaping():
    d = Diagnostic("lint-design-fails", Severity.ERROR, "100% broken\nsecond line",
                   Location(file="a,b:c.yaml", line=3, column=2))
    line = github_annotation(d)
    assert line.startswith("::error file=a%2Cb%3Ac.yaml,line=3,col=2,title=lint-design-fails::")
    assert "100%25 broken%0Asecond line" in line and "\n" not in line


def test_text_output_hides_infos_unless_asked(cli, tube_library):
    quiet = _lint(cli, str(tube_library))
    assert "lint-garment-type-not-built" not in quiet.out and "not shown" in quiet.out
    loud = _lint(cli, str(tube_library), "--min-severity", "info")
    assert "info[lint-garment-type-not-built]" in loud.out


@pytest.mark.parametrize("folder", ["d2gc/library", "examples"])
def test_lint_runs_on_the_repository(cli, folder, monkeypatch):
    # The library and the examples are still being written: the lint must run on them and
    # report in registered codes, whatever it finds.
    monkeypatch.chdir(REPO)
    result = _lint(cli, folder, "--format", "json", "--no-corners")
    assert result.code in (0, 1)
    codes = {d["code"] for d in json.loads(result.out)["diagnostics"]}
    assert codes <= set(registry())


def test_pre_commit_hooks_definition():
    hooks = yaml.safe_load((REPO / ".pre-commit-hooks.yaml").read_text(encoding="utf-8"))
    by_id = {h["id"]: h for h in hooks}
    assert set(by_id) == {"d2gc-validate", "d2gc-check", "d2gc-lint"}
    from d2gc.cli.commands import COMMANDS
    names = {c.name for c in COMMANDS}
    for hook in hooks:
        assert {"id", "name", "entry", "language"} <= set(hook)
        program, command = hook["entry"].split()
        assert program == "d2gc" and command in names and hook["language"] == "python"
        re.compile(hook.get("files", ""))
    assert re.search(by_id["d2gc-check"]["files"], "garments/skirt.d2g")
    assert by_id["d2gc-lint"]["pass_filenames"] is False


def test_coverage_each_compiles_a_corner_once_and_all_on_every_type(tube_library):
    entry = tube_library / "garment.d2g"
    text = entry.read_text(encoding="utf-8")
    two_types = text.replace('"Skirt2" => parts.Tube()', '"Skirt2" => parts.Tube()\n    "Pants" => parts.Tube()')
    assert two_types != text
    entry.write_text(two_types, encoding="utf-8")
    each = lint_paths([tube_library], LintOptions(component_corners=False, coverage="each"))
    every = lint_paths([tube_library], LintOptions(component_corners=False, coverage="all"))
    assert each.built_types == every.built_types == ["-+-+Pants", "-+-+Skirt2"]
    assert each.ok and every.ok
    # the second type repeats the first one's corners (skirt.length and skirt.ruffle, 2 each)
    assert every.compiles - each.compiles == 4


def test_designs_that_compile_count_their_garment_types(cli, tmp_path):
    # a folder of designs and no garment program (as examples/): the built-in library builds them
    designs = tmp_path / "designs"
    designs.mkdir()
    (designs / "skirt.yaml").write_text("design:\n  meta: {bottom: Skirt2}\n", encoding="utf-8")
    (designs / "long.yaml").write_text("design:\n  meta: {bottom: Skirt2}\n  skirt: {length: 0.6}\n",
                                       encoding="utf-8")
    (designs / "pants.yaml").write_text("design:\n  meta: {bottom: Pants, wb: StraightWB}\n", encoding="utf-8")
    (designs / "broken.yaml").write_text("design:\n  meta: {bottom: Skirt2}\n  skirt: {length: 9}\n",
                                         encoding="utf-8")
    result = _lint(cli, str(designs), "--format", "json")
    summary = json.loads(result.out)["summary"]
    assert summary["compiles"] == 3  # broken.yaml is refused by validation before compiling
    assert summary["built_garment_types"] == ["-+-+Skirt2", "-+StraightWB+Pants"]  # in file order, once each
    text = _lint(cli, str(designs))
    assert "2 garment type(s) built: -+-+Skirt2, -+StraightWB+Pants" in text.out


def test_the_report_is_never_written_over_a_linted_file(cli, tmp_path):
    designs = tmp_path / "designs"
    designs.mkdir()
    design = designs / "skirt.yaml"
    design.write_text("design:\n  meta: {bottom: Skirt2}\n", encoding="utf-8")
    before = design.read_bytes()
    result = _lint(cli, str(designs), "-o", str(design))
    assert result.code == 2 and "refusing to overwrite" in result.err and design.read_bytes() == before
