"""``d2gc design`` and ``d2gc edit`` end to end, with the scripted and lookup backends."""

from __future__ import annotations

import io
import json
from argparse import Namespace
from pathlib import Path

import pytest
import yaml

import d2gc
from d2gc.cli.app import Streams
from d2gc.cli.design_command import _backend

STAGE1 = {"meta.upper": "none", "meta.wb": "straight", "meta.bottom": "pencil-skirt", "left.enable_asym": "symmetric",
          "shirt.strapless": "unsure", "sleeve.sleeveless": "unsure", "collar.component.style": "none",
          "sleeve.cuff.type": "none", "pants.cuff.type": "none"}
SCRIPT = [
    {"schema_name": "stage1", "reply": {"value": STAGE1}},
    {"schema_name": "stage2", "reply": {"value": {"pencil-skirt.length": "knee", "waistband.width": "wide"}}},
    {"contains": "These answers were missing", "reply": {"value": {}}},
]
PROMPT = "a knee-length pencil skirt with a fitted waistband"
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def script(tmp_path):
    path = tmp_path / "script.yaml"
    path.write_text(yaml.safe_dump(SCRIPT), encoding="utf-8")
    return path


def design(cli, script, out, *extra):
    return cli("design", PROMPT, "--backend", "scripted", "--script", str(script), "--seed", "5", "-o", str(out), *extra)


def test_design_writes_the_design_the_pattern_and_the_transcript(cli, script, tmp_path):
    out = tmp_path / "out" / "skirt.yaml"
    result = design(cli, script, out)
    assert result.code == 0, result.err
    assert "backend: scripted" in result.err and f"pattern: {tmp_path / 'out' / 'skirt_pattern.svg'}" in result.err
    assert "agent-answer-defaulted" in result.out  # the defaults are reported
    written = yaml.safe_load(out.read_text(encoding="utf-8"))
    assert written["design"]["meta"] == {"upper": None, "wb": "StraightWB", "bottom": "PencilSkirt"}
    assert written["design"]["pencil-skirt"]["length"] == 0.45
    assert out.read_text(encoding="utf-8").startswith("# d2gc design (backend scripted, seed 5): " + PROMPT)
    assert d2gc.compile(str(out)).ok
    spec = json.loads((tmp_path / "out" / "skirt_specification.json").read_text(encoding="utf-8"))
    assert spec["pattern"]["panels"]
    records = [json.loads(line) for line in (tmp_path / "out" / "skirt.transcript.jsonl").read_text().splitlines()]
    exchanges = [r for r in records if r["kind"] == "exchange"]
    assert [r["step"] for r in exchanges] == ["stage1", "stage2", "stage2.reask1", "stage2.reask2"]
    assert all(r["request"]["seed"] == 5 for r in exchanges)


def test_the_same_input_seed_and_replies_give_the_same_bytes(cli, script, tmp_path):
    outputs = []
    for name in ("a", "b"):
        out = tmp_path / name / "skirt.yaml"
        assert design(cli, script, out).code == 0
        outputs.append([(out.parent / f).read_bytes() for f in ("skirt.yaml", "skirt.transcript.jsonl",
                                                                 "skirt_specification.json", "skirt_pattern.svg")])
    assert outputs[0] == outputs[1]


def test_a_design_that_cannot_be_built_exits_1_and_writes_no_pattern(cli, tmp_path):
    empty = {p: "none" if p.startswith("meta.") else "unsure" for p in STAGE1}
    script = tmp_path / "empty.json"
    script.write_text(json.dumps([{"schema_name": "stage1", "reply": {"value": empty}},
                                  {"contains": "does not build", "reply": {"value": {}}},
                                  {"contains": "These answers were missing", "reply": {"value": {}}}]))
    out = tmp_path / "nothing.yaml"
    result = cli("design", "nothing at all", "--backend", "scripted", "--script", str(script), "-o", str(out))
    assert result.code == 1
    assert "design-empty" in result.out and "pattern: not written" in result.err
    assert out.exists() and not (tmp_path / "nothing_pattern.svg").exists()
    transcript = (tmp_path / "nothing.transcript.jsonl").read_text()
    assert "design-empty" in transcript  # the diagnostics the model was given


def test_an_unexpected_request_is_an_error_and_the_transcript_is_kept(cli, tmp_path):
    script = tmp_path / "short.json"
    script.write_text(json.dumps([{"schema_name": "stage1", "reply": {"value": STAGE1}}]))
    out = tmp_path / "skirt.yaml"
    result = cli("design", PROMPT, "--backend", "scripted", "--script", str(script), "-o", str(out))
    assert result.code == 2 and "agent-script-unexpected-request" in result.err
    assert not out.exists()
    records = (tmp_path / "skirt.transcript.jsonl").read_text().splitlines()
    assert json.loads(records[-1])["error"]["code"] == "agent-script-unexpected-request"


