"""Which parameters a text or a diagnostic names: the shortcuts (a text without a dot or without
any parameter group's name and dot is not searched; numbers in ctx lists are not walked) find
what the full search finds, on texts made of parameter names, their program spellings, the
``design.`` prefix, other words and separators."""

from __future__ import annotations

from collections.abc import Mapping

from hypothesis import given, settings, strategies as st

from d2gc.diagnostics import Location, make
from d2gc.inputs import mentions
from d2gc.inputs.mentions import _FORMS, _MENTION, named_parameters

_piece = st.one_of(st.sampled_from(sorted(_FORMS)), st.sampled_from(["design.", "skirt", "meta", ".", "-", "_", " ",
                                                                     "x", "3.5", "/", "é", "waist"]),
                   st.text(max_size=4))
_text = st.lists(_piece, max_size=6).map("".join)


def _searched(text: str) -> list[str]:
    return [_FORMS[m.group(1)] for m in _MENTION.finditer(text)]


@settings(max_examples=500, deadline=None)
@given(_text)
def test_a_text_names_what_the_full_search_finds(text):
    assert mentions._mentions(text) == _searched(text)


def _every_string(value) -> list[str]:
    """Every text of a ctx value, walked in full (keys of mappings but ``candidates``)."""
    if isinstance(value, str):
        return [value]
    if isinstance(value, Mapping):
        return [s for key, inner in value.items() if key != "candidates" for s in [str(key), *_every_string(inner)]]
    if isinstance(value, (list, tuple, set, frozenset)):
        return [s for inner in value for s in _every_string(inner)]
    return []


_leaf = st.one_of(_text, st.floats(allow_nan=False), st.integers(), st.none(), st.booleans())
_ctx_value = st.recursive(_leaf, lambda inner: st.one_of(st.lists(inner, max_size=3), st.tuples(inner, inner),
                                                         st.dictionaries(_text, inner, max_size=2)), max_leaves=8)


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(["candidates", "value", "sides", "point", "param"]), _ctx_value,
                       max_size=4), _text)
def test_a_diagnostic_names_what_its_texts_name(ctx, message):
    d = make("pattern-self-intersection", message, Location(pointer="/design/meta/upper/v"), **ctx)
    assert list(mentions._ctx_strings(d.ctx)) == _every_string(d.ctx)
    expected = []
    for text in _every_string(d.ctx):
        expected += [_FORMS[text]] if text in _FORMS else _searched(text)
    expected += _searched(d.message) + ["meta.upper"]
    assert named_parameters(d) == tuple(dict.fromkeys(expected))
