"""The committed schemas/ files are exactly what the parameter table generates."""

import json
from pathlib import Path

import jsonschema

from d2gc.inputs.params import PARAMS
from d2gc.inputs.schema import SCHEMAS, design_schema, dumps

REPO = Path(__file__).resolve().parents[2]


def test_committed_schemas_equal_generated():
    for name, build in SCHEMAS.items():
        committed = (REPO / "schemas" / name).read_text(encoding="utf-8")
        assert committed == dumps(build()), f"schemas/{name} is stale: run `python -m d2gc.inputs.schema schemas`"


def _leaves(node, prefix=""):
    for key, child in node["properties"].items():
        if child.get("type") == "object":
            yield from _leaves(child, prefix + key + ".")
        else:
            yield prefix + key, child


def test_schema_has_the_122_parameters_in_table_order():
    for profile in ("standard", "llm"):
        leaves = list(_leaves(design_schema(profile)["properties"]["design"]))
        assert [path for path, _ in leaves] == [p.path for p in PARAMS]
        assert len(leaves) == 122


def test_schemas_are_valid_2020_12():
    for build in SCHEMAS.values():
        jsonschema.Draft202012Validator.check_schema(build())


def _objects(node):
    if node.get("type") == "object":
        yield node
        for child in node.get("properties", {}).values():
            yield from _objects(child)


def test_llm_profile_is_strict():
    schema = design_schema("llm")
    for obj in _objects(schema["properties"]["design"]):
        assert obj["additionalProperties"] is False
        assert obj["required"] == list(obj["properties"])
    for path, leaf in _leaves(schema["properties"]["design"]):
        assert "default" not in leaf
        assert len(leaf["description"]) > 30, path
        if isinstance(leaf["type"], list):
            assert None in leaf["enum"], path


def test_llm_profile_accepts_defaults_and_rejects_extras():
    from d2gc.inputs.design import default_design
    validator = jsonschema.Draft202012Validator(design_schema("llm"))
    full = default_design().to_plain()
    assert list(validator.iter_errors(full)) == []
    broken = json.loads(json.dumps(full))
    broken["design"]["sleeve"]["colour"] = "red"
    del broken["design"]["meta"]["upper"]
    messages = [e.message for e in validator.iter_errors(broken)]
    assert any("colour" in m for m in messages) and any("upper" in m for m in messages)
