"""The JSON Schema (2020-12) of the diagnostics report: what ``d2gc validate``, ``compile`` and
``body`` print with ``--format json`` (:func:`d2gc.diagnostics.render.json_report`).

One diagnostic (``#/$defs/diagnostic``) is the same wherever it appears (the drape report and
``d2gc lint``'s JSON hold the same objects), so a tool or an agent can reference it alone. Its
repair fields have one shape for every code: ``ctx.params`` (the design parameters involved),
``ctx.suggestions`` (``{param, value, from}`` changes that repair the design, nearest first) and
``pointer`` (where to change the input). Committed as ``schemas/diagnostics.schema.json``.
"""

from __future__ import annotations

from typing import Any

from d2gc.diagnostics.record import SUGGESTION_KEYS, Severity
from d2gc.diagnostics.render import JSON_FORMAT_VERSION

DIALECT = "https://json-schema.org/draft/2020-12/schema"
CODE_PATTERN = r"^[a-z][a-z0-9]*(-[a-z0-9]+)+$"
_NULLABLE_TEXT = {"type": ["string", "null"]}
_VALUE = {"type": ["number", "string", "boolean", "null"]}


def _line(what: str) -> dict[str, Any]:
    return {"type": ["integer", "null"], "minimum": 1, "description": f"{what} (1-based); null when unknown."}


def _location() -> dict[str, Any]:
    return {
        "type": "object",
        "description": "A place: a span in a file and, in a YAML or JSON document, a JSON pointer. Any part "
                       "may be unknown (null).",
        "properties": {
            "file": {**_NULLABLE_TEXT, "description": "The file, as given on the command line; null for an input "
                                                      "that is no file."},
            "line": _line("The first line"),
            "column": _line("The first column"),
            "end_line": _line("The last line"),
            "end_column": _line("The column just past the span"),
            "pointer": {**_NULLABLE_TEXT, "description": "A JSON pointer (RFC 6901) into the document, e.g. "
                                                         "/design/sleeve/length."},
        },
        "required": ["file", "line", "column", "end_line", "end_column", "pointer"],
        "additionalProperties": False,
    }


def _suggestion(pair: bool) -> dict[str, Any]:
    props: dict[str, Any] = {
        "param": {"type": "string", "description": "The design parameter to change, as a dotted path "
                                                   "(sleeve.length)."},
        "value": {**_VALUE, "description": "The value to give it: one that repairs the design (for a compile "
                                           "error, compiled and found to build)."},
        "from": {**_VALUE, "description": "Its value now."},
    }
    if pair:
        props["with"] = {"type": "array", "items": {"$ref": "#/$defs/change"},
                         "description": "Changes that repair the design only together with this one."}
    return {
        "type": "object",
        "description": "A change that repairs the design." if pair else "One change of a pair.",
        "properties": props,
        "required": list(SUGGESTION_KEYS),
        "additionalProperties": False,
    }


def _diagnostic() -> dict[str, Any]:
    return {
        "type": "object",
        "description": "One problem: a stable code (`d2gc explain CODE`), what happened, where, how to fix it, "
                       "and the numbers.",
        "properties": {
            "code": {"type": "string", "pattern": CODE_PATTERN, "description": "A registered code (docs/codes.md)."},
            "severity": {"enum": [s.value for s in Severity], "description": "A code has one severity."},
            "message": {"type": "string", "minLength": 1},
            "location": {"$ref": "#/$defs/location"},
            "pointer": {**_NULLABLE_TEXT, "description": "Where to change the input: location.pointer or, for a "
                                                         "diagnostic located in a garment program, the pointer "
                                                         "of the first design value that led there."},
            "hint": {**_NULLABLE_TEXT, "description": "What to do, in words."},
            "ctx": {
                "type": "object",
                "description": "The values the message was made from; besides the two entries every diagnostic "
                               "has, the entries of each code are documented with it (docs/codes.md).",
                "properties": {
                    "params": {"type": "array", "items": {"type": "string"},
                               "description": "The parameters involved, as dotted paths (design parameters; "
                                              "body.* for a measurement a rule reads)."},
                    "suggestions": {"type": "array", "items": {"$ref": "#/$defs/suggestion"},
                                    "description": "Changes that repair the design, nearest first."},
                },
                "required": ["params", "suggestions"],
                "additionalProperties": True,
            },
            "related": {"type": "array", "items": {"$ref": "#/$defs/location"},
                        "description": "For a diagnostic located in a garment program: the places of the "
                                       "design parameters involved."},
        },
        "required": ["code", "severity", "message", "location", "pointer", "hint", "ctx", "related"],
        "additionalProperties": False,
    }


def _file() -> dict[str, Any]:
    return {
        "type": "object",
        "description": "One input and its diagnostics.",
        "properties": {
            "path": {**_NULLABLE_TEXT, "description": "The input's path; null for standard input."},
            "kind": {**_NULLABLE_TEXT, "description": "design, body or program; null for a document that is "
                                                      "neither a design nor a body."},
            "diagnostics": {"type": "array", "items": {"$ref": "#/$defs/diagnostic"}},
            "written": {"type": "array", "items": {"type": "string"},
                        "description": "The files made from this input, where the command writes files."},
        },
        "required": ["path", "kind", "diagnostics"],
        "additionalProperties": False,
    }


def _count(what: str) -> dict[str, Any]:
    return {"type": "integer", "minimum": 0, "description": f"The number of {what}."}


def diagnostics_schema() -> dict[str, Any]:
    """The schema of the diagnostics report, with each part under ``$defs``."""
    return {
        "$schema": DIALECT,
        "$id": "https://d2gc.dev/schemas/diagnostics.schema.json",
        "title": "d2gc diagnostics report",
        "description": "What `d2gc validate`, `d2gc compile` and `d2gc body` print with `--format json`.",
        "type": "object",
        "properties": {
            "version": {"const": JSON_FORMAT_VERSION, "description": "The report format's version."},
            "files": {"type": "array", "items": {"$ref": "#/$defs/file"}},
            "summary": {
                "type": "object",
                "properties": {"errors": _count("errors"), "warnings": _count("warnings"), "infos": _count("infos")},
                "required": ["errors", "warnings", "infos"],
                "additionalProperties": False,
            },
        },
        "required": ["version", "files", "summary"],
        "additionalProperties": False,
        "$defs": {
            "file": _file(),
            "diagnostic": _diagnostic(),
            "location": _location(),
            "suggestion": _suggestion(pair=True),
            "change": _suggestion(pair=False),
        },
    }
