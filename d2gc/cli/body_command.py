"""``d2gc body``: print a full body file, the embedded default one or a completed partial one.

``d2gc body --example`` prints the default body (GarmentCode's mean_all) with every
measurement described; ``d2gc body FILE --complete`` prints FILE's body with the
measurements it leaves out estimated (``d2gc.inputs.body_estimate``) and marked. The output
reads back as the same body.
"""

from __future__ import annotations

import argparse
import textwrap
from pathlib import Path

from d2gc.cli.app import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, STDIN_ARG, STDIN_NAME, Streams, UsageError, write_atomic
from d2gc.diagnostics import Diagnostic
from d2gc.diagnostics.render import format_text, json_report
from d2gc.inputs.body import BY_NAME, MEASUREMENTS, Body, default_body, read_body
from d2gc.inputs.source import MAX_BYTES, Document, load_bytes, load_path

COMMENT_WIDTH = 96
ESTIMATED_MARK = "# estimated"

EXAMPLE_HEADER = """\
A d2gc body: GarmentCode's 26 body measurements, in centimetres and degrees.
These are the embedded default body's, GarmentCode's mean_all (MIT licence,
(c) 2024 Maria Korosteleva). Only `height` is required: the measurements left out are
estimated from the ones given (`d2gc explain body-estimated`). Use the file with
`d2gc compile DESIGN --body FILE`, as a body.yaml beside the designs, or paste its
`body:` section into a design file."""


def configure_body(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", nargs="?", metavar="FILE",
                   help="with --complete: a body file, or a design file with a `body:` section (- reads standard input)")
    mode = p.add_mutually_exclusive_group(required=True)
    mode.add_argument("--example", action="store_true", help="print the embedded default body, every measurement "
                                                              "described")
    mode.add_argument("--complete", action="store_true", help="print FILE's body with the measurements it leaves out "
                                                               "estimated, each marked `# estimated`")
    p.add_argument("-o", "--output", help="output file (default: standard output); never the input file")
    p.add_argument("--diagnostics", choices=("text", "json"), default="text",
                   help="format of the diagnostics, on standard error (default text)")


def run_body(args: argparse.Namespace, streams: Streams) -> int:
    if args.example:
        if args.file:
            raise UsageError(f"--example prints the default body and reads no file (got {args.file}); "
                             "to complete a file, use `d2gc body FILE --complete`")
        return _emit(body_file_text(default_body(), EXAMPLE_HEADER), args, streams)
    if not args.file:
        raise UsageError("--complete needs FILE: a body file, or a design file with a `body:` section")
    doc, problems = _load(args.file, streams)
    body = None
    if doc is not None:
        body, found = read_body(doc)
        problems += found
    _report(streams, args, problems, doc)
    if body is None:
        return EXIT_USAGE if doc is None and _unreadable(problems) else EXIT_ERRORS
    return _emit(body_file_text(body, completed_header(args.file, body)), args, streams)


def _load(name: str, streams: Streams) -> tuple[Document | None, list[Diagnostic]]:
    if name != STDIN_ARG:
        return load_path(name)
    return load_bytes(streams.read_stdin(MAX_BYTES + 1), STDIN_NAME)


def _unreadable(problems: list[Diagnostic]) -> bool:
    return any(p.code in ("file-not-found", "file-unreadable") for p in problems)


def _report(streams: Streams, args: argparse.Namespace, problems: list[Diagnostic], doc: Document | None) -> None:
    if args.diagnostics == "json":
        path = STDIN_NAME if args.file == STDIN_ARG else args.file
        streams.stderr.write(json_report([{"path": path, "kind": "body", "diagnostics": problems}]))
        return
    for d in problems:
        streams.stderr.write(format_text(d, doc.text if doc is not None else None) + "\n")


def _emit(text: str, args: argparse.Namespace, streams: Streams) -> int:
    if args.output:
        protect = [Path(args.file)] if args.file and args.file != STDIN_ARG else []
        write_atomic(Path(args.output), text.encode("utf-8"), protect=protect)
    else:
        streams.stdout.write(text)
    return EXIT_OK


# --- the body file ----------------------------------------------------------------------------

def completed_header(source: str, body: Body) -> str:
    given = len(body.measurements) - len(body.estimated)
    if not body.estimated:
        return (f"A d2gc body: GarmentCode's body measurements, in centimetres and degrees, from {source}.\n"
                f"All {given} were given; none was estimated.")
    return (f"A d2gc body: GarmentCode's body measurements, in centimetres and degrees, completed from\n"
            f"{source}: {given} given, {len(body.estimated)} estimated from GarmentCode's mean bodies, scaled "
            f"to the\nmeasurements given, and marked `{ESTIMATED_MARK}` (`d2gc explain body-estimated`). "
            f"Measure the\nestimated ones the garment depends on and replace them.")


def format_value(value: float) -> str:
    """A measurement as YAML: the shortest text that reads back as the same float."""
    return str(int(value)) if float(value).is_integer() else repr(float(value))


def _comment(text: str, indent: str) -> list[str]:
    return [f"{indent}# {line}" for line in textwrap.wrap(text, COMMENT_WIDTH - len(indent) - 2)]


def _described(name: str) -> str:
    spec = BY_NAME[name]
    return f"{spec.description} {spec.unit}, plausible {spec.low:g} to {spec.high:g}."


def body_file_text(body: Body, header: str) -> str:
    """A body file: a comment header, then ``body:`` with each measurement described above it,
    in GarmentCode's order; the estimated ones marked."""
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    lines.append("body:")
    for m in MEASUREMENTS:
        if m.name not in body.measurements:
            continue
        lines += _comment(_described(m.name), "  ")
        mark = f"  {ESTIMATED_MARK}" if m.name in body.estimated else ""
        lines.append(f"  {m.name}: {format_value(body.measurements[m.name])}{mark}")
    return "\n".join(lines) + "\n"
