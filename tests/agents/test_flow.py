"""The question flow, the answer schema and the repair loop, with scripted models."""

from __future__ import annotations

import json

import pytest

from d2gc.agents.backends.base import Request
from d2gc.agents.backends.scripted import ScriptedBackend
from d2gc.agents.designer import design_from_brief, design_yaml
from d2gc.agents.flow import MAX_REASKS, Brief, Session, parse_reply, run_flow
from d2gc.agents.questions import answer_schema, check_answers, label_map
from d2gc.agents.repair_loop import error_feedback, repair, suggestions_of, verified_changes
from d2gc.agents.vocabulary import switches, vocabulary
from d2gc.agents.backends.base import Reply
from d2gc.diagnostics.codes import registry

VOCAB = vocabulary()


def answering(wanted: dict, *, log: list | None = None):
    """A model that answers each question asked from ``wanted`` (``unsure`` otherwise)."""
    def respond(request: Request):
        if log is not None:
            log.append(request)
        return {path: wanted.get(path, "unsure") for path in request.schema["properties"]}
    return ScriptedBackend([], respond)


def test_the_schema_is_strict_and_lists_every_label_plus_unsure():
    schema = answer_schema(["sleeve.length", "meta.upper"], VOCAB)
    assert schema["required"] == ["sleeve.length", "meta.upper"] and schema["additionalProperties"] is False
    assert schema["properties"]["sleeve.length"]["enum"] == [*VOCAB["sleeve.length"].names, "unsure"]
    assert label_map(VOCAB)["sleeve.length"]["three-quarter"] == 0.7


def test_answers_are_checked_against_the_labels():
    checked = check_answers({"sleeve.length": "three-quarter", "meta.upper": 0.15}, ["sleeve.length", "meta.upper",
                                                                                   "meta.bottom"], VOCAB)
    assert checked.valid == {"sleeve.length": "three-quarter"}
    assert checked.problems["meta.bottom"] == "missing"
    assert "0.15 is not one of" in checked.problems["meta.upper"]


@pytest.mark.parametrize("text, value", [
    ('{"a": "b"}', {"a": "b"}),
    ('Sure! Here you go: {"a": "b"} hope that helps', {"a": "b"}),
    ("no json here", None),
])
def test_a_reply_is_read_as_json_even_with_words_around_it(text, value):
    assert parse_reply(Reply(text)) == value


def test_stage_one_asks_the_switches_and_stage_two_only_what_the_garment_reads():
    log: list[Request] = []
    backend = answering({"meta.bottom": "pencil-skirt", "meta.wb": "straight", "pencil-skirt.length": "knee"}, log=log)
    flow = run_flow(Session(backend), Brief("a knee-length pencil skirt"), VOCAB)
    assert flow.stages[0] == switches()
    assert set(flow.stages[1]) == {"waistband.waist", "waistband.width", *[
        p for p in VOCAB if p.startswith("pencil-skirt.")]}
    assert list(log[0].schema["properties"]) == list(switches())
    assert flow.values["pencil-skirt.length"] == 0.45 and flow.values["meta.bottom"] == "PencilSkirt"
    assert flow.sources["pencil-skirt.length"] == "answer" and flow.sources["pencil-skirt.flare"] == "unsure"
    assert len(flow.stages) == 2 and flow.reasks == 0


def test_a_choice_that_opens_parameters_gets_another_stage():
    backend = answering({"meta.upper": "shirt", "sleeve.sleeveless": "sleeveless",
                         "sleeve.armhole_shape": "angled", "collar.f_collar": "free-curve"})
    flow = run_flow(Session(backend), Brief("a sleeveless top"), VOCAB)
    assert "sleeve.smoothing_coeff" in flow.stages[2] and "collar.f_bezier_x" in flow.stages[2]
    assert all("sleeve.length" not in stage for stage in flow.stages)  # sleeveless: never asked


def test_missing_and_invalid_answers_are_reasked_at_most_twice_then_defaulted():
    calls: list[Request] = []

    def respond(request: Request):
        calls.append(request)
        if request.schema_name == "stage1" and len([c for c in calls if c.schema_name == "stage1"]) == 1:
            return {"meta.upper": "shirt", "meta.bottom": "trousers"}  # a wrong label, and six left out
        if request.schema_name == "stage1":
            return {p: "unsure" for p in request.schema["properties"] if p != "meta.bottom"} | {"meta.bottom": "pants"}
        return {}  # never answers the details

    session = Session(ScriptedBackend([], respond))
    flow = run_flow(session, Brief("a shirt and trousers"), VOCAB)
    stage1 = [c for c in calls if c.schema_name == "stage1"]
    assert len(stage1) == 2 and "meta.bottom" in stage1[1].schema["properties"]
    assert "meta.upper" not in stage1[1].schema["properties"]  # a valid answer is not asked again
    assert '"trousers" is not one of' in stage1[1].messages[-1].content
    assert flow.values["meta.bottom"] == "Pants" and flow.values["meta.upper"] == "Shirt"
    stage2 = [c for c in calls if c.schema_name == "stage2"]
    assert len(stage2) == 1 + MAX_REASKS  # asked, then re-asked twice: no more
    assert all(flow.sources[p] == "default" for p in flow.stages[1])
    assert all(flow.values[p] == VOCAB[p].default for p in flow.stages[1])  # defaults, never random
    codes = [d.code for d in flow.diagnostics]
    assert "agent-answer-invalid" in codes and "agent-answer-defaulted" in codes
    assert set(codes) <= set(registry())


