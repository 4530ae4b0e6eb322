"""d2gc's JSON Schemas in each provider's structured-output dialect.

Providers accept different subsets of JSON Schema for structured output, and a schema with a
keyword outside the subset is refused (OpenAI, Anthropic: HTTP 400) or silently loosened
(Gemini ignores what it does not know). These pure functions rewrite a schema (2020-12, as
:mod:`d2gc.inputs.schema` writes them) into what each accepts, keeping every constraint a
provider cannot enforce as words in the ``description``, where the model still reads it.
They never change the input.

* ``openai``: Structured Outputs with ``strict: true``. Every object lists all its properties
  in ``required`` and has ``additionalProperties: false``; a property that was optional
  becomes nullable instead (the provider's way of saying "may be absent"). ``$schema``,
  ``$id`` and ``title`` are dropped (wire metadata), ``oneOf`` becomes ``anyOf``, and
  keywords outside the strict subset (``default``, ``x-*``, ``patternProperties`` ...) are
  dropped, their meaning stated in the description.
* ``anthropic``: no numeric or length bounds (``minimum``, ``maximum``, ``exclusive*``,
  ``multipleOf``, ``minLength``, ``maxLength``, ``minItems`` above 1, ``maxItems``): they move
  into the description; every object gets ``additionalProperties: false``; ``required`` is
  kept as it is.
* ``gemini``: ``responseJsonSchema``: the keywords Gemini reads are kept (bounds included),
  ``oneOf`` becomes ``anyOf``, others move into the description.
"""

from __future__ import annotations

import json
from typing import Any, Callable, Mapping

# Keywords each dialect passes through unchanged. Structural keywords (properties, items,
# $defs, anyOf ...) are listed too: their children are rewritten recursively.
_OPENAI_KEEP = frozenset({
    "type", "description", "enum", "const", "properties", "required", "additionalProperties", "items",
    "anyOf", "$defs", "$ref", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "multipleOf",
    "pattern", "format", "minItems", "maxItems",
})
_ANTHROPIC_KEEP = frozenset({
    "type", "description", "title", "enum", "const", "properties", "required", "additionalProperties",
    "items", "anyOf", "allOf", "$defs", "$ref", "default", "format", "minItems",
})
_GEMINI_KEEP = frozenset({
    "$id", "$defs", "$ref", "$anchor", "type", "format", "title", "description", "enum", "items", "prefixItems",
    "minItems", "maxItems", "minimum", "maximum", "anyOf", "properties", "additionalProperties", "required",
})

# what no provider needs on the wire: schema metadata and d2gc's own annotations
_WIRE_METADATA = frozenset({"$schema", "$id", "title"})

# keywords whose value is a schema, a list of schemas, or a mapping of names to schemas
_SUBSCHEMA = frozenset({"items", "additionalProperties", "not", "contains", "if", "then", "else"})
_SUBSCHEMA_LISTS = frozenset({"anyOf", "allOf", "oneOf", "prefixItems"})
_SUBSCHEMA_MAPS = frozenset({"properties", "$defs", "patternProperties"})

# how a dropped keyword reads in a description
_WORDS = {
    "minimum": "minimum {}", "maximum": "maximum {}", "exclusiveMinimum": "greater than {}",
    "exclusiveMaximum": "less than {}", "multipleOf": "a multiple of {}", "minLength": "at least {} characters",
    "maxLength": "at most {} characters", "minItems": "at least {} items", "maxItems": "at most {} items",
    "pattern": "matching the pattern {}", "default": "default {}", "uniqueItems": "items unique: {}",
}


def _spelled(keyword: str, value: Any) -> str | None:
    """The words for a dropped keyword, or None for one that carries no constraint."""
    if keyword.startswith("x-") or keyword in _WIRE_METADATA or keyword in ("examples", "$comment"):
        return None
    text = json.dumps(value, ensure_ascii=False)
    return _WORDS.get(keyword, keyword + ": {}").format(text)


def _with_words(schema: dict[str, Any], words: list[str]) -> dict[str, Any]:
    if not words:
        return schema
    note = "(" + "; ".join(words) + ")"
    described = schema.get("description")
    schema["description"] = f"{described} {note}" if described else note
    return schema


