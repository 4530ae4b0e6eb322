"""The design record (`<name>_design.yaml`) is written by libyaml's emitter where that gives the
bytes PyYAML's gives (plain ASCII strings, as every design's are), by PyYAML's otherwise."""

from __future__ import annotations

import math
import random
import sys
from pathlib import Path

import pytest
import yaml

from d2gc.cli.compile_command import block_yaml, record_yaml
from d2gc.inputs.body import default_body
from d2gc.inputs.design import Design

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from fuzz import design_values  # noqa: E402


def _safe_dump(data) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, default_flow_style=False)


def _record(design: Design) -> dict:
    body = default_body()
    return {**design.to_plain(), "body": {k: round(float(v), 6) for k, v in body.to_gc()["body"].items()}}


def test_the_records_of_many_designs_are_safe_dumps_bytes_written_without_pyyaml(monkeypatch):
    expected = []
    for index in range(300):
        values = design_values(7, index)
        data = _record(Design(values, frozenset(values)))
        expected.append((data, _safe_dump(data)))
    used = []
    original = yaml.dump
    monkeypatch.setattr(yaml, "dump", lambda data, **kw: used.append(kw["Dumper"]) or original(data, **kw))
    for data, text in expected:
        assert record_yaml(data) == text
    assert used == []  # every record is block_yaml's


@pytest.mark.parametrize("value", [
    "CircleNeckHalf", "Bezier2NeckHalf", "flare-skirt", "a_b-c", "_x", "x" * 100, "x" * 101, "yes", "No", "ON",
    "off", "null", "NULL", "Null", "y", "n", "true1", "nullable", "onward", "e", "E5", "inf", "nan", "-a", "a:b",
    0.1, 1e-05, 1e-7, 5e-324, 1e16, 1e17, 1.5e300, -0.0, 0.0, 2.0, 123456789.123, -3.25e-9, 1 / 3,
    0, -7, 10 ** 30, True, False, None, {}, [], [1.5, "Skirt2", None, True], float("inf"), float("nan"),
    (1, 2), [[1]], [{"a": 1}], {"nested": {"deeper": {"x": 1}}}, {"": 1}, {1: "int key"},
])
def test_block_yaml_writes_safe_dumps_bytes_or_declines(value):
    data = {"design": {"meta": {"upper": value}, "list": [value]}, "body": {"waist": 71.5}, "after": value}
    try:
        expected = _safe_dump(data)
    except yaml.representer.RepresenterError:
        expected = None  # what safe_dump refuses, block_yaml does not write either
    text = block_yaml(data)
    assert text is None or text == expected
    if expected is not None:
        assert record_yaml(data) == expected
    if value in ("CircleNeckHalf", "flare-skirt", "x" * 100) or type(value) is float and math.isfinite(value):
        assert text is not None  # the records' own values are written here


@pytest.mark.parametrize("odd", ["caf\u00e9", "\x85", "tab\there", "\r", "line\nbreak", "\u2028", "\x7f"])
def test_strings_beyond_printable_ascii_go_to_pyyaml(odd):
    data = {"design": {"meta": {"upper": odd}}, odd: [odd, 1.5, None, True]}
    assert record_yaml(data) == _safe_dump(data)


def test_random_printable_ascii_strings_give_safe_dumps_bytes():
    rng = random.Random(11)
    alphabet = "".join(chr(c) for c in range(0x20, 0x7F)) + "    "
    for _ in range(2000):
        s = "".join(rng.choice(alphabet) for _ in range(rng.randint(0, 120)))
        data = {"k": s, "n": [s, rng.random() * 10 ** rng.randint(-8, 8), False], s or "e": {"x": rng.randint(-9, 9)}}
        assert record_yaml(data) == _safe_dump(data)


@pytest.mark.parametrize("key", ["", "k" * 122, "k" * 123, "k" * 128, "k" * 129, "two words " * 13])
def test_keys_pyyaml_writes_as_complex_keys_give_safe_dumps_bytes(key):
    data = {"design": {key: 1, "x": [key]}}
    assert record_yaml(data) == _safe_dump(data)
