"""JSON Schemas (2020-12) generated from the parameter and measurement tables.

Two profiles of the design schema:
  * ``standard``: the plain format as d2gc reads it: every parameter optional with its
    default, ranges as minimum/maximum, selects as enums; for editors and validators.
  * ``llm``: an output contract for a structured-output API or a grammar-constrained
    decoder: every property required (nullable selects say so with null in the enum),
    ``additionalProperties: false`` everywhere, no ``default``, and descriptions that state
    the meaning, unit and range in words, since decoders may ignore numeric keywords.
"""

from __future__ import annotations

import json
from typing import Any

from d2gc.diagnostics.report_schema import diagnostics_schema
from d2gc.inputs.allowance_section import MAX_ALLOWANCE_CM as ALLOWANCE_MAX_CM
from d2gc.inputs.body import ANCHOR, DERIVED, MEASUREMENTS
from d2gc.inputs.params import PARAMS, Kind, Param

DIALECT = "https://json-schema.org/draft/2020-12/schema"
PROFILES = ("standard", "llm")


def _range_words(p: Param) -> str:
    if p.is_select:
        options = ", ".join("null" if o is None else json.dumps(o) for o in p.allowed)
        return f"One of: {options}. Default {json.dumps(p.default)}."
    if p.kind is Kind.BOOL:
        return f"true or false. Default {json.dumps(p.default)}."
    unit = "" if p.unit in ("count",) else f" ({p.unit})"
    whole = "A whole number" if p.kind is Kind.INT else "A number"
    return f"{whole} from {p.low} to {p.high}{unit}. Default {p.default}."


def _json_type(p: Param) -> str:
    if p.kind is Kind.BOOL:
        return "boolean"
    if p.kind is Kind.INT:
        return "integer"
    if p.kind is Kind.FLOAT:
        return "number"
    non_null = [o for o in p.options if o is not None]
    if all(isinstance(o, str) for o in non_null):
        return "string"
    return "integer" if all(isinstance(o, int) for o in non_null) else "number"


def param_schema(p: Param, profile: str) -> dict[str, Any]:
    t = _json_type(p)
    schema: dict[str, Any] = {"type": [t, "null"] if p.kind is Kind.SELECT_NULL else t}
    if p.is_select:
        schema["enum"] = list(p.allowed)
    elif p.kind in (Kind.INT, Kind.FLOAT):
        schema["minimum"], schema["maximum"] = p.low, p.high
    schema["description"] = f"{p.description} {_range_words(p)}"
    if profile == "standard":
        schema["default"] = p.default
        schema["x-d2gc-unit"] = p.unit
    return schema


class _Leaf(dict):
    """A parameter's schema inside the group tree (so a group named like a keyword is no leaf)."""


def _tree(profile: str) -> dict[str, Any]:
    root: dict[str, Any] = {}
    for p in PARAMS:
        *groups, leaf = p.path.split(".")
        node = root
        for g in groups:
            node = node.setdefault(g, {})
        node[leaf] = _Leaf(param_schema(p, profile))
    return root


def _object(children: dict[str, Any], profile: str, description: str | None = None) -> dict[str, Any]:
    props = {}
    for name, child in children.items():
        props[name] = dict(child) if isinstance(child, _Leaf) else \
            _object(child, profile, f"Parameters of the `{name}` group.")
    schema: dict[str, Any] = {"type": "object"}
    if description:
        schema["description"] = description
    schema["properties"] = props
    if profile == "llm":
        schema["required"] = list(props)
    schema["additionalProperties"] = False
    return schema


def body_schema_object(profile: str = "standard") -> dict[str, Any]:
    props = {}
    for m in MEASUREMENTS:
        props[m.name] = {"type": "number", "minimum": m.low, "maximum": m.high,
                         "description": f"{m.description} In {m.unit}, plausible {m.low} to {m.high}."}
    schema: dict[str, Any] = {
        "type": "object",
        "description": "Body measurements in centimetres and degrees (GarmentCode's 26)."
                       + ("" if profile == "llm" else
                          f" Only {ANCHOR} is required: the measurements left out are estimated from those given."),
        "properties": props,
        "required": [m.name for m in MEASUREMENTS] if profile == "llm" else [ANCHOR],
        "additionalProperties": False,
    }
    if profile == "standard":
        derived = ", ".join(d.name for d in DERIVED)
        schema["patternProperties"] = {"^_": {"type": "number", "description":
                                              f"Derived values ({derived}) are recomputed and ignored."}}
    return schema


