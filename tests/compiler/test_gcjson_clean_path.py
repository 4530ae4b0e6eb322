"""The reader's clean path (edges and stitches recognised without building pointers) reads
exactly what the checking path reads: the same pattern, the same provenance, the same
diagnostics, for clean values and for every near-clean value it must leave to the checks."""

from __future__ import annotations

import json

import pytest

from d2gc.pattern import gcjson
from d2gc.pattern.gcjson import dumps, read_pattern
from pattern_io_support import square

_EDGE_VARIANTS = [
    {"endpoints": [0, 1]},
    {"endpoints": [0, 1], "label": "hem"},
    {"endpoints": [0, 1], "label": ""},
    {"endpoints": [0, 1], "label": None},
    {"endpoints": [0, 1], "label": 3},
    {"endpoints": [0.0, 1]},
    {"endpoints": [True, 1]},
    {"endpoints": [-1, 1]},
    {"endpoints": [0, 1, 2]},
    {"endpoints": [0, 1], "curvature": {"type": "quadratic", "params": [[0.5, 0.2]]}},
    {"endpoints": [0, 1], "curvature": {"type": "cubic", "params": [[0.3, 0.2], [0.7, -0.1]]}},
    {"endpoints": [0, 1], "curvature": {"type": "cubic", "params": [[0.3, 0.2]]}},
    {"endpoints": [0, 1], "curvature": {"type": "quadratic", "params": [[True, 0.2]]}},
    {"endpoints": [0, 1], "curvature": {"type": "quadratic", "params": [["NaN", 0.2]]}},
    {"endpoints": [0, 1], "curvature": {"type": "quadratic", "params": [[0.5, 0.2]], "extra": 1}},
    {"endpoints": [0, 1], "curvature": {"type": "quadratic"}},
    {"endpoints": [0, 1], "curvature": {"type": "circle", "params": [12.0, 0, 1]}},
    {"endpoints": [0, 1], "curvature": {"type": "spline", "params": []}},
    {"endpoints": [0, 1], "curvature": {"type": 7, "params": [[0.5, 0.2]]}},
    {"endpoints": [0, 1], "curvature": None},
    {"endpoints": [0, 1], "colour": "red"},
    {"label": "no ends"},
    [0, 1],
]

_STITCH_VARIANTS = [
    [{"panel": "left", "edge": 1}, {"panel": "right", "edge": 3}],
    [{"panel": "left", "edge": 1}, {"panel": "right", "edge": 3}, "right_wrong"],
    [{"panel": "left", "edge": 1}, {"panel": "right", "edge": 3}, "wrong_right"],
    [{"panel": "left", "edge": 1.0}, {"panel": "right", "edge": 3}],
    [{"panel": "left", "edge": True}, {"panel": "right", "edge": 3}],
    [{"panel": "left", "edge": -2}, {"panel": "right", "edge": 3}],
    [{"panel": 5, "edge": 1}, {"panel": "right", "edge": 3}],
    [{"panel": "left", "edge": 1, "side": "a"}, {"panel": "right", "edge": 3}],
    [{"panel": "left"}, {"panel": "right", "edge": 3}],
    [{"panel": "left", "edge": 1}],
    {"a": 1},
]


_PANEL_CHANGES = [
    {},
    {"label": "front"},
    {"label": ""},
    {"label": None},
    {"label": ["front"]},
    {"translation": [0.0, 100.0]},
    {"translation": [0, 100, True]},
    {"rotation": [0.0, "NaN", 0.0]},
    {"vertices": [[0.0, 0.0], [10.0, 0.0, 1.0], [10.0, 10.0], [0.0, 10.0]]},
    {"vertices": {"0": [0.0, 0.0]}},
    {"edges": "none"},
    {"edges": []},
    {"vertices": [], "edges": []},
    {"stitched": True},
]
_PANEL_REMOVALS = ["translation", "rotation", "vertices", "edges"]


def _document(edge=None, stitch=None, panel=None, drop=None) -> str:
    from d2gc.pattern.ir import EdgeRef, Pattern, Stitch

    pattern = Pattern("two", (square("left"), square("right")), (Stitch(EdgeRef("left", 1), EdgeRef("right", 3)),))
    data = json.loads(dumps(pattern))
    if edge is not None:
        data["pattern"]["panels"]["left"]["edges"][2] = edge
    if stitch is not None:
        data["pattern"]["stitches"].append(stitch)
    data["pattern"]["panels"]["right"].update(panel or {})
    data["pattern"]["panels"]["right"].pop(drop, None)
    return json.dumps(data)


def _read_both(text: str, monkeypatch):
    fast = read_pattern(text, "p.json")
    with monkeypatch.context() as patched:
        patched.setattr(gcjson, "_clean_edge", lambda value: None)
        patched.setattr(gcjson, "_clean_stitch", lambda value: None)
        patched.setattr(gcjson, "_clean_panel", lambda value: None)
        checked = read_pattern(text, "p.json")
    return fast, checked


def _provenances(pattern):
    if pattern is None:
        return None
    nodes = [*pattern.panels, *(e for p in pattern.panels for e in p.edges), *pattern.stitches]
    return [node.provenance.plain() for node in nodes]


@pytest.mark.parametrize("text", [_document(edge=e) for e in _EDGE_VARIANTS]
                         + [_document(stitch=s) for s in _STITCH_VARIANTS]
                         + [_document(panel=p) for p in _PANEL_CHANGES]
                         + [_document(drop=key) for key in _PANEL_REMOVALS])
def test_the_clean_path_reads_what_the_checks_read(text, monkeypatch):
    (fast, fast_problems), (checked, checked_problems) = _read_both(text, monkeypatch)
    assert fast == checked
    assert [d.to_json() for d in fast_problems] == [d.to_json() for d in checked_problems]
    assert _provenances(fast) == _provenances(checked)


def test_the_clean_path_takes_clean_values_and_leaves_the_rest():
    assert gcjson._clean_edge({"endpoints": [2, 3], "label": "hem"}) == (2, 3, None, "hem")
    assert gcjson._clean_edge({"endpoints": [2, 3], "label": ""}) == (2, 3, None, None)
    assert gcjson._clean_edge({"endpoints": [2, 3], "label": None}) is None
    assert gcjson._clean_edge({"endpoints": [2, 3], "curvature": {"type": "circle", "params": [1.0, 0, 0]}}) is None
    square_panel = json.loads(_document())["pattern"]["panels"]["left"]
    assert gcjson._clean_panel(square_panel)[2:] == ((0.0, 100.0, 20.0), (0.0, 0.0, 0.0), square_panel["label"])
    assert gcjson._clean_panel({**square_panel, "label": None}) is None
    assert gcjson._clean_stitch([{"panel": "a", "edge": 0}, {"panel": "b", "edge": 1}, "right_wrong"])[2] is True
    assert gcjson._clean_stitch([{"panel": "a", "edge": 0.0}, {"panel": "b", "edge": 1}]) is None
