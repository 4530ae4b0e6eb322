"""The strict LLM profile works as is with a grammar-constrained decoder (llguidance)."""

import json

import pytest

from d2gc.inputs.design import default_design
from d2gc.inputs.schema import design_schema

llguidance = pytest.importorskip("llguidance")


class _ByteTokenizer:
    """One token per byte plus an end token: enough to drive the matcher without a model."""

    eos_token_id = 256
    bos_token_id = None
    tokens = [bytes([i]) for i in range(256)] + [b"<eos>"]
    special_token_ids = [256]

    def __call__(self, text):
        return list(text.encode() if isinstance(text, str) else text)


@pytest.fixture(scope="module")
def matcher_factory():
    tokenizer = llguidance.LLTokenizer(llguidance.TokenizerWrapper(_ByteTokenizer()))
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
