"""The schema dialects against golden files, and the rules each provider sets.

``D2GC_UPDATE_GOLDEN=1`` rewrites the goldens after a deliberate change (then read the diff).
"""

from __future__ import annotations

import copy
import json
import os
from pathlib import Path

import jsonschema
import pytest

from d2gc.agents.dialects import DIALECTS, anthropic, gemini, in_dialect, openai_strict
from d2gc.inputs.design import default_design
from d2gc.inputs.schema import design_schema, dumps

GOLDEN = Path(__file__).resolve().parent / "golden"
UPDATE = os.environ.get("D2GC_UPDATE_GOLDEN") == "1"
EDGE_CASES = json.loads((GOLDEN / "edge_cases.schema.json").read_text(encoding="utf-8"))
SOURCES = {"design.llm": lambda: design_schema("llm"), "edge_cases": lambda: copy.deepcopy(EDGE_CASES)}
NUMERIC_BOUNDS = {"minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "multipleOf", "minLength",
                  "maxLength", "maxItems"}


def _schemas(node):
    """Every schema object inside ``node`` (properties' values, items, $defs, anyOf members ...)."""
    if isinstance(node, dict):
        yield node
        for key, child in node.items():
            if key in ("properties", "$defs", "patternProperties") and isinstance(child, dict):
                for inner in child.values():
                    yield from _schemas(inner)
            elif key in ("anyOf", "oneOf", "allOf", "prefixItems") and isinstance(child, list):
                for inner in child:
                    yield from _schemas(inner)
            elif key in ("items", "additionalProperties") and isinstance(child, dict):
                yield from _schemas(child)


def _objects(schema):
    return [s for s in _schemas(schema) if s.get("type") == "object" or "properties" in s]


@pytest.mark.parametrize("source", sorted(SOURCES))
@pytest.mark.parametrize("dialect", sorted(DIALECTS))
def test_dialect_matches_golden(source, dialect):
    got = dumps(in_dialect(SOURCES[source](), dialect))
    golden = GOLDEN / f"{source}.{dialect}.json"
    if UPDATE:
        golden.write_text(got, encoding="utf-8")
    assert golden.is_file(), f"missing {golden}; run with D2GC_UPDATE_GOLDEN=1"
    assert got == golden.read_text(encoding="utf-8")


@pytest.mark.parametrize("source", sorted(SOURCES))
def test_openai_strict_rules(source):
    schema = openai_strict(SOURCES[source]())
    assert not {"$schema", "$id", "title"} & set(schema)
    for node in _schemas(schema):
        assert not {"title", "default", "x-d2gc-unit", "patternProperties", "oneOf", "minLength", "maxLength",
                    "uniqueItems"} & set(node), node
    for obj in _objects(schema):
        assert obj["additionalProperties"] is False and obj["required"] == list(obj["properties"]), obj
    jsonschema.Draft202012Validator.check_schema(schema)


def test_openai_optional_properties_become_nullable():
    schema = openai_strict(EDGE_CASES)
    props = schema["properties"]
    assert props["length"]["type"] == "number"  # required: unchanged
    assert props["count"]["type"] == ["integer", "null"]
    assert props["style"]["type"] == ["string", "null"] and props["style"]["enum"] == ["a", "b", None]
    assert props["body"] == {"anyOf": [{"$ref": "#/$defs/body"}, {"type": "null"}]}
    assert "anyOf" in props["kind"] and "oneOf" not in props["kind"]
    # an optional object becomes nullable and strict inside; a property named like a keyword stays a property
    extra = props["extra"]
    assert extra["type"] == ["object", "null"] and extra["required"] == ["properties"]
    assert extra["properties"]["properties"]["type"] == ["boolean", "null"]
    assert "patternProperties" not in extra and '"^_"' in extra["description"]
    # what strict mode cannot take is said in words
    assert "default 0.6" in props["length"]["description"]
    assert "at least 2 characters" in props["name"]["description"]
    validator = jsonschema.Draft202012Validator(schema)
    assert list(validator.iter_errors({"length": 0.5, "count": None, "name": None, "style": None, "kind": 3,
                                       "tags": None, "body": None, "extra": None})) == []


def test_anthropic_has_no_bounds_and_says_them_in_words():
    schema = anthropic(EDGE_CASES)
    for node in _schemas(schema):
        assert not NUMERIC_BOUNDS & set(node), node
        assert node.get("minItems", 0) <= 1
    for obj in _objects(schema):
        assert obj["additionalProperties"] is False
    props = schema["properties"]
    assert props["length"]["description"] == "A length. (minimum 0.1; maximum 1.5)"
    assert "greater than 0" in props["count"]["description"] and "a multiple of 2" in props["count"]["description"]
    assert "at least 2 items" in props["tags"]["description"]
    assert schema["required"] == ["length", "kind"]  # optional stays optional
    waist = anthropic(design_schema("llm"))["properties"]["design"]["properties"]["waistband"]["properties"]["waist"]
    assert waist["description"].endswith("(minimum 1.0; maximum 2)")
    jsonschema.Draft202012Validator.check_schema(schema)


def test_gemini_keeps_bounds_and_unions_as_any_of():
    schema = gemini(EDGE_CASES)
    props = schema["properties"]
    assert "$schema" not in schema and schema["$id"] == EDGE_CASES["$id"]
    assert (props["length"]["minimum"], props["length"]["maximum"]) == (0.1, 1.5)
    assert "default" not in props["length"] and "default 0.6" in props["length"]["description"]
    assert "anyOf" in props["kind"] and "oneOf" not in props["kind"]
    assert props["tags"]["minItems"] == 2 and "uniqueItems" not in props["tags"]
    jsonschema.Draft202012Validator.check_schema(schema)


@pytest.mark.parametrize("dialect", sorted(DIALECTS))
def test_a_full_design_still_validates(dialect):
    # the dialects only loosen what a provider cannot enforce: every valid design stays valid
    schema = in_dialect(design_schema("llm"), dialect)
    assert list(jsonschema.Draft202012Validator(schema).iter_errors(default_design().to_plain())) == []


@pytest.mark.parametrize("dialect", sorted(DIALECTS))
def test_the_input_is_not_changed(dialect):
    before = copy.deepcopy(EDGE_CASES)
    out = in_dialect(EDGE_CASES, dialect)
    assert EDGE_CASES == before
    out["properties"]["length"]["description"] = "changed"
    assert EDGE_CASES == before


def test_unknown_dialect():
    with pytest.raises(ValueError, match="unknown schema dialect"):
        in_dialect(EDGE_CASES, "cohere")


def test_the_schema_command_writes_the_dialect(cli, tmp_path):
    out = tmp_path / "openai.json"
    assert cli("schema", "design", "--profile", "llm", "--dialect", "openai", "-o", str(out)).code == 0
    assert out.read_text(encoding="utf-8") == (GOLDEN / "design.llm.openai.json").read_text(encoding="utf-8")
    printed = cli("schema", "body", "--profile", "llm", "--dialect", "anthropic")
    assert printed.code == 0 and '"minimum":' not in printed.out and '(minimum ' in printed.out
    assert cli("schema", "design", "--dialect", "cohere").code == 2
