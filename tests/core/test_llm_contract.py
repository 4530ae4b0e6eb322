"""The strict LLM profile works as is with a grammar-constrained decoder (llguidance)."""

import json

import pytest
from llm_support import ByteTokenizer  # tests/ is on sys.path (conftest.py)

from d2gc.inputs.design import default_design
from d2gc.inputs.schema import design_schema

llguidance = pytest.importorskip("llguidance")


@pytest.fixture(scope="module")
def matcher_factory():
    tokenizer = llguidance.LLTokenizer(llguidance.TokenizerWrapper(ByteTokenizer()))
    grammar = llguidance.grammar_from("json_schema", json.dumps(design_schema("llm")))
    is_error, warnings = llguidance.LLMatcher.validate_grammar_with_warnings(grammar)
    assert not is_error and warnings == []
    return lambda: llguidance.LLMatcher(tokenizer, grammar)


def test_full_design_is_accepted(matcher_factory):
    matcher = matcher_factory()
    text = json.dumps(default_design().to_plain())
    assert matcher.consume_tokens(list(text.encode()))
    assert not matcher.is_error() and matcher.is_accepting()


@pytest.mark.parametrize("bad", [
    {"design": {"meta": {"upper": "Dress"}}},
    {"design": {"meta": {"upper": None, "wb": None, "bottom": None, "colour": 1}}},
])
def test_invalid_designs_cannot_be_decoded(matcher_factory, bad):
    matcher = matcher_factory()
    accepted = matcher.consume_tokens(list(json.dumps(bad).encode()))
    assert not accepted or matcher.is_error() or not matcher.is_accepting()