def _rewrite(schema: Any, keep: frozenset[str], visit: Callable[[dict, Mapping], dict]) -> Any:
    """``schema`` with keywords outside ``keep`` turned into words, children first, then
    ``visit(new, original)`` applied to every object schema."""
    if not isinstance(schema, Mapping):
        return schema
    out: dict[str, Any] = {}
    words: list[str] = []
    for keyword, value in schema.items():
        if keyword == "oneOf" and "anyOf" in keep:
            keyword = "anyOf"  # exactly-one is a union the providers only know as any-of
        if keyword not in keep:
            spelled = _spelled(keyword, value)
            words += [spelled] if spelled else []
            continue
        out[keyword] = _rewrite_child(keyword, value, keep, visit)
    return visit(_with_words(out, words), schema)


def _rewrite_child(keyword: str, value: Any, keep: frozenset[str], visit) -> Any:
    if keyword in _SUBSCHEMA_MAPS and isinstance(value, Mapping):
        return {name: _rewrite(child, keep, visit) for name, child in value.items()}
    if keyword in _SUBSCHEMA_LISTS and isinstance(value, list):
        return [_rewrite(child, keep, visit) for child in value]
    if keyword in _SUBSCHEMA and isinstance(value, Mapping):
        return _rewrite(value, keep, visit)
    return json.loads(json.dumps(value))  # a plain copy: the result shares nothing with the input


def _is_object(schema: Mapping[str, Any]) -> bool:
    kind = schema.get("type")
    return kind == "object" or (isinstance(kind, list) and "object" in kind) or "properties" in schema


def _nullable(schema: dict[str, Any]) -> dict[str, Any]:
    """``schema`` that also accepts null: how strict mode says a property may be left out."""
    kind = schema.get("type")
    if isinstance(kind, str) and "$ref" not in schema:
        out = {**schema, "type": [kind, "null"]}
    elif isinstance(kind, list) and "$ref" not in schema:
        out = {**schema, "type": kind if "null" in kind else [*kind, "null"]}
    else:
        return {"anyOf": [schema, {"type": "null"}]}
    if "enum" in out and None not in out["enum"]:
        out["enum"] = [*out["enum"], None]
    return out


def _openai_object(schema: dict[str, Any], original: Mapping[str, Any]) -> dict[str, Any]:
    if not _is_object(schema):
        return schema
    props = schema.get("properties", {})
    required = set(original.get("required", ()))
    schema["properties"] = {name: child if name in required else _nullable(child) for name, child in props.items()}
    schema["required"] = list(props)
    schema["additionalProperties"] = False
    return schema


def _closed_object(schema: dict[str, Any], original: Mapping[str, Any]) -> dict[str, Any]:
    if _is_object(schema):
        schema["additionalProperties"] = False
    return schema


def _anthropic_node(schema: dict[str, Any], original: Mapping[str, Any]) -> dict[str, Any]:
    # Anthropic takes minItems of 0 or 1 only: a larger count is a constraint in words
    if schema.get("minItems", 0) > 1:
        _with_words(schema, [_spelled("minItems", schema.pop("minItems"))])
    return _closed_object(schema, original)


def _unchanged(schema: dict[str, Any], original: Mapping[str, Any]) -> dict[str, Any]:
    return schema


def openai_strict(schema: Mapping[str, Any]) -> dict[str, Any]:
    """``schema`` for OpenAI Structured Outputs (``response_format.json_schema.schema`` with
    ``strict: true``); also what vLLM, llama.cpp's server, Ollama and LM Studio accept."""
    return _rewrite(schema, _OPENAI_KEEP, _openai_object)


def anthropic(schema: Mapping[str, Any]) -> dict[str, Any]:
    """``schema`` for Anthropic's structured outputs (``output_format`` / a tool's input schema)."""
    return _rewrite(schema, _ANTHROPIC_KEEP, _anthropic_node)


def gemini(schema: Mapping[str, Any]) -> dict[str, Any]:
    """``schema`` for Gemini's ``generationConfig.responseJsonSchema``."""
    return _rewrite(schema, _GEMINI_KEEP, _unchanged)


DIALECTS: dict[str, Callable[[Mapping[str, Any]], dict[str, Any]]] = {
    "openai": openai_strict,
    "anthropic": anthropic,
    "gemini": gemini,
}
"""Each provider's dialect by name (``d2gc schema --dialect``)."""


def in_dialect(schema: Mapping[str, Any], dialect: str) -> dict[str, Any]:
    """``schema`` in ``dialect``; ``ValueError`` for a dialect not in :data:`DIALECTS`."""
    try:
        convert = DIALECTS[dialect]
    except KeyError:
        raise ValueError(f"unknown schema dialect {dialect!r}; one of: {', '.join(DIALECTS)}") from None
    return convert(schema)
