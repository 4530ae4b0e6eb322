"""bench/lora_eval.py on the model-free baseline: the projector's held-out set, its figures, the
compile check, and a usage error for a model it does not know."""

from __future__ import annotations

import json

import pytest

import lora_eval  # bench/ is on sys.path (tests/conftest.py)


def test_the_lookup_baseline_is_scored_on_the_held_out_designs(tmp_path, capsys):
    out = tmp_path / "report.json"
    assert lora_eval.main(["--models", "lookup", "--n", "2", "--compile-n", "1", "--out", str(out)]) == 0
    report = json.loads(out.read_text())
    held = report["held_out"]
    assert held["designs"] == 2 and len(held["examples"]) == 2
    figures = held["lookup"]
    assert figures["n"] == 2 and 0 <= figures["overall"]["type"]["rate"] <= 1
    assert figures["compile"]["n"] == 1 and figures["compile"]["after_repair"] >= figures["compile"]["first"]
    assert json.loads(capsys.readouterr().out)["lookup"]["type"] == figures["overall"]["type"]


def test_an_unknown_model_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as caught:
        lora_eval.main(["--models", "lookup,gpt"])
    assert caught.value.code == 2 and "unknown models gpt" in capsys.readouterr().err


def test_a_flow_model_with_projector_takes_its_answers_through_the_projector():
    """``NAME+projector``: the flow's label answers made exact by the projector, as ``d2gc design``
    does for a language model's answers; the plain flow keeps the labels' own values."""
    for name in ("torch", "tokenizers", "safetensors"):  # the projector's (the agents extra)
        pytest.importorskip(name)
    from argparse import Namespace

    from d2gc.agents.flow import Brief, Session, run_flow
    from d2gc.agents.vocabulary import vocabulary

    args = Namespace(threads=1, device="cpu", adapter=None, projector_weights=None)
    text = "a knee-length pencil skirt with a wide waistband"
    combined, plain = lora_eval.build("lookup+projector", args), lora_eval.build("lookup", args)
    flow = run_flow(Session(plain.backend), Brief(text), vocabulary())
    answers = {p: label for p, label in flow.labels.items() if flow.sources.get(p) == "answer"}
    assert answers, "the lookup flow answers some questions"
    refined = combined.values(text, vocabulary())
    assert refined == combined.projector.values_from_answers(text, answers, None)
    assert plain.values(text, vocabulary()) == dict(flow.values)
    assert refined["meta.bottom"] == flow.values["meta.bottom"] == "PencilSkirt"