def test_usage_errors_exit_2(cli, tmp_path):
    out = str(tmp_path / "x.yaml")
    assert cli("design", PROMPT, "--backend", "telepathy", "-o", out).code == 2
    assert cli("design", PROMPT, "--backend", "lookup", "--image", str(tmp_path / "missing.png"), "-o", out).code == 2
    assert cli("design", PROMPT, "--backend", "lookup", "--image", str(tmp_path / "notes.txt"), "-o", out).code == 2


def test_the_lookup_backend_designs_offline(cli, tmp_path):
    out = tmp_path / "hoodie.yaml"
    result = cli("design", "a hoodie with long sleeves", "--backend", "lookup", "-o", str(out))
    assert result.code == 0, result.out
    written = yaml.safe_load(out.read_text())["design"]
    assert written["meta"]["upper"] == "Shirt" and written["collar"]["component"]["style"] == "Hood2Panels"
    assert written["sleeve"]["sleeveless"] is False and written["sleeve"]["length"] == 1.0


def test_images_a_backend_cannot_see_are_reported_not_dropped_silently(cli, tmp_path):
    picture = tmp_path / "hoodie.png"
    picture.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 64)
    out = tmp_path / "hoodie.yaml"
    result = cli("design", "a hoodie with long sleeves", "--backend", "lookup", "--image", str(picture),
                 "-o", str(out))
    assert result.code == 0, result.out
    assert "agent-images-ignored" in result.out and "1 image(s) left out" in result.out


def test_the_default_ends_with_a_backend_that_needs_no_model():
    from d2gc.cli.design_command import DEFAULT_BACKENDS

    assert DEFAULT_BACKENDS[-1] == "lookup"


def test_the_default_backend_is_the_first_that_loads_and_says_so():
    err = io.StringIO()
    args = Namespace(backend=None, model=None, base_url=None, script=None)
    backend = _backend(args, Streams(io.StringIO(), err), default=("not-registered", "lookup"))
    assert backend.name == "lookup"
    assert err.getvalue() == "backend: lookup (default; skipped not-registered (not registered))\n"


def test_edit_changes_only_the_named_parameters_and_prints_the_diff(cli, tmp_path):
    source = tmp_path / "top.yaml"
    source.write_text("design:\n  meta: {upper: Shirt}\n  sleeve: {sleeveless: false, length: 0.25}\n  shirt: {width: 1.15}\n")
    out = tmp_path / "top2.yaml"
    result = cli("edit", str(source), "make the sleeves longer and add a hood", "-o", str(out))
    assert result.code == 0, result.out
    assert result.out.splitlines()[:2] == ["collar.component.style: null -> Hood2Panels (hood)",
                                           "sleeve.length: 0.25 -> 0.5 (elbow)"]
    before, after = d2gc.read_design(str(source))[0], d2gc.read_design(str(out))[0]
    changed = {p for p in before.values if before[p] != after[p]}
    assert changed == {"sleeve.length", "collar.component.style"} and after["shirt.width"] == 1.15


def test_edit_never_writes_over_its_input(cli, tmp_path):
    source = tmp_path / "top.yaml"
    text = "design:\n  meta: {upper: Shirt}\n"
    source.write_text(text)
    result = cli("edit", str(source), "add a hood", "-o", str(source))
    assert result.code == 2 and source.read_text() == text


def test_edit_of_a_missing_file_exits_2(cli, tmp_path):
    assert cli("edit", str(tmp_path / "nope.yaml"), "add a hood", "-o", str(tmp_path / "x.yaml")).code == 2


def test_refine_runs_the_comparison_loop_on_a_design_that_builds(cli, script, tmp_path, monkeypatch):
    import d2gc.agents.refine as refine_module

    calls = []

    class Refined:
        def __init__(self, design):
            self.design, self.diagnostics = design, ()
            self.compiled = d2gc.compile(design.to_plain())

    def fake_refine(design, backend, *, rounds, body=None, seed=None, transcript=None, brief=None, render=None):
        calls.append((rounds, seed, brief.text, transcript is not None))
        return Refined(design.with_values({"pencil-skirt.length": 0.6}))

    monkeypatch.setattr(refine_module, "refine", fake_refine)
    out = tmp_path / "skirt.yaml"
    assert design(cli, script, out, "--refine", "2").code == 0
    assert calls == [(2, 5, PROMPT, True)]
    assert yaml.safe_load(out.read_text())["design"]["pencil-skirt"]["length"] == 0.6
    assert cli("design", PROMPT, "--backend", "lookup", "--refine", "-1", "-o", str(out)).code == 2


