"""Where a loaded document's values are: computed from its node graph when a location is asked
for, not while loading (d2gc.inputs.source.NodeSpans), with the same answers as a table made
while loading; and JSON read by the JSON parser alone when nothing in it needs reporting."""

from __future__ import annotations

import json

import pytest
import yaml

from d2gc.inputs import source
from d2gc.inputs.source import load_json_exact, load_text

TEXT = "design:\n  meta: {upper: Shirt}\n  list: [1, {a: 2}]\ndup: 1\ndup: {x: 3}\n'7': seven\n8: eight\n"


def _spans(mapping) -> dict:
    return {k: (v.line, v.column, v.end_line, v.end_column) for k, v in mapping.items()}


def test_spans_by_pointer_of_values_and_keys_as_the_data_has_them():
    doc, problems = load_text(TEXT, "d.yaml")
    assert [p.code for p in problems] == ["duplicate-key", "key-not-string"]
    assert doc.data == {"design": {"meta": {"upper": "Shirt"}, "list": [1, {"a": 2}]}, "dup": {"x": 3}, "7": "seven"}
    assert _spans(doc.value_spans) == {
        "": (1, 1, 8, 1), "/design": (2, 3, 4, 1), "/design/meta": (2, 9, 2, 23),
        "/design/meta/upper": (2, 17, 2, 22), "/design/list": (3, 9, 3, 20), "/design/list/0": (3, 10, 3, 11),
        "/design/list/1": (3, 13, 3, 19), "/design/list/1/a": (3, 17, 3, 18),
        "/dup": (5, 6, 5, 12), "/dup/x": (5, 10, 5, 11), "/7": (6, 6, 6, 11)}  # the later `dup`; no int key 8
    assert _spans(doc.key_spans) == {
        "/design": (1, 1, 1, 7), "/design/meta": (2, 3, 2, 7), "/design/meta/upper": (2, 10, 2, 15),
        "/design/list": (3, 3, 3, 7), "/design/list/1/a": (3, 14, 3, 15), "/dup": (5, 1, 5, 4),
        "/dup/x": (5, 7, 5, 8), "/7": (6, 1, 6, 4)}
    assert "/8" not in doc.value_spans and "/design/list/01" not in doc.value_spans and "x" not in doc.value_spans


@pytest.mark.parametrize("pointer, key, where", [
    ("/design/list/1/a", False, (3, 17)),
    ("/design/list/1/zz", False, (3, 13)),  # no such value: its parent's place
    ("/dup/x", True, (5, 7)),
    ("/design/list/0", True, (3, 10)),  # a list item has no key: its value's place
    ("/nothing/at/all", True, (1, 1)),
])
def test_a_location_falls_back_to_the_nearest_value_that_exists(pointer, key, where):
    doc, _ = load_text(TEXT, "d.yaml")
    location = doc.location(pointer, key=key)
    assert (location.line, location.column) == where and location.pointer == pointer


def test_loading_computes_no_span(monkeypatch):
    made = []
    original = source._span
    monkeypatch.setattr(source, "_span", lambda node: made.append(node) or original(node))
    doc, problems = load_text("a:\n  b: [1, 2, 3]\n  c: {d: 4}\n", "x.yaml")
    assert problems == [] and made == []
    assert doc.location("/a/c/d").line == 3 and len(made) == 1


def _counted_compose(monkeypatch) -> list:
    calls = []
    original = yaml.compose
    monkeypatch.setattr(yaml, "compose", lambda *a, **k: calls.append(1) or original(*a, **k))
    return calls


def test_clean_json_is_parsed_once_and_composed_only_for_a_location(monkeypatch):
    text = json.dumps({"pattern": {"panels": {"front": {"vertices": [[0, 0], [1, 0]]}}}, "n": [1e-05, 3]}, indent=2)
    composed = _counted_compose(monkeypatch)
    doc, problems = load_json_exact(text, "p.json")
    assert problems == [] and composed == []
    assert doc.data == json.loads(text) and isinstance(doc.data["n"][0], float)
    assert doc.location("/pattern/panels/front/vertices/1").line == 10 and composed == [1]
    assert doc.location("/n/0", key=True).line == 19 and composed == [1]  # the graph is composed once


@pytest.mark.parametrize("text", [
    '{"a": 1, "a": 2}',                 # a duplicated key
    '{"a": "caf\u00e9"}',               # not plain ASCII: what YAML's reader says about it counts
    '{"a": "\x7f"}',
    '{"a": [1, 2',                      # a syntax error
    "   ",
    "[" * 70 + "]" * 70,                # deeper than the limit
    '{"x": NaN, "y": -Infinity}',
])
def test_json_with_something_to_report_reads_as_load_text_reads_it(text):
    fast, fast_problems = load_json_exact(text, "p.json")
    slow, slow_problems = load_text(text, "p.json")
    assert [d.to_json() for d in fast_problems] == [d.to_json() for d in slow_problems]
    assert (fast is None) == (slow is None)
    if fast is not None:
        assert repr(fast.data) == repr(json.loads(text, parse_constant=float))
        assert _spans(fast.value_spans) == _spans(slow.value_spans)
