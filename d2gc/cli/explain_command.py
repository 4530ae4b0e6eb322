"""``d2gc explain``: what a diagnostic code means, or the list of every code."""

from __future__ import annotations

import argparse
import json

from d2gc.cli.app import EXIT_OK, Streams, UsageError
from d2gc.diagnostics.codes import Code, explain, registry
from d2gc.diagnostics.render import JSON_FORMAT_VERSION
from d2gc.inputs.value_checks import suggest


def configure_explain(p: argparse.ArgumentParser) -> None:
    p.add_argument("code", nargs="?", metavar="CODE", help="a diagnostic code, e.g. out-of-range")
    p.add_argument("--list", action="store_true", help="list every code with its severity and title")
    p.add_argument("--format", choices=("text", "json"), default="text",
                   help="text (default) or json: the code's entry, or with --list every entry")


def _code_json(entry: Code) -> dict:
    return {"code": entry.code, "severity": entry.severity.value, "title": entry.title,
            "explanation": entry.explanation, "hint": entry.default_hint}


def _json_text(payload: dict) -> str:
    return json.dumps(payload, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def run_explain(args: argparse.Namespace, streams: Streams) -> int:
    if args.list or not args.code:
        entries = list(registry().values())
        if args.format == "json":
            streams.stdout.write(_json_text({"version": JSON_FORMAT_VERSION, "codes": [_code_json(e) for e in entries]}))
        else:
            for entry in entries:
                streams.stdout.write(f"{entry.code:40} {entry.severity.value:8} {entry.title}\n")
        return EXIT_OK
    entry = registry().get(args.code)
    if entry is None:
        close = suggest(args.code, registry())
        extra = f"; did you mean {' or '.join(close)}?" if close else "; `d2gc explain --list` lists them"
        raise UsageError(f"unknown diagnostic code {args.code!r}{extra}")
    if args.format == "json":
        streams.stdout.write(_json_text({"version": JSON_FORMAT_VERSION, **_code_json(entry)}))
    else:
        streams.stdout.write(explain(args.code) + "\n")
    return EXIT_OK