def test_images_go_to_the_model_and_the_transcript_records_their_hash(cli, script, tmp_path):
    import hashlib

    picture = tmp_path / "sketch.png"
    picture.write_bytes(b"\x89PNG\r\n\x1a\n a sketch")
    out = tmp_path / "skirt.yaml"
    result = design(cli, script, out, "--image", str(picture), "--format", "json")
    assert result.code == 0
    report = json.loads(result.out)
    assert {d["code"] for f in report["files"] for d in f["diagnostics"]} >= {"agent-answer-defaulted"}
    first = json.loads((tmp_path / "skirt.transcript.jsonl").read_text().splitlines()[0])
    images = first["request"]["messages"][1]["images"]
    assert images == [{"sha256": hashlib.sha256(picture.read_bytes()).hexdigest(), "media_type": "image/png"}]
    assert picture.read_bytes() == b"\x89PNG\r\n\x1a\n a sketch"


def test_edit_reads_a_design_file_whatever_its_name(cli, tmp_path):
    source = tmp_path / "top.design"
    source.write_text("design:\n  meta: {upper: Shirt}\n  sleeve: {sleeveless: false}\n")
    out = tmp_path / "top2.design"
    result = cli("edit", str(source), "add a hood", "-o", str(out))
    assert result.code == 0, result.out
    assert d2gc.read_design(out)[0]["collar.component.style"] == "Hood2Panels"


def test_the_backend_help_names_every_registered_backend_and_the_defaults(cli):
    from d2gc.agents.backends import BACKENDS
    from d2gc.cli.design_command import DEFAULT_BACKENDS

    result = cli("design", "--help")
    assert result.code == 0
    text = " ".join(result.out.split())
    named = text.split("--backend BACKEND", 1)[1].split("(default:", 1)[0]
    assert {name for name in BACKENDS if f" {name}," in named or named.rstrip().endswith(f" {name}")} == set(BACKENDS)
    assert "(default: " + ", else ".join(
        f"{name} if it loads here" if i == 0 else name for i, name in enumerate(DEFAULT_BACKENDS)) + ")" in text


def test_a_design_made_without_a_seed_says_no_seed_in_its_header(cli, script, tmp_path):
    out = tmp_path / "out" / "skirt.yaml"
    result = cli("design", PROMPT, "--backend", "scripted", "--script", str(script), "-o", str(out))
    assert result.code == 0, result.err
    assert out.read_text(encoding="utf-8").startswith("# d2gc design (backend scripted): " + PROMPT)


NARROW = {"height": 160.0, "waist": 64.0, "hips": 90.0}
ALLOWANCE = {"seam": 1.5, "hem": 4.0, "edges": {"pant_f_l/0": 2.0}}


def test_edit_keeps_the_body_and_allowance_sections_and_edits_on_that_body(cli, tmp_path):
    """A design drafted for its own body stays drafted for it: the edited file has the source's
    ``body:`` and ``allowance:`` sections, the same values, and a label in cm ("wide") is the
    value it has on that body."""
    from d2gc.agents.vocabulary import vocabulary

    pants = yaml.safe_load((REPO / "examples" / "pants.yaml").read_text(encoding="utf-8"))
    source = tmp_path / "pants.yaml"
    source.write_text(yaml.safe_dump({**pants, "body": NARROW, "allowance": ALLOWANCE}), encoding="utf-8")
    text = source.read_text(encoding="utf-8")
    out = tmp_path / "edited" / "pants.yaml"
    result = cli("edit", str(source), "a wide waistband", "-o", str(out))
    assert result.code == 0, result.out + result.err
    assert source.read_text(encoding="utf-8") == text
    written = yaml.safe_load(out.read_text(encoding="utf-8"))
    assert written["body"] == NARROW and written["allowance"] == ALLOWANCE
    before, _ = d2gc.read_design(source)
    after, problems = d2gc.read_design(out)
    assert not [d for d in problems if d.is_error]
    assert after.body.measurements == before.body.measurements
    assert after.allowance == before.allowance
    wide = vocabulary(before.body)["waistband.width"].label("wide").value
    assert wide != vocabulary()["waistband.width"].label("wide").value  # the label is in cm: body-dependent
    assert after["waistband.width"] == wide
    edited = d2gc.compile(before.with_values({"waistband.width": wide})).pattern
    assert d2gc.compile(out).pattern.to_json() == edited.to_json()
    assert d2gc.compile(out).pattern.to_svg(markings=True) == edited.to_svg(markings=True)