def test_a_backend_without_images_gets_the_words_alone():
    from d2gc.agents.backends.base import Image

    log: list[Request] = []
    backend = answering({"meta.bottom": "pants"}, log=log)
    backend.accepts_images = False
    run_flow(Session(backend), Brief("pants", (Image(b"png"),)), VOCAB)
    assert all(not m.images for r in log for m in r.messages)


# --- the repair loop ---------------------------------------------------------------------------------

TOO_LONG = {"meta.upper": "shirt", "meta.bottom": "pants", "sleeve.sleeveless": "sleeves",
            "shirt.length": "long", "pants.length": "full", "sleeve.length": "long"}


def test_the_diagnostics_go_back_to_the_model_and_its_repair_is_compiled():
    log: list[Request] = []

    def respond(request: Request):
        log.append(request)
        props = request.schema["properties"]
        if request.schema_name == "repair1":
            return {p: ("waist" if p == "shirt.length" else "unsure") for p in props}
        if request.schema_name == "stage2" and sum(r.schema_name == "stage2" for r in log) == 1:
            # out of range and incomplete: pants.length as a number, the sleeve group left out
            return {p: TOO_LONG.get(p, "unsure") for p in props if not p.startswith("sleeve.")} | \
                {"pants.length": 0.15}
        return {p: TOO_LONG.get(p, "unsure") for p in props}

    run = design_from_brief(ScriptedBackend([], respond), Brief("a long tunic over full-length trousers"), seed=4)
    assert run.ok
    assert 1 <= run.flow.reasks <= 2 and run.repair.model_rounds == 1 and run.repair.applied == []
    reask = next(r for r in log if r.schema_name == "stage2" and "missing" in r.messages[-1].content)
    assert "pants.length: 0.15 is not one of" in reask.messages[-1].content
    assert "sleeve.length" in reask.schema["properties"] and "pants.width" not in reask.schema["properties"]
    assert run.document["design"]["shirt"]["length"] == VOCAB["shirt.length"].label("waist").value
    repair_request = next(r for r in log if r.schema_name == "repair1")
    said = repair_request.messages[-1].content
    assert "garment-too-long" in said and '"param": "shirt.length"' in said and "/design/shirt/length" in said
    transcript = [json.loads(line) for line in run.transcript.to_jsonl().decode().splitlines()]
    compile_event = next(r for r in transcript if r.get("step") == "compile")
    assert compile_event["ok"] is False and compile_event["errors"][0]["code"] == "garment-too-long"
    shown = next(r for r in transcript if r.get("step") == "repair1" and r["kind"] == "exchange")
    assert "garment-too-long" in shown["request"]["messages"][-1]["content"]


def test_a_repair_request_carries_the_failing_parameters_values_as_data():
    log: list[Request] = []
    run = design_from_brief(answering(TOO_LONG, log=log), Brief("a long tunic over full-length trousers"))
    repairs = [r for r in log if r.schema_name.startswith("repair")]
    assert repairs and all(r.current_values is None for r in log if r not in repairs)
    first = repairs[0]
    assert set(first.current_values) == set(first.schema["properties"]) >= {"shirt.length"}
    assert first.current_values["shirt.length"] == VOCAB["shirt.length"].label("long").value
    # a language model reads them in the prompt's words
    long = VOCAB["shirt.length"].label("long").value
    assert f"- shirt.length: {long!r} (nearest option: long)" in first.messages[-1].content
    records = [json.loads(line) for line in run.transcript.to_jsonl().decode().splitlines()]
    exchanges = [r for r in records if r["kind"] == "exchange"]
    carrying = ["current_values" in r["request"] for r in exchanges]
    assert carrying == [r["step"].startswith("repair") for r in exchanges]
    assert all(r["request"]["description"] == "a long tunic over full-length trousers" for r in exchanges)
    shown = next(r for r in exchanges if r["step"] == "repair1")
    assert shown["request"]["current_values"] == first.current_values


def test_a_model_that_cannot_repair_is_followed_by_the_verified_suggestions():
    backend = answering(TOO_LONG)  # answers the repair questions "unsure": it changes nothing
    run = design_from_brief(backend, Brief("a long tunic over full-length trousers"))
    assert run.ok and run.repair.model_rounds == 2
    assert run.repair.applied and run.repair.applied[0]["param"] == "shirt.length"
    assert run.repair.applied[0]["from"] == VOCAB["shirt.length"].label("long").value


