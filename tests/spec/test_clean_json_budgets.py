"""The JSON fast path's budgets (d2gc.inputs.source._clean_json): a text over the depth or node
budget goes the long way (which reports it), exactly where the builder's budgets put the line."""

from __future__ import annotations

import json

from hypothesis import given, settings
from hypothesis import strategies as st

from d2gc.inputs import source


def _within_budgets(data) -> bool:
    """The budgets as the builder counts them: every value one node, the root at depth 0."""
    nodes, stack = 0, [(data, 0)]
    while stack:
        value, depth = stack.pop()
        nodes += 1
        if nodes > source.MAX_NODES or depth > source.MAX_DEPTH:
            return False
        children = value.values() if isinstance(value, dict) else value if isinstance(value, list) else ()
        stack.extend((child, depth + 1) for child in children)
    return True


def _clean(text: str) -> bool:
    return source._clean_json(text, "x.json") is not source._NOT_CLEAN


def _nested(lists: int, leaf: str = "") -> str:
    return "[" * lists + leaf + "]" * lists


def test_the_depth_budget_s_line():
    deepest = source.MAX_DEPTH
    assert _clean(_nested(deepest + 1))  # the innermost (empty) list at the deepest depth allowed
    assert not _clean(_nested(deepest + 2))
    assert _clean(_nested(deepest, "1"))  # a number at the deepest depth
    assert not _clean(_nested(deepest + 1, "1"))
    assert _clean('{"a":' * deepest + "1" + "}" * deepest)
    assert not _clean('{"a":' * (deepest + 1) + "1" + "}" * (deepest + 1))


def test_the_node_budget_s_line():
    most = source.MAX_NODES
    assert _clean("[" + ",".join(["0"] * (most - 1)) + "]")  # the list and its numbers
    assert not _clean("[" + ",".join(["0"] * most) + "]")
    assert not _clean("[[" + ",".join(["0"] * (most - 2)) + "],[]]")
    assert _clean("1") and _clean('"ab"') and _clean("[]") and _clean("{}")  # a lone value is one node


_json = st.recursive(st.none() | st.booleans() | st.integers() | st.text(alphabet="ab", max_size=2),
                     lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text("xyz", max_size=2), inner,
                                                                                 max_size=4),
                     max_leaves=40)


@settings(max_examples=300, deadline=None)
@given(_json, st.integers(0, 70))
def test_the_fast_path_takes_a_text_exactly_when_it_is_within_the_budgets(data, wrapping):
    for _ in range(wrapping):
        data = [data]
    text = json.dumps(data)
    assert _clean(text) == _within_budgets(data)