def test_edit_checks_the_edited_design_on_the_source_s_body(cli, tmp_path):
    """The edit's compile is on the body section the file keeps: a rule that only that body
    triggers is reported."""
    body = yaml.safe_load((REPO / "examples" / "mean-body.yaml").read_text(encoding="utf-8"))["body"]
    source = tmp_path / "top.yaml"
    source.write_text(yaml.safe_dump({"design": {"meta": {"upper": "Shirt"},
                                                 "sleeve": {"sleeveless": False, "sleeve_angle": 25}},
                                      "body": {**body, "shoulder_incl": 30.0}}), encoding="utf-8")
    result = cli("edit", str(source), "add a hood", "-o", str(tmp_path / "top2.yaml"))
    assert result.code == 0, result.out + result.err
    assert "rule-sleeve-angle-below-shoulder" in result.out
    plain = cli("edit", str(source), "add a hood", "-o", str(tmp_path / "top3.yaml"), "--body",
                str(REPO / "examples" / "mean-body.yaml"))
    assert "rule-sleeve-angle-below-shoulder" in plain.out  # the design's own body goes before --body


def test_edit_of_a_design_without_sections_writes_none(cli, tmp_path):
    source = tmp_path / "top.yaml"
    source.write_text("design:\n  meta: {upper: Shirt}\n  sleeve: {sleeveless: false}\n")
    out = tmp_path / "top2.yaml"
    assert cli("edit", str(source), "add a hood", "-o", str(out)).code == 0
    assert set(yaml.safe_load(out.read_text(encoding="utf-8"))) == {"design"}


def test_a_design_made_for_a_body_keeps_that_body_in_its_file(cli, script, tmp_path):
    """``d2gc design --body``: the design file says which body it is drafted for, so that
    ``d2gc compile`` (and ``d2gc edit``) on it work on that body, as the pattern written beside it."""
    body = tmp_path / "me.yaml"
    body.write_text(yaml.safe_dump({"body": NARROW}), encoding="utf-8")
    out = tmp_path / "out" / "skirt.yaml"
    result = design(cli, script, out, "--body", str(body))
    assert result.code == 0, result.err
    assert yaml.safe_load(out.read_text(encoding="utf-8"))["body"] == NARROW
    beside = (tmp_path / "out" / "skirt_specification.json").read_bytes()
    assert d2gc.compile(out).pattern.to_json() == beside
    assert d2gc.compile(out, name="skirt").pattern.to_json() != d2gc.compile(
        {"design": yaml.safe_load(out.read_text(encoding="utf-8"))["design"]}, name="skirt").pattern.to_json()


def _wide_on(body) -> float:
    from d2gc.agents.vocabulary import vocabulary

    return vocabulary(body)["waistband.width"].label("wide").value


def test_edit_of_a_design_beside_a_body_file_edits_on_that_body_and_writes_it(cli, tmp_path):
    """GarmentCode's corpus layout: ``d2gc compile`` of the source uses the body.yaml beside it,
    so the edit is made on that body and the edited file, written elsewhere, carries it."""
    case = tmp_path / "case"
    case.mkdir()
    (case / "design.yaml").write_text((REPO / "examples" / "pants.yaml").read_text(encoding="utf-8"),
                                      encoding="utf-8")
    (case / "body.yaml").write_text(yaml.safe_dump({"body": NARROW}), encoding="utf-8")
    out = tmp_path / "elsewhere" / "pants.yaml"
    result = cli("edit", str(case / "design.yaml"), "a wide waistband", "-o", str(out))
    assert result.code == 0, result.out + result.err
    written = yaml.safe_load(out.read_text(encoding="utf-8"))
    assert written["body"] == NARROW
    source, _ = d2gc.read_design(case / "design.yaml")
    narrow = d2gc.read_body(case / "body.yaml")[0]
    assert written["design"]["waistband"]["width"] == _wide_on(narrow) != _wide_on(None)
    assert d2gc.compile(out).pattern.to_json() == \
        d2gc.compile(source.with_values({"waistband.width": _wide_on(narrow)})).pattern.to_json()


