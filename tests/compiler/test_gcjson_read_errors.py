"""Reading malformed GarmentCode JSON: every problem is a registered diagnostic with a location, never a traceback."""

from __future__ import annotations

import copy
import json

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from d2gc.diagnostics.codes import registry
from d2gc.pattern.gcjson import dumps, read_pattern
from pattern_io_support import two_squares

GOOD = json.loads(dumps(two_squares()))


def _read(spec) -> list:
    text = spec if isinstance(spec, str) else json.dumps(spec, indent=1)
    pattern, diagnostics = read_pattern(text, "bad_specification.json")
    return pattern, diagnostics


def _mutated(path: list, value):
    spec = copy.deepcopy(GOOD)
    node = spec
    for key in path[:-1]:
        node = node[key]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return spec


_DELETE = object()
_FRONT = ["pattern", "panels", "front"]

CASES = [
    (["pattern", "panels"], _DELETE, "pattern-missing-key", "/pattern"),
    (["pattern", "stitches"], _DELETE, "pattern-missing-key", "/pattern"),
    (["pattern", "panels"], [], "pattern-wrong-type", "/pattern/panels"),
    (_FRONT + ["translation"], [0, 1], "pattern-wrong-type", "/pattern/panels/front/translation"),
    (_FRONT + ["rotation"], [0, "x", 0], "pattern-wrong-type", "/pattern/panels/front/rotation/1"),
    (_FRONT + ["vertices", 2], [1.0, True], "pattern-wrong-type", "/pattern/panels/front/vertices/2/1"),
    (_FRONT + ["vertices"], _DELETE, "pattern-missing-key", "/pattern/panels/front"),
    (_FRONT + ["edges", 1, "endpoints"], [1, -2], "pattern-wrong-type", "/pattern/panels/front/edges/1/endpoints/1"),
    (_FRONT + ["edges", 1, "endpoints"], [1.5, 2], "pattern-wrong-type", "/pattern/panels/front/edges/1/endpoints/0"),
    (_FRONT + ["edges", 1, "endpoints"], 3, "pattern-wrong-type", "/pattern/panels/front/edges/1/endpoints"),
    (_FRONT + ["edges", 0, "curvature"], {"type": "spline", "params": []}, "pattern-curvature-unknown",
     "/pattern/panels/front/edges/0/curvature/type"),
    (_FRONT + ["edges", 0, "curvature"], {"type": "circle", "params": [3, 2, 0]}, "pattern-wrong-type",
     "/pattern/panels/front/edges/0/curvature/params/1"),
    (_FRONT + ["edges", 0, "curvature"], {"type": "cubic", "params": [[0.1, 0.2]]}, "pattern-wrong-type",
     "/pattern/panels/front/edges/0/curvature/params"),
    (_FRONT + ["edges", 0, "curvature"], {"params": [[0.1, 0.2]]}, "pattern-missing-key",
     "/pattern/panels/front/edges/0/curvature"),
    (_FRONT + ["edges", 0, "label"], 7, "pattern-wrong-type", "/pattern/panels/front/edges/0/label"),
    (_FRONT + ["label"], ["body"], "pattern-wrong-type", "/pattern/panels/front/label"),
    (["pattern", "stitches", 0], [{"panel": "front", "edge": 1}], "pattern-stitch-shape", "/pattern/stitches/0"),
    (["pattern", "stitches", 0], [{"panel": "front", "edge": 1}, {"panel": "back", "edge": 2}, "wrong_right"],
     "pattern-stitch-shape", "/pattern/stitches/0"),
    (["pattern", "stitches", 0, 1, "edge"], "2", "pattern-wrong-type", "/pattern/stitches/0/1/edge"),
    (["pattern", "stitches", 0, 1, "panel"], 2, "pattern-wrong-type", "/pattern/stitches/0/1/panel"),
    (["pattern", "stitches", 0, 0], {"panel": "front"}, "pattern-missing-key", "/pattern/stitches/0/0"),
    (["properties", "units_in_meter"], 1000, "pattern-properties-unsupported", "/properties/units_in_meter"),
    (["properties", "curvature_coords"], "absolute", "pattern-properties-unsupported", "/properties/curvature_coords"),
]


def test_each_malformed_input_gets_its_code_and_pointer():
    for path, value, code, pointer in CASES:
        pattern, diagnostics = _read(_mutated(path, value))
        assert pattern is None, (path, value)
        found = [(d.code, d.location.pointer) for d in diagnostics if d.is_error]
        assert (code, pointer) in found, (path, value, found)
        located = [d for d in diagnostics if d.code == code]
        assert all(d.location.file == "bad_specification.json" and d.location.line for d in located)


