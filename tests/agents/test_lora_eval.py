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