def test_edit_with_a_body_option_writes_that_body_into_the_edited_file(cli, tmp_path):
    """As ``d2gc design --body``: the file says which body it was edited for."""
    body = tmp_path / "me.yaml"
    body.write_text(yaml.safe_dump({"body": NARROW}), encoding="utf-8")
    out = tmp_path / "pants.yaml"
    result = cli("edit", str(REPO / "examples" / "pants.yaml"), "a wide waistband", "--body", str(body),
                 "-o", str(out))
    assert result.code == 0, result.out + result.err
    written = yaml.safe_load(out.read_text(encoding="utf-8"))
    assert written["body"] == NARROW
    assert written["design"]["waistband"]["width"] == _wide_on(d2gc.read_body(body)[0])


def test_edit_of_a_design_beside_a_broken_body_file_reports_it_and_writes_nothing(cli, tmp_path):
    case = tmp_path / "case"
    case.mkdir()
    (case / "design.yaml").write_text((REPO / "examples" / "pants.yaml").read_text(encoding="utf-8"),
                                      encoding="utf-8")
    (case / "body.yaml").write_text("body:\n  height: -5\n", encoding="utf-8")
    out = tmp_path / "pants.yaml"
    result = cli("edit", str(case / "design.yaml"), "a wide waistband", "-o", str(out))
    assert result.code == 1, result.out + result.err
    assert "body.yaml" in result.out and not out.exists()


def test_edit_never_writes_over_the_body_file_beside_its_source(cli, tmp_path):
    """The body.yaml beside the source is an input of the edit (it is edited on that body), so
    the edited design may not replace it: an I/O refusal, the body file as it was."""
    case = tmp_path / "case"
    case.mkdir()
    (case / "design.yaml").write_text((REPO / "examples" / "pants.yaml").read_text(encoding="utf-8"),
                                      encoding="utf-8")
    body = case / "body.yaml"
    body.write_text(yaml.safe_dump({"body": NARROW}), encoding="utf-8")
    text = body.read_text(encoding="utf-8")
    result = cli("edit", str(case / "design.yaml"), "a wide waistband", "-o", str(body))
    assert result.code == 2, result.out + result.err
    assert "body.yaml" in result.err
    assert body.read_text(encoding="utf-8") == text


@pytest.mark.parametrize("instruction", ["a wide waistband \x1b[0m", "a wide waistband\x01"])
def test_an_edit_whose_instruction_holds_what_yaml_refuses_writes_a_file_d2gc_reads(cli, tmp_path, instruction):
    """The instruction goes into the file's header comment: a control character (a terminal's
    colour code) is written escaped there, so that d2gc reads the file it wrote (no yaml-syntax
    error in its own output)."""
    out = tmp_path / "pants.yaml"
    result = cli("edit", str(REPO / "examples" / "pants.yaml"), instruction, "-o", str(out))
    assert result.code == 0, result.out + result.err
    header = out.read_bytes().decode("utf-8").splitlines()[0]
    assert header.startswith("# d2gc edit pants.yaml: a wide") and header.isprintable()
    design, problems = d2gc.read_design(out)
    assert design is not None and not [d for d in problems if d.is_error]
    assert design["waistband.width"] == _wide_on(None)


def test_an_edit_of_a_file_whose_name_is_not_utf8_writes_a_file_d2gc_reads(cli, tmp_path):
    import os

    source = tmp_path / os.fsdecode(b"pants-\xff.yaml")
    source.write_bytes((REPO / "examples" / "pants.yaml").read_bytes())
    out = tmp_path / "edited.yaml"
    result = cli("edit", str(source), "a wide waistband", "-o", str(out))
    assert result.code == 0, result.out + result.err
    assert out.read_bytes().decode("utf-8").startswith("# d2gc edit pants-\\udcff.yaml: a wide waistband\n")
    assert not [d for d in d2gc.read_design(out)[1] if d.is_error]


def test_a_prompt_or_instruction_that_is_not_utf8_is_a_usage_error(cli, script, tmp_path):
    """A command-line byte that is not UTF-8 (a lone surrogate in Python) can go into no model
    request, transcript or design file: exit 2 with the argument named, nothing written, never
    an internal error."""
    out = tmp_path / "skirt.yaml"
    made = cli("design", "a skirt \udcff", "--backend", "scripted",
               "--script", str(script), "-o", str(out))
    assert made.code == 2 and "PROMPT is not UTF-8 text" in made.err and not out.exists()
    edited = cli("edit", str(REPO / "examples" / "pants.yaml"), "a wide waistband \udcff", "-o", str(out))
    assert edited.code == 2 and "INSTRUCTION is not UTF-8 text" in edited.err and not out.exists()
