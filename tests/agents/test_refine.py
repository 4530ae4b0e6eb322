"""The comparison loop with the scripted backend: edits applied, the best-so-far kept, the stops."""

import hashlib
import json

import pytest

from d2gc.agents.backends.base import Image
from d2gc.agents.backends.scripted import ScriptedBackend, load_script
from d2gc.agents.flow import Brief
from d2gc.agents.refine import Rendering, default_render, edit_schema, editable_parameters, flat_picture, refine
from d2gc.agents.transcript import Transcript
from d2gc.agents.vocabulary import as_design, vocabulary

SKIRT = as_design({"design": {"meta": {"bottom": "PencilSkirt", "wb": "FittedWB"}, "pencil-skirt": {"length": 0.2}}})
BRIEF = Brief("a knee-length straight pencil skirt", (Image(b"designer's sketch"),))


class FakeRender:
    """Renders without a drape: one picture naming the skirt's length; designs longer than
    ``breaks_above`` do not compile."""

    def __init__(self, breaks_above: float = 9.0):
        self.breaks_above = breaks_above
        self.seen: list[float] = []

    def __call__(self, design):
        length = design["pencil-skirt.length"]
        self.seen.append(length)
        compiles = length <= self.breaks_above
        return Rendering((Image(f"skirt {length}".encode()),), "a test picture", compiles, True if compiles else None)


def backend(*replies, accepts_images=True):
    entries = load_script([{"schema_name": "refine", "times": 1, "reply": {"value": r}} for r in replies])
    scripted = ScriptedBackend(entries)
    scripted.accepts_images = accepts_images
    return scripted


def edit(param, label):
    return {"param": param, "label": label}


def test_edits_are_applied_and_the_loop_stops_when_nothing_changes():
    model = backend({"match": 3, "edits": [edit("pencil-skirt.length", "knee")]},
                    {"match": 8, "edits": []})
    render, transcript = FakeRender(), Transcript()
    result = refine(SKIRT, model, rounds=3, brief=BRIEF, render=render, transcript=transcript)
    assert render.seen == [0.2, 0.45]
    assert result.design["pencil-skirt.length"] == 0.45 and result.best.match == 8
    assert result.stopped == "the edits changed nothing"
    exchanges = transcript.exchanges()
    assert len(exchanges) == 2
    # the designer's picture first, then the garment's; the design shown as labels
    shown = [i["sha256"] for i in exchanges[1]["request"]["messages"][1]["images"]]
    assert shown == [hashlib.sha256(b"designer's sketch").hexdigest(), hashlib.sha256(b"skirt 0.45").hexdigest()]
    assert "- pencil-skirt.length: knee" in exchanges[1]["request"]["messages"][1]["content"]


def test_the_best_so_far_is_kept_when_a_later_round_is_judged_worse():
    model = backend({"match": 6, "edits": [edit("pencil-skirt.length", "ankle")]},
                    {"match": 2, "edits": [edit("pencil-skirt.length", "midi")]},
                    {"match": 4, "edits": []})
    result = refine(SKIRT, model, rounds=2, brief=BRIEF, render=FakeRender())
    assert result.design["pencil-skirt.length"] == 0.2 and result.best.match == 6
    assert [r.candidate.match for r in result.rounds] == [6, 2, 4]
    assert result.stopped == "2 round(s) done"  # the last edited design judged once more, its edits not taken


def test_an_edit_that_breaks_the_compile_stops_the_loop_and_is_never_best():
    model = backend({"match": 1, "edits": [edit("pencil-skirt.length", "ankle")]},
                    {"match": 10, "edits": [edit("pencil-skirt.length", "knee")]})
    result = refine(SKIRT, model, rounds=3, brief=BRIEF, render=FakeRender(breaks_above=0.5))
    assert result.stopped == "an edited design did not compile"
    assert result.design["pencil-skirt.length"] == 0.2  # match 10 of a design that does not compile loses


def test_edits_outside_the_vocabulary_or_of_switches_are_dropped_and_reported():
    model = backend({"match": 5, "edits": [edit("meta.bottom", "pants"), edit("pencil-skirt.length", "floor"),
                                           edit("sleeve.length", "long"), {"label": "knee"}]})
    result = refine(SKIRT, model, rounds=2, render=FakeRender())
    assert result.stopped == "the edits changed nothing" and len(result.rounds) == 1
    assert [d.code for d in result.diagnostics] == ["agent-answer-invalid"] * 4


