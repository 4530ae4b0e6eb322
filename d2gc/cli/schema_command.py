"""``d2gc schema``: the JSON Schema of designs or bodies, optionally in a provider's structured-output dialect."""

from __future__ import annotations

import argparse
from pathlib import Path

from d2gc.agents.dialects import DIALECTS, in_dialect
from d2gc.cli.app import EXIT_OK, Streams, write_atomic
from d2gc.inputs.schema import PROFILES, body_schema, design_schema, dumps


def configure_schema(p: argparse.ArgumentParser) -> None:
    p.add_argument("which", choices=("design", "body"), help="which schema")
    p.add_argument("--profile", choices=PROFILES, default="standard",
                   help="standard (editors, validators) or llm (a strict output contract for an LLM)")
    p.add_argument("--dialect", choices=tuple(DIALECTS),
                   help="rewrite the schema into a provider's structured-output dialect (for the wire)")
    p.add_argument("-o", "--output", help="output file (default: standard output)")


def run_schema(args: argparse.Namespace, streams: Streams) -> int:
    schema = (design_schema if args.which == "design" else body_schema)(args.profile)
    if args.dialect:
        schema = in_dialect(schema, args.dialect)
    text = dumps(schema)
    if args.output:
        write_atomic(Path(args.output), text.encode("utf-8"))
    else:
        streams.stdout.write(text)
    return EXIT_OK
