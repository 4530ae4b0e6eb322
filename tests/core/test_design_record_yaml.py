"""The design record (`<name>_design.yaml`) is written by libyaml's emitter where that gives the
bytes PyYAML's gives (plain ASCII strings, as every design's are), by PyYAML's otherwise."""

from __future__ import annotations

import random
import sys
from pathlib import Path

import pytest
import yaml

from d2gc.cli.compile_command import record_yaml
from d2gc.inputs.body import default_body
from d2gc.inputs.design import Design

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
from fuzz import design_values  # noqa: E402


def _safe_dump(data) -> str:
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, default_flow_style=False)


def _record(design: Design) -> dict:
    body = default_body()
    return {**design.to_plain(), "body": {k: round(float(v), 6) for k, v in body.to_gc()["body"].items()}}


@pytest.mark.skipif(not hasattr(yaml, "CSafeDumper"), reason="PyYAML without libyaml")
def test_the_records_of_many_designs_are_safe_dumps_bytes(monkeypatch):
    used = []
    original = yaml.dump
    monkeypatch.setattr(yaml, "dump", lambda data, **kw: used.append(kw["Dumper"]) or original(data, **kw))
    for index in range(300):
        values = design_values(7, index)
        data = _record(Design(values, frozenset(values)))
        assert record_yaml(data) == _safe_dump(data)
    assert set(used) == {yaml.CSafeDumper}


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