def test_a_backend_without_images_gets_the_words_alone():
    model = backend({"match": 7, "edits": []}, accepts_images=False)
    transcript = Transcript()
    refine(SKIRT, model, rounds=1, brief=BRIEF, render=FakeRender(), transcript=transcript)
    assert all(m["images"] == [] for m in transcript.exchanges()[0]["request"]["messages"])


def test_the_edit_schema_allows_only_labels_of_editable_parameters():
    jsonschema = pytest.importorskip("jsonschema")
    paths = editable_parameters(SKIRT)
    assert "meta.bottom" not in paths and "pencil-skirt.length" in paths and "sleeve.length" not in paths
    schema = edit_schema(paths, vocabulary())
    jsonschema.validate({"match": 4, "edits": [edit("pencil-skirt.length", "knee")]}, schema)
    for bad in ({"match": 4, "edits": [edit("pencil-skirt.length", "floor")]},
                {"match": 11, "edits": []}, {"match": 4, "edits": [edit("sleeve.length", "long")]}):
        with pytest.raises(jsonschema.ValidationError):
            jsonschema.validate(bad, schema)


def test_the_edit_schema_is_decodable_by_llguidance():
    llguidance = pytest.importorskip("llguidance")
    grammar = llguidance.LLMatcher.grammar_from_json_schema(json.dumps(edit_schema(editable_parameters(SKIRT),
                                                                                   vocabulary())))
    is_error, messages = llguidance.LLMatcher.validate_grammar_with_warnings(grammar)
    assert not is_error, messages


def test_the_flat_picture_is_a_png_of_the_pieces():
    pytest.importorskip("PIL")
    import d2gc

    picture = flat_picture(d2gc.compile(SKIRT.to_plain()).pattern.ir)
    assert picture.media_type == "image/png" and picture.data.startswith(b"\x89PNG")


def test_a_design_that_does_not_compile_renders_without_pictures():
    neckline_too_deep = as_design({"design": {"meta": {"upper": "Shirt"}, "collar": {"fc_depth": 2, "bc_depth": 2}}})
    rendering = default_render()(neckline_too_deep)
    assert rendering.images == () and not rendering.compiles
    assert "pattern-self-intersection" in rendering.errors


def test_d2gc_design_refine_writes_the_refined_design_and_its_exchanges(cli, tmp_path, monkeypatch):
    import d2gc.agents.refine as refine_module
    import yaml

    monkeypatch.setattr(refine_module, "default_render", lambda body=None: FakeRender())
    stage1 = {p: "unsure" for p in refine_module.switches()}
    stage1.update({"meta.bottom": "pencil-skirt", "meta.wb": "straight"})
    stage2 = {p: "unsure" for p in ("waistband.waist", "waistband.width", *[
        p for p in vocabulary() if p.startswith("pencil-skirt.")])}
    stage2["pencil-skirt.length"] = "mini"
    script = [{"schema_name": "stage1", "reply": {"value": stage1}},
              {"schema_name": "stage2", "reply": {"value": stage2}},
              {"schema_name": "refine", "times": 1,
               "reply": {"value": {"match": 3, "edits": [edit("pencil-skirt.length", "knee")]}}},
              {"schema_name": "refine", "times": 1, "reply": {"value": {"match": 9, "edits": []}}}]
    (tmp_path / "script.json").write_text(json.dumps(script))
    out = tmp_path / "skirt.yaml"
    result = cli("design", "a knee-length pencil skirt", "--backend", "scripted", "--script",
                 str(tmp_path / "script.json"), "--refine", "2", "-o", str(out))
    assert result.code == 0, result.err
    assert yaml.safe_load(out.read_text())["design"]["pencil-skirt"]["length"] == 0.45
    records = [json.loads(line) for line in (tmp_path / "skirt.transcript.jsonl").read_text().splitlines()]
    assert [r["step"] for r in records if r["kind"] == "exchange"][-2:] == ["refine0", "refine1"]
    judged = [(r["round"], r["match"], r["edits"]) for r in records if r["kind"] == "event" and r["step"] == "refine"]
    assert judged == [(0, 3, {"pencil-skirt.length": "knee"}), (1, 9, {})]
    import d2gc  # the pattern written is the refined design's

    assert (tmp_path / "skirt_specification.json").read_bytes() == d2gc.compile(out).pattern.to_json()
