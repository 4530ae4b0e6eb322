"""GarmentCode's total-length check (bottoms.md §1.3(b), §11.3) as the garment-too-long diagnostic.

The garment's length (upper + waistband + lower, each part's GarmentCode length()) may exceed
body.height - body.head_l by at most 1 cm. Every corpus case GarmentCode rejected for its length
gives garment-too-long and no pattern; every case GarmentCode built compiles without it (random/ by
default, sweep/ too under ``slow``); applying a suggestion from the diagnostic's context removes it.
The built-ins the check uses (reject, fact, fmt, shorter_value) are tested on small programs.
"""

import json
from pathlib import Path

import pytest

from d2gc.pipeline import compile_design
from d2gc.inputs.body import default_body, read_body
from d2gc.inputs.design import default_design, read_design
from d2gc.inputs.source import load_path
from shared_data import shared_path

CORPUS = shared_path("corpus")
BUILT = ("ok", "self_intersecting")


def _cases(subset, statuses):
    if not CORPUS.is_dir():
        pytest.skip(f"no GarmentCode corpus at {CORPUS} (a clone without shared/)")
    out = []
    for folder in sorted((CORPUS / subset).iterdir()):
        if json.loads((folder / "meta.json").read_text())["status"] in statuses:
            out.append(folder)
    return out


def _load(folder):
    design, _ = read_design(load_path(str(folder / "design.yaml"))[0])
    body, _ = read_body(load_path(str(folder / "body.yaml"))[0])
    return design, body


def _length_errors(result):
    return [d for d in result.diagnostics if d.code == "garment-too-long"]


def test_every_total_length_case_is_rejected_with_its_numbers():
    folders = _cases("random", ("total_length_error",))
    assert len(folders) == 16
    caught = 0
    for folder in folders:
        design, body = _load(folder)
        result = compile_design(design, body, validate=False)
        errors = [d for d in result.diagnostics if d.is_error]
        assert result.pattern is None, folder.name
        assert [d.code for d in errors] == ["garment-too-long"], (folder.name, [d.message for d in errors])
        ctx = errors[0].to_json()["ctx"]
        assert ctx["limit"] == pytest.approx(body["height"] - body["head_l"] + 1, abs=1e-3)
        assert ctx["length"] == pytest.approx(sum(ctx["parts"].values()), abs=1e-3)
        assert ctx["excess"] == pytest.approx(ctx["length"] - ctx["limit"], abs=1e-3) and ctx["excess"] > 0
        assert set(ctx["parts"]) <= {"upper", "waistband", "lower"} and "lower" in ctx["parts"]
        assert ctx["params"] and list(ctx["params"]) == list(ctx["values"]), folder.name
        for suggestion in ctx["suggestions"]:
            assert set(suggestion) == {"param", "value", "from"} and suggestion["param"] in ctx["params"]
            assert suggestion["from"] == ctx["values"][suggestion["param"]]
            assert suggestion["value"] < suggestion["from"]
            assert suggestion["param"] in errors[0].hint
        assert errors[0].location.file.endswith("garment.d2g")
        caught += 1
    print(f"total-length check: {caught}/{len(folders)} corpus cases rejected with garment-too-long")


def test_suggested_values_make_the_garment_fit():
    for folder in _cases("random", ("total_length_error",)):
        design, body = _load(folder)
        ctx = _length_errors(compile_design(design, body, validate=False))[0].to_json()["ctx"]
        assert ctx["suggestions"], f"{folder.name}: no parameter can fix the length on its own"
        for suggestion in ctx["suggestions"]:
            path, value = suggestion["param"], suggestion["value"]
            fixed = compile_design(design.with_values({path: value}), body, validate=False)
            assert not _length_errors(fixed), (folder.name, path, value)


def _assert_built_cases_pass(folders):
    assert folders
    for folder in folders:
        design, body = _load(folder)
        result = compile_design(design, body, validate=False)
        assert not _length_errors(result), (folder.name, result.diagnostics[0].message)


def test_built_random_cases_are_not_too_long():
    _assert_built_cases_pass(_cases("random", BUILT))


@pytest.mark.slow
def test_built_sweep_cases_are_not_too_long():
    _assert_built_cases_pass(_cases("sweep", BUILT))


def test_a_long_default_skirt_is_rejected_and_the_hint_names_the_fix():
    design = default_design().with_values({"meta.upper": "Shirt", "meta.wb": "StraightWB", "meta.bottom": "Skirt2",
                                           "shirt.length": 3.0, "skirt.length": 0.95})
    result = compile_design(design, default_body(), validate=False)
    [error] = _length_errors(result)
    assert result.pattern is None
    ctx = error.to_json()["ctx"]
    assert {"shirt.length", "skirt.length"} <= set(ctx["params"])
    # the suggestions in the hint's order, each {param, value, from}
    assert [(s["param"], s["from"]) for s in ctx["suggestions"]] == [("skirt.length", 0.95), ("shirt.length", 3.0)]
    assert "skirt.length from 0.95 to" in error.hint and "shirt.length from 3.00 to" in error.hint
    assert "cm more than the body allows" in error.message


# --- the built-ins, on small programs --------------------------------------------------------------

def _run(tmp_path, body):
    program = tmp_path / "entry.d2g"
    program.write_text("component Garment() {\n" + body + "\n}\n")
    return compile_design(default_design(), default_body(), program=program, validate=False)


def test_reject_gives_the_code_message_hint_and_facts(tmp_path):
    result = _run(tmp_path, '  reject("garment-too-long", "too long by " + fmt(2.345 cm, 2) + " cm", '
                            'hint: "shorten it", facts: [fact("length", 12.5 cm), none, '
                            'fact("parts", [fact("lower", 3 cm), none]), fact("names", ["a", "b"])])')
    [d] = result.diagnostics
    assert result.pattern is None
    assert (d.code, d.message, d.hint) == ("garment-too-long", "too long by 2.35 cm", "shorten it")
    assert d.to_json()["ctx"] == {"params": [], "suggestions": [], "length": 12.5, "parts": {"lower": 3.0},
                                  "names": ["a", "b"]}
    assert d.location.line == 2


@pytest.mark.parametrize("code", ["no-such-code", "unused-definition"])
def test_reject_needs_a_registered_error_code(tmp_path, code):
    [d] = _run(tmp_path, f'  reject("{code}", "x")').diagnostics
    assert d.code == "eval-error"
    assert code in d.message


def test_shorter_value_stays_inside_the_range(tmp_path):
    # skirt.length is 0.2 by default and ranges over -0.2..0.95; 10 cm at 50 cm per unit: 0.2 -> 0.0
    result = _run(tmp_path, '  reject("garment-too-long", "v", facts: [\n'
                            '    fact("fits", shorter_value("skirt.length", 50 cm, 10 cm)),\n'
                            '    fact("too_far", shorter_value("skirt.length", 50 cm, 30 cm)),\n'
                            '    fact("no_rate", shorter_value("skirt.length", 0 cm, 1 cm)),\n'
                            '    fact("now", param_value("flare_skirt.length"))])')
    [d] = result.diagnostics
    assert d.to_json()["ctx"] == {"params": [], "suggestions": [], "fits": 0.0, "too_far": None, "no_rate": None,
                                  "now": 0.2}
    [bad] = _run(tmp_path, '  reject("garment-too-long", text(shorter_value("meta.upper", 1 cm, 1 cm)))').diagnostics
    assert bad.code == "eval-error" and "not a numeric design parameter" in bad.message
