"""Reading designs and bodies does no work for diagnostics it does not make: a value's place in
the file is found only when something about it is reported, and a plain scalar's value comes
from one table by its text, with the same value, tag check and diagnostics every time."""

from __future__ import annotations

import math

import pytest
import yaml

from d2gc.inputs import source
from d2gc.inputs.body import default_body, read_body
from d2gc.inputs.design import default_design, read_design
from d2gc.inputs.source import load_text


def _gc_design_text() -> str:
    """A design in GarmentCode's full format (every parameter a ``{v, range, type}`` leaf)."""
    return yaml.safe_dump(default_design().to_gc(), sort_keys=False)


def _count_spans(monkeypatch) -> list:
    made = []
    original = source._span
    monkeypatch.setattr(source, "_span", lambda node: made.append(node) or original(node))
    return made


def test_a_design_without_problems_is_read_without_finding_any_place(monkeypatch):
    made = _count_spans(monkeypatch)
    doc, problems = load_text(_gc_design_text(), "design.yaml")
    design, found = read_design(doc)
    assert problems == [] and found == [] and made == []
    assert design.source_format == "garmentcode" and design.values == default_design().values
    assert design.pointer("waistband.waist") == "/design/waistband/waist/v"


def test_a_wrong_value_is_placed_where_it_is(monkeypatch):
    text = _gc_design_text()
    lines = text.splitlines()
    at = next(i for i, line in enumerate(lines) if line.strip() == "waist:" and "waistband" in lines[i - 1])
    assert lines[at + 1].strip().startswith("v:")
    lines[at + 1] = lines[at + 1].split("v:")[0] + "v: 9.5"  # outside waistband.waist's range
    made = _count_spans(monkeypatch)
    doc, _ = load_text("\n".join(lines) + "\n", "design.yaml")
    design, found = read_design(doc)
    assert [d.code for d in found] == ["out-of-range"]
    location = found[0].location
    assert (location.line, location.pointer) == (at + 2, "/design/waistband/waist/v")
    assert location.column == lines[at + 1].index("9.5") + 1
    assert len(made) == 1  # the one value reported
    assert design["waistband.waist"] == default_design()["waistband.waist"]


def test_a_body_without_problems_is_read_without_finding_any_place(monkeypatch):
    made = _count_spans(monkeypatch)
    text = yaml.safe_dump(default_body().to_gc(), sort_keys=False)
    doc, _ = load_text(text, "body.yaml")
    body, found = read_body(doc)
    assert found == [] and made == [] and dict(body.measurements) == dict(default_body().measurements)


def test_an_implausible_measurement_is_placed_where_it_is():
    text = yaml.safe_dump(default_body().to_gc(), sort_keys=False).replace("waist: 84.3338", "waist: 0.84")
    doc, _ = load_text(text, "body.yaml")
    body, found = read_body(doc)
    line = text.splitlines().index("  waist: 0.84") + 1
    assert body is None and [d.code for d in found] == ["body-implausible"]
    assert (found[0].location.line, found[0].location.column, found[0].location.pointer) == (line, 10, "/body/waist")
    assert "looks like metres" in found[0].hint


@pytest.mark.parametrize("written, value", [
    ("1e-3", 0.001), ("5E+2", 500.0), ("12", 12), ("+3", 3), ("-0", 0), ("0x1f", 31), ("0b11", 3), ("017", 17),
    ("1_000", 1000), ("12.5", 12.5), ("yes", True), ("Off", False), ("~", None), ("null", None), ("", None),
    ("word", "word"), ("'12'", "12"), ('"true"', "true"), ("!!str 5", 5), ("!!float 1", 1.0), ("NaN", "NaN"),
])
def test_plain_scalars_read_the_same_cold_and_warm(written, value):
    for _ in range(2):  # the second time from the table of values seen
        doc, problems = load_text(f"k: {written}\n", "x.yaml")
        assert problems == [] and doc.data == {"k": value} and type(doc.data["k"]) is type(value)


@pytest.mark.parametrize("written, tag", [("2024-01-01", "timestamp"), ("<<", "merge"), ("=", "value")])
def test_a_plain_scalar_of_a_type_not_read_is_refused_every_time(written, tag):
    for _ in range(2):
        doc, problems = load_text(f"a: 1\nk: {written}\n", "x.yaml")
        assert [(p.code, p.ctx["tag"], p.location.line, p.location.pointer) for p in problems] == \
            [("yaml-unsupported-tag", "tag:yaml.org,2002:" + tag, 2, "/k")]
        assert doc.data["k"] == written


def test_json_reads_its_bare_constants_as_numbers_and_yaml_as_words():
    doc, _ = load_text('{"a": NaN, "b": -Infinity}', "x.json")
    assert math.isnan(doc.data["a"]) and doc.data["b"] == -math.inf
    doc, _ = load_text("a: NaN\nb: -Infinity\n", "x.yaml")
    assert doc.data == {"a": "NaN", "b": "-Infinity"}


