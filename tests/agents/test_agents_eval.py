"""The agents' benchmark: the prompt set is well formed and the measures are what they say."""

from __future__ import annotations

import pytest

import agents_eval  # bench/ is on sys.path (tests/conftest.py)
from d2gc.inputs.params import BY_PATH

SETS = [agents_eval.PROMPTS, agents_eval.PROMPTS.with_name("agents-paraphrased.yaml")]


def test_the_prompt_set_has_thirty_prompts_of_every_kind():
    prompts = agents_eval.load_prompts()
    assert len(prompts) == 30 and len({p["id"] for p in prompts}) == 30
    assert {p["kind"] for p in prompts} == {"top", "pants", "skirt", "dress", "hood"}


@pytest.mark.parametrize("path", SETS, ids=lambda p: p.name)
def test_every_predicate_names_a_parameter_and_parses(path):
    for prompt in agents_eval.load_prompts(path):
        assert prompt["expect"], prompt["id"]
        for param, predicate in prompt["expect"].items():
            assert param in BY_PATH, (prompt["id"], param)
            agents_eval.holds(predicate, BY_PATH[param].default)  # raises on a malformed predicate


@pytest.mark.parametrize("predicate, value, expected", [
    ("== Shirt", "Shirt", True), ("== null", None, True), ("!= null", "CuffBand", True),
    ("== false", 0, False),  # a bool is not a number here
    (">= 0.9", 0.9, True), ("< 1.0", 1.0, False), ("<= 0.35", "short", False),
    ("in [0.7]", 0.7, True), ("in [Shirt, FittedShirt]", None, False),
])
def test_predicates(predicate, value, expected):
    assert agents_eval.holds(predicate, value) is expected


def test_a_run_measures_schema_validity_compiles_repairs_and_attributes():
    prompts = agents_eval.load_prompts()[:3]
    rows = [agents_eval.run_prompt(agents_eval.make_backend("lookup", {}), p, 0) for p in prompts]
    report = agents_eval.summary("lookup", rows, 0)
    assert report["prompts"] == 3 and report["schema_valid_rate"] == 1.0
    assert all(r["replies"] >= 2 for r in rows)  # stage 1 and at least one detail stage
    floor = agents_eval.summary("unsure", [agents_eval.run_prompt(agents_eval.make_backend("unsure", {}),
                                                                  prompts[0], 0)], 0)
    assert floor["compile_rate"] == 0.0 and floor["mean_model_repair_rounds"] == 2.0  # design-empty, asked twice