def test_verified_changes_take_each_errors_first_suggestion():
    import d2gc

    result = d2gc.compile({"design": {"meta": {"upper": "Shirt", "bottom": "Pants"},
                                      "shirt": {"length": 3.3}, "pants": {"length": 0.9}}})
    feedback = error_feedback(result.diagnostics)
    assert feedback[0]["code"] == "garment-too-long" and "shirt.length" in feedback[0]["params"]
    first = suggestions_of(result.errors[0])[0]
    assert verified_changes(result.diagnostics) == {first["param"]: first["value"]}
    built = d2gc.compile({"design": {"meta": {"upper": "Shirt", "bottom": "Pants"},
                                     "shirt": {"length": first["value"]}, "pants": {"length": 0.9}}})
    assert built.ok


def test_the_same_brief_seed_and_replies_give_the_same_bytes():
    outputs = []
    for _ in range(2):
        run = design_from_brief(answering(TOO_LONG), Brief("a long tunic over full-length trousers"), seed=9)
        outputs.append((design_yaml(run.document, "header"), run.transcript.to_jsonl()))
    assert outputs[0] == outputs[1]
    assert b'"seed": 9' in outputs[0][1]


def test_the_repair_loop_stops_when_no_error_names_a_parameter():
    class Result:
        ok = False
        diagnostics: list = []
    session = Session(answering({}))
    outcome = repair(session, Brief("x"), {p: v.default for p, v in VOCAB.items()}, VOCAB,
                     compile=lambda values: Result())
    assert outcome.model_rounds == 0 and outcome.applied == [] and not session.transcript.exchanges()


def test_the_design_file_holds_only_what_the_garment_reads():
    from d2gc.agents.repair_loop import design_document

    backend = answering({"meta.upper": "shirt", "pants.cuff.type": "band", "sleeve.sleeveless": "sleeves",
                         "sleeve.length": "long"})
    run = design_from_brief(backend, Brief("a long-sleeved shirt"))
    assert run.flow.values["pants.cuff.type"] == "CuffBand"  # answered in stage 1, but no pants
    assert "pants" not in run.document["design"] and run.document["design"]["sleeve"]["length"] == 1.0
    assert not [d for d in run.result.diagnostics if d.code == "param-inactive"]
    kept = design_document(run.flow.values, keep=["pants.cuff.type"])
    assert kept["design"]["pants"] == {"cuff": {"type": "CuffBand"}}


def test_a_garment_chosen_in_the_repair_gets_its_questions_asked():
    log: list[Request] = []

    def respond(request: Request):
        log.append(request)
        props = request.schema["properties"]
        if request.schema_name == "stage1":
            return {p: "none" if p.startswith("meta.") else "unsure" for p in props}  # an empty design
        if request.schema_name == "repair1":
            return {p: "pencil-skirt" if p == "meta.bottom" else "unsure" for p in props}
        return {p: "knee" if p == "pencil-skirt.length" else "unsure" for p in props}

    run = design_from_brief(ScriptedBackend([], respond), Brief("a knee-length pencil skirt"))
    assert run.ok and run.repair.model_rounds == 1
    assert [r.schema_name for r in log] == ["stage1", "repair1", "stage2"]
    assert "pencil-skirt.length" in log[-1].schema["properties"]
    assert "meta.bottom: pencil-skirt" in log[-1].messages[1].content  # what the repair settled is known
    assert run.flow.sources["meta.bottom"] == "repair" and run.flow.sources["pencil-skirt.length"] == "answer"
    assert run.document["design"]["pencil-skirt"]["length"] == 0.45


def test_an_error_no_suggestion_mends_is_mended_by_the_named_parameters_defaults():
    from d2gc.agents.backends import get_backend
    from d2gc.agents.flow import Brief, Session
    from d2gc.agents.repair_loop import compile_values, repair
    from d2gc.agents.vocabulary import vocabulary
    from d2gc.inputs.params import defaults

    values = {**defaults(), "meta.bottom": "Pants", "pants.length": 0.2, "pants.cuff.type": "CuffBand"}
    assert not compile_values(values).ok
    session = Session(get_backend("lookup", {}))
    outcome = repair(session, Brief(""), values, vocabulary(), max_model_rounds=0)
    assert outcome.ok
    assert outcome.values["pants.length"] == defaults()["pants.length"]
    assert outcome.values["pants.cuff.type"] == "CuffBand"  # not named by the error: kept
    steps = [r for r in session.transcript.records if r.get("step") == "defaults"]
    assert steps and steps[0]["changes"] == {"pants.length": defaults()["pants.length"]}


def test_defaults_that_do_not_build_either_are_not_applied():
    from d2gc.agents.backends import get_backend
    from d2gc.agents.flow import Brief, Session
    from d2gc.agents.repair_loop import compile_values, repair
    from d2gc.agents.vocabulary import vocabulary
    from d2gc.inputs.params import defaults

    broken = {"pants.length": 0.2, "pants.cuff.type": "CuffBand"}
    values = {**defaults(), "meta.bottom": "Pants", **broken}
    session = Session(get_backend("lookup", {}))
    outcome = repair(session, Brief(""), values, vocabulary(), max_model_rounds=0,
                     compile=lambda v: compile_values({**v, **broken}))
    assert not outcome.ok
    assert outcome.values["pants.length"] == 0.2
    assert not [r for r in session.transcript.records if r.get("step") == "defaults"]