def design_schema(profile: str = "standard") -> dict[str, Any]:
    if profile not in PROFILES:
        raise ValueError(f"unknown profile {profile!r}")
    design = _object(_tree(profile), profile,
                     "The 122 GarmentCode design parameters, grouped as in GarmentCode's design files.")
    schema: dict[str, Any] = {
        "$schema": DIALECT,
        "$id": f"https://d2gc.dev/schemas/design{'.llm' if profile == 'llm' else ''}.schema.json",
        "title": "d2gc design" + (" (LLM output contract)" if profile == "llm" else ""),
        "description": ("A garment design for d2gc: GarmentCode's design parameters under `design`. "
                        + ("Every parameter must be given." if profile == "llm" else
                           "Omitted parameters take their defaults; an optional `body` gives the measurements.")),
        "type": "object",
        "properties": {"design": design},
        "required": ["design"],
        "additionalProperties": False,
    }
    if profile == "standard":
        schema["properties"]["body"] = {"$ref": "#/$defs/body"}
        schema["properties"]["allowance"] = allowance_schema_object()
        schema["$defs"] = {"body": body_schema_object(profile)}
    return schema


def allowance_schema_object() -> dict[str, Any]:
    """The optional ``allowance:`` section of a design (d2gc.inputs.allowance_section, docs/print.md)."""
    cm = {"type": "number", "minimum": 0, "maximum": ALLOWANCE_MAX_CM}
    return {
        "type": "object",
        "description": "Seam allowances of the printed pattern (pdf, aama, cutlist, marked svg), in cm. "
                       "--seam-allowance and --hem-allowance take precedence over seam and hem.",
        "properties": {
            "seam": {**cm, "description": "every seam's allowance (default 1 cm)"},
            "hem": {**cm, "description": "every hem's allowance (default 3 cm)"},
            "edges": {"type": "object", "description": "single edges: \"panel/edge\" (the edge's index in the "
                                                       "pattern JSON's edges list, from 0, or its label) -> cm",
                      "propertyNames": {"pattern": "^.+/[^/]+$"}, "additionalProperties": cm},
        },
        "additionalProperties": False,
    }


def body_schema(profile: str = "standard") -> dict[str, Any]:
    if profile not in PROFILES:
        raise ValueError(f"unknown profile {profile!r}")
    return {
        "$schema": DIALECT,
        "$id": f"https://d2gc.dev/schemas/body{'.llm' if profile == 'llm' else ''}.schema.json",
        "title": "d2gc body measurements",
        "type": "object",
        "properties": {"body": body_schema_object(profile)},
        "required": ["body"],
        "additionalProperties": False,
    }


SCHEMAS = {
    "design.schema.json": lambda: design_schema("standard"),
    "design.llm.schema.json": lambda: design_schema("llm"),
    "body.schema.json": lambda: body_schema("standard"),
    "body.llm.schema.json": lambda: body_schema("llm"),
    "diagnostics.schema.json": diagnostics_schema,
}
"""The committed files under schemas/, by file name."""


def dumps(schema: dict[str, Any]) -> str:
    return json.dumps(schema, indent=2, ensure_ascii=False) + "\n"


def write_all(folder: str) -> list[str]:
    """Regenerate the committed schema files (``python -m d2gc.inputs.schema schemas``)."""
    from pathlib import Path
    out = []
    for name, build in SCHEMAS.items():
        path = Path(folder) / name
        path.write_text(dumps(build()), encoding="utf-8")
        out.append(str(path))
    return out


if __name__ == "__main__":
    import sys
    for written in write_all(sys.argv[1] if len(sys.argv) > 1 else "schemas"):
        print(written)
