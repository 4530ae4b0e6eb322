"""Designs of one template (the same text around their ``v:`` values) are read by the template's
plan: what depends only on the template (which keys there are, where each value is, the values
it writes itself) is found once, and each design's ``v:`` values are checked alone. Whatever the
values, the design and every diagnostic are those of reading the document the long way."""

from __future__ import annotations

import copy
import dataclasses
import math
import pickle

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from d2gc.inputs import block_yaml, design as design_module
from d2gc.inputs.design import default_design, read_design
from d2gc.inputs.documents import check_text
from d2gc.inputs.source import load_text

#: parameters of every kind: float, int, bool, select, select with null
PARAMS = ("pencil-skirt.front_slit", "skirt.length", "skirt.flare", "sleeve.sleeve_angle", "left.enable_asym",
          "collar.f_flip_curve", "meta.bottom", "meta.upper", "sleeve.armhole_shape", "waistband.width")
#: values as a design writes them after ``v: ``: good ones, refused ones, ones read alike
VALUES = ("0.45", "0.0", "-0.0", "0", "1", "2.5", "9.5", "-3", "1e-3", ".nan", ".inf", "null", "true", "false",
          "'0.5'", "abc", "PencilSkirt", "pencilskirt", "Shirt", "ArmholeAngle", "yes", "15", "15.0", "0.9  # c")


def _gc_data() -> dict:
    return default_design().to_gc()


def _set(data: dict, path: str, leaf) -> None:
    *groups, name = path.split(".")
    node = data["design"]
    for group in groups:
        node = node[group]
    node[name] = leaf


def _text(data: dict, values: dict[str, str]) -> str:
    """The template's text with the ``v:`` lines of ``values`` (path -> text after ``v: ``)."""
    marked = copy.deepcopy(data)
    for path, value in values.items():
        _set(marked, path, {"v": f"@{path}@", **{k: v for k, v in _leaf(data, path).items() if k != "v"}})
    text = block_yaml.dump(marked)
    for path, value in values.items():
        text = text.replace(f"v: '@{path}@'", f"v: {value}")
    return text


def _leaf(data: dict, path: str):
    node = data["design"]
    for token in path.split("."):
        node = node[token]
    return node


def _planned(text: str) -> None:
    for _ in range(3):  # a template is planned on its second reading, read by its plan from the third
        load_text(text, "design.yaml")


def _same_as_the_long_way(text: str, *, laid_out: bool = True):
    doc, problems = load_text(text, "design.yaml")
    assert problems == [] and doc is not None
    assert (doc.layout is not None) == laid_out
    planned, found = read_design(doc)
    long, long_found = read_design(dataclasses.replace(doc, layout=None))
    assert found == long_found
    assert planned == long and planned.source_format == long.source_format
    assert list(planned.values.items()) == list(long.values.items())
    assert [type(v) for v in planned.values.values()] == [type(v) for v in long.values.values()]
    assert [math.copysign(1, v) for v in planned.values.values() if type(v) is float] == \
        [math.copysign(1, v) for v in long.values.values() if type(v) is float]
    assert list(planned.pointers.items()) == list(long.pointers.items())
    return planned, found


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(st.sampled_from(PARAMS), st.sampled_from(VALUES), min_size=1, max_size=4))
def test_any_values_of_a_planned_template_read_as_the_long_way_reads_them(values):
    data = _gc_data()
    _planned(_text(data, {path: "0.5" for path in values}))
    _same_as_the_long_way(_text(data, values))


def test_a_refused_value_is_reported_in_its_place_and_the_next_design_is_read_by_the_plan():
    data = _gc_data()
    _planned(_text(data, {"pencil-skirt.front_slit": "0.3"}))
    design, found = _same_as_the_long_way(_text(data, {"pencil-skirt.front_slit": "9.5"}))
    assert [d.code for d in found] == ["out-of-range"] and found[0].location.line is not None
    assert design["pencil-skirt.front_slit"] == default_design()["pencil-skirt.front_slit"]
    design, found = _same_as_the_long_way(_text(data, {"pencil-skirt.front_slit": "0.7"}))
    assert found == [] and design["pencil-skirt.front_slit"] == 0.7


def test_a_planned_design_is_not_walked_and_a_value_text_is_checked_once_per_place(monkeypatch):
    data = _gc_data()
    text = _text(data, {"pencil-skirt.front_slit": "0.35"})
    _planned(text)
    _same_as_the_long_way(text)
    checks = []
    original = design_module.check_param
    monkeypatch.setattr(design_module, "check_param", lambda *a: checks.append(a[0].path) or original(*a))
    monkeypatch.setattr(design_module._Reader, "walk", lambda *a: pytest.fail("the design was walked"))
    doc, _ = load_text(text, "design.yaml")
    design, found = read_design(doc)
    assert found == [] and checks == [] and design["pencil-skirt.front_slit"] == 0.35
    doc, _ = load_text(text.replace("v: 0.35", "v: 0.36"), "design.yaml")
    design, found = read_design(doc)
    assert found == [] and checks == ["pencil-skirt.front_slit"] and design["pencil-skirt.front_slit"] == 0.36


def test_a_template_with_an_unknown_key_is_read_the_long_way_every_time():
    data = _gc_data()
    data["design"]["skirt"]["lenght"] = {"v": 0.5}
    text = _text(data, {"skirt.length": "0.4"})
    for _ in range(4):
        doc, _ = load_text(text, "design.yaml")
        design, found = read_design(doc)
        assert [d.code for d in found] == ["unknown-key"] and "skirt.length" in found[0].hint
    _same_as_the_long_way(text)


@pytest.mark.parametrize("written, codes", [(1.25, []), (9.5, ["out-of-range"])])
def test_a_value_the_template_writes_itself_is_kept_or_reported(written, codes):
    data = _gc_data()
    _set(data, "waistband.waist", written)  # a plain value among GarmentCode's leaves
    text = _text(data, {"pencil-skirt.front_slit": "0.2"})
    _planned(text)
    for _ in range(2):
        design, found = _same_as_the_long_way(text)
        assert [d.code for d in found] == codes
        assert design.source_format == "plain" and "waistband.waist" in design.given
    result = check_text(text, "design.yaml")  # the default design is empty: design-empty too
    assert [d.code for d in result.diagnostics if d.is_error and d.code != "design-empty"] == codes


def test_a_document_whose_data_is_not_its_layouts_is_read_the_long_way():
    data = _gc_data()
    text = _text(data, {"skirt.length": "0.4"})
    _planned(text)
    doc, _ = load_text(text, "design.yaml")
    other = dataclasses.replace(doc, data={"design": {"skirt": {"length": 9.5}}})
    design, found = read_design(other)
    assert [d.code for d in found] == ["out-of-range"]


def test_a_planned_document_pickles_and_copies_without_its_layout():
    data = _gc_data()
    text = _text(data, {"skirt.length": "0.4"})
    _planned(text)
    doc, _ = load_text(text, "design.yaml")
    assert doc.layout is not None
    for other in (pickle.loads(pickle.dumps(doc)), copy.deepcopy(doc)):
        assert other == doc and other.data == doc.data and other.layout is None
        assert read_design(other) == read_design(doc)
    shallow = copy.copy(doc)  # the same data: its layout still holds
    assert shallow.layout is doc.layout and read_design(shallow) == read_design(doc)
