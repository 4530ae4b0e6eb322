"""The foundation commands: validate, normalize, schema, explain, --version, exit codes."""

import json

import jsonschema
import yaml

from d2gc import __version__
from d2gc.inputs.design import read_design
from d2gc.inputs.params import PARAMS
from d2gc.inputs.source import load_text


def test_version(cli):
    r = cli("--version")
    assert r.code == 0 and __version__ in r.out


def test_no_command_shows_help_and_usage_exit(cli):
    r = cli()
    assert r.code == 2 and "validate" in r.out


def test_bad_option_is_a_usage_error(cli):
    r = cli("validate", "--nope", "x.yaml")
    assert r.code == 2 and "unrecognized arguments" in r.err


def test_validate_missing_file_exits_2(cli, tmp_path):
    r = cli("validate", str(tmp_path / "nope.yaml"))
    assert r.code == 2


def test_validate_clean_and_broken(cli, tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("design:\n  meta:\n    bottom: Skirt2\n  skirt:\n    length: 0.4\n")
    assert cli("validate", str(good)).code == 0
    bad = tmp_path / "bad.yaml"
    bad.write_text("design:\n  meta:\n    bottom: Skirt2\n  skirt:\n    length: 4\n")
    r = cli("validate", "--format", "json", str(bad))
    assert r.code == 1
    report = json.loads(r.out)
    (diag,) = [d for d in report["files"][0]["diagnostics"] if d["severity"] == "error"]
    assert diag["code"] == "out-of-range"
    assert diag["location"]["line"] == 5 and diag["location"]["pointer"] == "/design/skirt/length"
    assert diag["ctx"]["min"] == -0.2 and diag["ctx"]["max"] == 0.95


def test_text_output_shows_line_and_caret(cli, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("design:\n  sleeve:\n    lenght: 0.5\n")
    r = cli("validate", str(bad))
    assert r.code == 1
    assert "3:5: error[unknown-key]" in r.out and "lenght: 0.5" in r.out and "^^^^^^" in r.out
    assert "did you mean sleeve.length" in r.out


def test_validate_all_problems_in_one_pass(cli, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("design:\n  meta: {upper: Shirtt}\n  shirt: {width: 9, flare: x}\n  collar: {widht: 0}\n")
    diagnostics = json.loads(cli("validate", "--format", "json", str(bad)).out)["files"][0]["diagnostics"]
    codes = [d["code"] for d in diagnostics if d["severity"] == "error"]
    assert sorted(codes) == ["option-not-allowed", "out-of-range", "unknown-key", "wrong-type"]


def test_normalize_sparse_plain_roundtrip(cli, tmp_path):
    src = tmp_path / "d.yaml"
    src.write_text("design:\n  meta: {upper: Shirt}\n  shirt: {length: 1.3}\n")
    full = cli("normalize", str(src))
    assert full.code == 0
    data = yaml.safe_load(full.out)
    assert data["design"]["shirt"]["length"] == 1.3 and data["design"]["sleeve"]["length"] == 0.3
    sparse = yaml.safe_load(cli("normalize", "--sparse", str(src)).out)
    assert sparse == {"design": {"meta": {"upper": "Shirt"}, "shirt": {"length": 1.3}}}
    assert cli("normalize", str(src)).out == full.out  # deterministic


def test_normalize_never_overwrites_the_input(cli, tmp_path):
    src = tmp_path / "d.yaml"
    src.write_text("design:\n  meta: {upper: Shirt}\n")
    before = src.read_bytes()
    r = cli("normalize", str(src), "-o", str(src))
    assert r.code == 2 and src.read_bytes() == before


def test_normalize_to_garmentcode_is_readable_by_garmentcode(cli, tmp_path, shared):
    src = tmp_path / "d.yaml"
    src.write_text("design:\n  meta: {upper: FittedShirt, bottom: Pants}\n  pants: {length: 0.5}\n")
    out = cli("normalize", "--to", "garmentcode", str(src))
    assert out.code == 0
    written = yaml.safe_load(out.out)["design"]  # what GarmentCode's loader does: safe_load, then ['v']
    reference = yaml.safe_load((shared / "garmentcode/design_params/default.yaml").read_text())["design"]

    def shape(node):
        return {k: (sorted(v) if "v" in v else shape(v)) for k, v in node.items()}
    assert shape(written) == shape(reference)
    assert written["pants"]["length"]["v"] == 0.5 and written["meta"]["upper"]["v"] == "FittedShirt"
    doc, _ = load_text(out.out, "x.yaml")
    design, problems = read_design(doc)
    assert problems == [] and design.source_format == "garmentcode"
    assert design["pants.length"] == 0.5


def test_schema_command_validates_normalized_designs(cli, tmp_path):
    schema = json.loads(cli("schema", "design").out)
    src = tmp_path / "d.yaml"
    src.write_text("design:\n  meta: {bottom: SkirtManyPanels}\n  flare-skirt: {skirt-many-panels: {panel_curve: 0.15}}\n")
    normalized = yaml.safe_load(cli("normalize", str(src)).out)
    jsonschema.validate(normalized, schema, cls=jsonschema.Draft202012Validator)
    llm = json.loads(cli("schema", "design", "--profile", "llm").out)
    jsonschema.validate(normalized, llm, cls=jsonschema.Draft202012Validator)
    body = json.loads(cli("schema", "body").out)
    assert len(body["properties"]["body"]["properties"]) == 26


def test_explain(cli):
    r = cli("explain", "out-of-range")
    assert r.code == 0 and "out-of-range" in r.out and "range" in r.out
    r = cli("explain", "out-of-rang")
    assert r.code == 2 and "did you mean out-of-range" in r.err
    assert "unknown-key" in cli("explain", "--list").out


def test_defaults_are_deterministic_and_complete(tmp_path):
    doc, _ = load_text("design: {}\n", "x.yaml")
    design, problems = read_design(doc)
    assert problems == []
    assert dict(design.values) == {p.path: p.default for p in PARAMS}


def test_typed_model_of_a_design():
    doc, _ = load_text("design: {sleeve: {cuff: {type: CuffBand}}, flare-skirt: {skirt-many-panels: {panel_curve: -0.35}}}", "x.yaml")
    design, _ = read_design(doc)
    model = design.model()
    assert model.sleeve.cuff.type == "CuffBand"
    assert model.flare_skirt.skirt_many_panels.panel_curve == -0.35


def test_known_formats_match_the_emitter_registry():
    from d2gc.cli.compile_command import KNOWN_FORMATS
    from d2gc.pattern.emit import EMITTERS
    assert tuple(EMITTERS) == KNOWN_FORMATS