def test_each_repeat_of_a_key_names_the_place_before_it():
    doc, problems = load_text("k: 1\nj: 0\nk: 2\nk: 3\n", "x.yaml")
    assert doc.data == {"k": 3, "j": 0}
    assert [(p.location.line, p.ctx["first_line"]) for p in problems] == [(3, 1), (4, 3)]
    doc, problems = load_text("&a k: 1\n*a : 2\n*a : 3\n", "x.yaml")  # one key node, three places
    assert [(p.location.line, p.ctx["first_line"]) for p in problems] == [(1, 1), (1, 1)]


def test_keys_that_are_not_names_are_reported_at_their_mapping():
    doc, problems = load_text("m:\n  1: a\n  [x]: b\n  ok: c\n  !foo t: d\n", "x.yaml")
    assert doc.data == {"m": {"ok": "c", "t": "d"}}
    assert [(p.code, p.location.line, p.location.pointer) for p in problems] == [
        ("key-not-string", 2, "/m"), ("key-not-string", 3, "/m"), ("yaml-unsupported-tag", 5, "/m")]


@pytest.mark.parametrize("depth, code", [(63, None), (64, "input-too-deep")])
def test_the_depth_limit_counts_plain_scalars_read_inline(depth, code):
    for opening, closing in (("[", "]"), ("{a: ", "}")):  # the scalar below `depth` containers and the root
        doc, problems = load_text("x: " + opening * depth + "1" + closing * depth, "x.yaml")
        assert [p.code for p in problems] == ([code] if code else [])
        assert (doc is None) == (code is not None)


def _design(text: str):
    doc, problems = load_text(text, "design.yaml")
    assert problems == []
    return read_design(doc)


def test_a_value_checked_before_is_kept_as_written():
    for written in ("0.0", "-0.0", "0.0", "-0.0"):  # equal numbers, different signs
        design, found = _design(f"design:\n  collar:\n    width: {written}\n")
        assert found == [] and math.copysign(1, design["collar.width"]) == math.copysign(1, float(written))
    for written, kept in (("0.15", 0.15), ("0", 0), ("0.0", 0)):  # a select value takes its option's type
        design, found = _design(f"design:\n  flare-skirt:\n    skirt-many-panels:\n      panel_curve: {written}\n")
        assert found == [] and design["flare-skirt.skirt-many-panels.panel_curve"] == kept
        assert type(design["flare-skirt.skirt-many-panels.panel_curve"]) is type(kept)


def test_a_value_passed_for_one_type_is_checked_again_for_another():
    design, found = _design("design:\n  shirt:\n    strapless: true\n")
    assert found == [] and design["shirt.strapless"] is True
    for _ in range(2):  # 1 == True, but a number is not true or false
        design, found = _design("design:\n  shirt:\n    strapless: 1\n")
        assert [(d.code, d.location.line, d.location.pointer) for d in found] == \
            [("wrong-type", 3, "/design/shirt/strapless")]
        assert design["shirt.strapless"] == default_design()["shirt.strapless"]


def test_no_cyclic_collection_runs_while_a_document_is_loaded(monkeypatch):
    import gc

    inside, during = [False], []
    def count(phase, info):
        if phase == "start" and inside[0]:
            during.append(info["generation"])
    read = source._read_yaml
    def reading(*args):
        inside[0] = True
        try:
            return read(*args)
        finally:
            inside[0] = False
    monkeypatch.setattr(source, "_read_yaml", reading)
    text = "design:\n" + "".join(f"  g{i}: {{a: [1, 2], b: x{i}}}\n" for i in range(3000))
    gc.callbacks.append(count)
    try:
        doc, problems = load_text(text, "design.yaml")
    finally:
        gc.callbacks.remove(count)
    assert problems == [] and len(doc.data["design"]) == 3000 and during == [] and gc.isenabled()


@pytest.mark.parametrize("text", ["a: [1, 2\n", "a: " + "[" * 70 + "]" * 70 + "\n", "a: &x [*x]\n", "a: 1\n"])
def test_loading_leaves_the_collector_as_it_found_it(text):
    import gc

    for enabled in (True, False):
        gc.enable() if enabled else gc.disable()
        try:
            load_text(text, "x.yaml")
            assert gc.isenabled() is enabled
        finally:
            gc.enable()


def test_parameter_and_group_names_need_no_escaping_in_a_pointer():
    from d2gc.diagnostics.pointers import pointer_join
    from d2gc.inputs.params import BY_PATH, GROUP_PATHS

    for path in [*BY_PATH, *GROUP_PATHS]:
        for name in path.split("."):
            assert pointer_join("/design", name) == "/design/" + name