def test_warnings_do_not_stop_reading():
    spec = _mutated(["pattern", "panels", "front", "colour"], "red")
    spec["pattern"]["panel_order"] = ["front", "nobody"]
    pattern, diagnostics = _read(spec)
    assert pattern is not None
    assert {d.code for d in diagnostics} == {"pattern-unknown-key", "pattern-panel-order-mismatch"}
    order = next(d for d in diagnostics if d.code == "pattern-panel-order-mismatch")
    assert order.ctx["missing"] == ("back",) and order.ctx["extra"] == ("nobody",)


def test_all_problems_are_collected_in_one_pass():
    spec = _mutated(_FRONT + ["translation"], "here")
    spec["pattern"]["panels"]["back"]["rotation"] = None
    spec["pattern"]["stitches"][0][1]["edge"] = -1
    _, diagnostics = _read(spec)
    pointers = {d.location.pointer for d in diagnostics}
    assert {"/pattern/panels/front/translation", "/pattern/panels/back/rotation",
            "/pattern/stitches/0/1/edge"} <= pointers


def test_an_integer_beyond_the_largest_float_is_a_diagnostic():
    # float() of such an integer raises OverflowError: the reader used to let it through
    huge = "1" + "0" * 400
    text = json.dumps(_mutated(_FRONT + ["vertices", 1, 0], "HUGE"), indent=1).replace('"HUGE"', huge)
    pattern, diagnostics = _read(text)
    assert pattern is None and [d.code for d in diagnostics] == ["pattern-not-finite"]
    found = diagnostics[0]
    assert found.location.pointer == "/pattern/panels/front/vertices/1/0"
    assert found.location.line == text[:text.index(huge)].count("\n") + 1
    assert "(401 digits)" in found.message and len(found.ctx["value"]) < 40


def test_non_finite_numbers_and_syntax_errors():
    text = dumps(two_squares()).replace("100.0", "NaN", 1)
    pattern, diagnostics = _read(text)
    assert pattern is None and [d.code for d in diagnostics] == ["pattern-not-finite"]
    pattern, diagnostics = _read(dumps(two_squares()).replace("100.0", "1e999", 1))
    assert pattern is None and diagnostics[0].code == "pattern-not-finite"
    pattern, diagnostics = _read('{"pattern": {"panels": {}, }')
    assert pattern is None and diagnostics[0].code == "json-syntax" and diagnostics[0].location.line == 1
    for text in ("", "[]", "3", '"x"', "null", '{"pattern": []}'):
        pattern, diagnostics = _read(text)
        assert pattern is None and diagnostics and diagnostics[0].is_error, text


def test_duplicate_panel_names_in_the_file_are_an_error():
    text = dumps(two_squares()).replace('"back": {', '"front": {', 1)
    pattern, diagnostics = _read(text)
    assert pattern is None and "duplicate-key" in {d.code for d in diagnostics}


def test_marker_of_an_invalid_pattern_is_reported():
    pattern, diagnostics = read_pattern(dumps(two_squares(), marker={"valid": False}), "m_specification.json")
    assert pattern is not None and [d.code for d in diagnostics] == ["pattern-marked-invalid"]


def test_path_less_reading_has_no_file_in_locations():
    _, diagnostics = read_pattern("[]")
    assert diagnostics[0].location.file is None and diagnostics[0].location.line == 1


_JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers(-5, 5) | st.floats(allow_nan=False) | st.text(max_size=5),
    lambda children: st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=8), children, max_size=3),
    max_leaves=8)


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


_ALL_PATHS = [p for p in _paths(GOOD) if p]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(_ALL_PATHS), _JSON_VALUES)
def test_fuzzed_patterns_never_raise(path, value):
    pattern, diagnostics = _read(_mutated(list(path), value))
    known = registry()
    assert all(d.code in known for d in diagnostics)
    if pattern is None:
        assert any(d.is_error for d in diagnostics)
    else:
        assert dumps(pattern)  # whatever was accepted can be written


@settings(max_examples=60, deadline=None)
@given(st.text(max_size=60))
def test_arbitrary_text_never_raises(text):
    pattern, diagnostics = read_pattern(text, "t.json")
    assert pattern is None and diagnostics or pattern is not None
