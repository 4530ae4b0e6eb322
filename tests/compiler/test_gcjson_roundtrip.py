"""GarmentCode JSON <-> IR: round trips over the corpus, byte stability, the schema, GarmentCode's layout."""

from __future__ import annotations

import json
import re

import jsonschema
import pytest

from d2gc.pattern.gcjson import dumps, panel_order, pattern_name_from_path, read_pattern
from d2gc.pattern.ir import Curvature, Pattern
from pattern_io_support import SCHEMA, corpus_files, load, need_shared, sample, square, two_squares


def _round_trip(path) -> None:
    first = load(path)
    text = dumps(first)
    second, problems = read_pattern(text, "again_specification.json")
    assert problems == [], [d.message for d in problems]
    assert second.panels == first.panels and second.stitches == first.stitches, path
    assert dumps(second) == text, f"{path}: not byte-stable"


@pytest.fixture(scope="module")
def validator():
    need_shared()
    return jsonschema.Draft202012Validator(json.loads(SCHEMA.read_text()))


def test_round_trip_sample():
    files = sample(corpus_files(), 20)
    assert len(files) == 20
    for path in files:
        _round_trip(path)


@pytest.mark.slow
def test_round_trip_whole_corpus():
    files = corpus_files()
    assert len(files) >= 595
    for path in files:
        _round_trip(path)


def test_output_validates_against_schema(validator):
    for path in sample(corpus_files(), 12):
        errors = list(validator.iter_errors(json.loads(dumps(load(path)))))
        assert errors == [], (path, [e.message for e in errors[:3]])


@pytest.mark.slow
def test_whole_corpus_output_validates_against_schema(validator):
    for path in corpus_files():
        assert list(validator.iter_errors(json.loads(dumps(load(path))))) == [], path


def test_reference_files_reproduced_up_to_integer_literals():
    """GarmentCode's own serialize() output is reproduced byte for byte, except that the IR keeps
    numbers as floats (GarmentCode writes some vertices as integers, e.g. -3 or 0)."""
    shared = need_shared()
    for name in ("dress_pencil", "shirt_mean"):
        path = shared / "garmentcode" / "patterns" / f"{name}_specification.json"
        original = path.read_text()
        ours = dumps(load(path))
        ours_lines, original_lines = ours.splitlines(), original.splitlines()
        assert len(ours_lines) == len(original_lines)
        for mine, theirs in zip(ours_lines, original_lines):
            if mine != theirs:
                integer = re.fullmatch(r"(\s*-?\d+)(,?)", theirs)
                assert integer and mine == f"{integer[1]}.0{integer[2]}", (name, mine, theirs)


def test_panel_order_matches_garmentcode():
    shared = need_shared()
    for name in ("dress_pencil", "shirt_mean"):
        path = shared / "garmentcode" / "patterns" / f"{name}_specification.json"
        assert panel_order(load(path)) == json.loads(path.read_text())["pattern"]["panel_order"], name


def test_key_order_and_number_formats():
    panel = square("p", curvatures={0: Curvature.circle(7.5, False, True), 1: Curvature.quadratic(0.5, 0.1),
                                    2: Curvature.cubic((0.2, 0.3), (0.7, -0.1))})
    panel = type(panel)(panel.name, panel.vertices, tuple(
        type(e)(e.start, e.end, e.curvature, "lower_interface" if i == 0 else None) for i, e in enumerate(panel.edges)),
        panel.translation, panel.rotation, panel.label)
    spec = json.loads(dumps(Pattern("k", (panel,), ())))
    assert list(spec) == ["pattern", "parameters", "parameter_order", "properties"]
    assert list(spec["pattern"]) == ["panels", "stitches", "panel_order"]
    assert list(spec["pattern"]["panels"]["p"]) == ["translation", "rotation", "vertices", "edges", "label"]
    edge0 = spec["pattern"]["panels"]["p"]["edges"][0]
    assert list(edge0) == ["endpoints", "label", "curvature"]
    assert edge0["curvature"] == {"type": "circle", "params": [7.5, 0, 1]}
    text = dumps(Pattern("k", (panel,), ()))
    assert re.search(r'"params": \[\n\s+7\.5,\n\s+0,\n\s+1\n', text)  # flags are 0/1, not true/false
    assert "\n  \"parameters\": {},\n" in text and not text.endswith("\n")
    assert spec["properties"] == {"curvature_coords": "relative", "normalize_panel_translation": False,
                                  "normalized_edge_loops": True, "units_in_meter": 100}


def test_floats_print_as_repr_and_negative_zero_survives():
    panel = square("p", rotation=(-0.0, 0.0, 0.0), translation=(0.1 + 0.2, 1e-17, 2.0))
    text = dumps(Pattern("n", (panel,), ()))
    assert "0.30000000000000004" in text and "1e-17" in text and "-0.0" in text


def test_same_ir_gives_same_bytes_and_reading_does_not_depend_on_order_of_calls():
    pattern = two_squares()
    assert dumps(pattern) == dumps(pattern)
    again, _ = read_pattern(dumps(pattern), "two_specification.json")
    assert again.name == "two" and dumps(again) == dumps(pattern)


def test_right_wrong_stitch_round_trips():
    pattern = two_squares(right_wrong=True)
    spec = json.loads(dumps(pattern))
    assert spec["pattern"]["stitches"][0][2] == "right_wrong"
    again, _ = read_pattern(dumps(pattern), None)
    assert again.stitches[0].right_wrong is True


def test_out_of_range_rotation_is_rewritten_canonically(validator):
    panel = square("p", rotation=(0.0, 0.0, 270.0))
    spec = json.loads(dumps(Pattern("r", (panel,), ())))
    assert spec["pattern"]["panels"]["p"]["rotation"] == pytest.approx([0.0, 0.0, -90.0], abs=1e-9)
    assert list(validator.iter_errors(spec)) == []


def test_integers_and_missing_panel_order_are_accepted():
    text = json.dumps({"pattern": {"panels": {"a": {
        "translation": [0, 0, 0], "rotation": [0, 0, 0], "vertices": [[0, 0], [3, 0], [0, 4]],
        "edges": [{"endpoints": [0, 1]}, {"endpoints": [1, 2], "curvature": {"type": "circle", "params": [5, 0, 1]}},
                  {"endpoints": [2, 0]}]}}, "stitches": []},
        "parameters": {}, "parameter_order": [], "properties": {"curvature_coords": "relative",
                                                              "normalize_panel_translation": False,
                                                              "normalized_edge_loops": True, "units_in_meter": 100}})
    pattern, problems = read_pattern(text, "tri_specification.json")
    assert problems == []
    assert pattern.panels[0].vertices[1] == (3.0, 0.0) and isinstance(pattern.panels[0].vertices[1][0], float)
    assert pattern.panels[0].edges[1].curvature == Curvature.circle(5.0, False, True)


def test_reading_records_json_provenance():
    pattern, _ = read_pattern(dumps(two_squares()), "out/two_specification.json")
    edge = pattern.panels[1].edges[2]
    assert edge.provenance.file == "out/two_specification.json"
    assert edge.provenance.pointer == "/pattern/panels/back/edges/2" and edge.provenance.line > 1
    assert pattern.stitches[0].provenance.pointer == "/pattern/stitches/0"


def test_pattern_names_from_paths():
    assert pattern_name_from_path("out/skirt_specification.json") == "skirt"
    assert pattern_name_from_path("/c/random/dev_1001/specification.json") == "dev_1001"
    assert pattern_name_from_path(None) == "pattern"
