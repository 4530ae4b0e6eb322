"""The provenance of a read pattern: found only when read, and then the same location as before."""

from __future__ import annotations

import copy
import pickle
from dataclasses import replace

import yaml

from d2gc.diagnostics import Location
from d2gc.inputs.source import load_text
from d2gc.pattern.gcjson import dumps, read_pattern
from d2gc.pattern.ir import Curvature, EdgeRef, Pattern, Stitch
from d2gc.pattern.validate import validate_pattern
from pattern_io_support import corpus_files, sample, square


def _nodes(pattern: Pattern):
    """(pointer, node) of every panel, edge and stitch, as the reader names them."""
    for panel in pattern.panels:
        yield f"/pattern/panels/{panel.name}", panel
        for k, edge in enumerate(panel.edges):
            yield f"/pattern/panels/{panel.name}/edges/{k}", edge
    for k, stitch in enumerate(pattern.stitches):
        yield f"/pattern/stitches/{k}", stitch


def _two_panels() -> Pattern:
    left, right = square("left"), square("right", translation=(30.0, 100.0, 20.0))
    return Pattern("two", (left, right), (Stitch(EdgeRef("left", 1), EdgeRef("right", 3)),))


def _spans_of(text: str, path: str):
    doc, problems = load_text(text, path)
    assert doc is not None and not problems
    return doc


def test_every_node_has_the_location_the_document_gives():
    files = sample(corpus_files(), 6)
    for path in files:
        text = path.read_text(encoding="utf-8")
        pattern, diagnostics = read_pattern(text, str(path))
        assert pattern is not None, diagnostics
        doc = _spans_of(text, str(path))
        for pointer, node in _nodes(pattern):
            expected = doc.location(pointer)
            assert expected.line is not None
            assert node.provenance == expected and expected == node.provenance
            assert hash(node.provenance) == hash(expected)
            assert node.provenance.to_json() == expected.to_json()
            assert repr(node.provenance) == repr(expected)


def test_a_clean_read_builds_no_position_mapping(monkeypatch):
    text = dumps(_two_panels())

    def refuse(*_args, **_kwargs):
        raise AssertionError("the YAML node graph was composed for a read that reports nothing")

    monkeypatch.setattr(yaml, "compose", refuse)
    pattern, diagnostics = read_pattern(text, "two_specification.json")
    assert pattern is not None and diagnostics == []
    # the file is known at once (the emitters protect it from being overwritten) ...
    assert {node.provenance.file for _, node in _nodes(pattern)} == {"two_specification.json"}
    assert pattern.panels[0].provenance.pointer == "/pattern/panels/left"
    monkeypatch.undo()
    # ... the line when it is read
    assert pattern.panels[0].provenance.line == _spans_of(text, "t.json").location("/pattern/panels/left").line


def test_validation_diagnostics_of_a_read_file_keep_their_locations():
    bulged = square("sq", curvatures={0: Curvature.quadratic(0.5, 2.0)})
    text = dumps(Pattern("t", (bulged,), ()))
    pattern, _ = read_pattern(text, "t_specification.json")
    found = [d for d in validate_pattern(pattern) if d.code == "pattern-self-intersection"]
    doc = _spans_of(text, "t_specification.json")
    assert found, "the bulged edge crosses the panel"
    for diagnostic in found:
        expected = doc.location(diagnostic.location.pointer)
        assert diagnostic.location == expected and diagnostic.to_json()["location"] == expected.to_json()
        assert diagnostic.location.line > 1


def test_provenance_copies_pickles_and_replaces_as_a_plain_location():
    text = dumps(_two_panels())
    pattern, _ = read_pattern(text, "two_specification.json")
    provenance = pattern.panels[1].edges[2].provenance
    expected = _spans_of(text, "two_specification.json").location("/pattern/panels/right/edges/2")
    for again in (pickle.loads(pickle.dumps(provenance)), copy.copy(provenance), copy.deepcopy(provenance)):
        assert type(again) is Location and again == expected
    moved = replace(provenance, file=None)
    assert moved == replace(expected, file=None) and moved.line == expected.line


def test_a_pattern_read_without_a_path_names_no_file():
    pattern, _ = read_pattern(dumps(_two_panels()))
    assert all(node.provenance.file is None and node.provenance.line is not None for _, node in _nodes(pattern))
