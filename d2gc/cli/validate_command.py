"""``d2gc validate`` and ``d2gc normalize``: design and body files checked, and a design written out in full."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from d2gc.cli.app import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, STDIN_ARG, Streams, UsageError, check_input, \
    stdin_once, write_atomic
from d2gc.cli.commands import load_body_option
from d2gc.diagnostics import Diagnostic, has_errors
from d2gc.diagnostics.render import format_summary, format_text, json_report, summary_counts
from d2gc.inputs import block_yaml
from d2gc.inputs.documents import expand_paths, iter_checked, refused_file


def _print_diagnostics(streams: Streams, items: list[tuple[str | None, tuple[Diagnostic, ...], str | None]],
                       fmt: str, kinds: list[str | None]) -> None:
    if fmt == "json":
        streams.stdout.write(json_report([{"path": p, "kind": k, "diagnostics": list(d)}
                                          for (p, d, _), k in zip(items, kinds)]))
        return
    for _, diagnostics, source in items:
        for d in diagnostics:
            streams.stdout.write(format_text(d, source) + "\n")
    all_diags = [d for _, ds, _ in items for d in ds]
    streams.stdout.write(format_summary(summary_counts(all_diags), len(items)) + "\n")


# --- validate ----------------------------------------------------------------------------

def configure_validate(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", nargs="+", metavar="PATH",
                   help="design or body files, folders, or glob patterns; - reads one document from standard input")
    p.add_argument("--body", help="body file for the rules that depend on measurements (default: mean body)")
    p.add_argument("--format", choices=("text", "json"), default="text", help="output format (default text)")


def run_validate(args: argparse.Namespace, streams: Streams) -> int:
    stdin_once(args.paths)
    body, body_problems = load_body_option(args.body)
    if has_errors(body_problems):
        _print_diagnostics(streams, [(args.body, tuple(body_problems), None)], args.format, ["body"])
        return EXIT_USAGE
    checked, missing = [], []
    for arg in args.paths:  # in the order given, standard input where its `-` stands
        if arg == STDIN_ARG:
            checked.append(check_input(arg, streams, body))
            continue
        expansion = expand_paths([arg])
        missing += expansion.missing
        from_folder = set() if Path(arg).is_file() else set(expansion.files)
        checked += iter_checked(expansion.files, from_folder=from_folder, default_body=body)
        checked += [refused_file(d) for d in expansion.refused]
    for path in missing:
        streams.stderr.write(f"d2gc: no such file or folder: {path}\n")
    _print_diagnostics(streams, [(c.path, c.diagnostics, c.source) for c in checked], args.format,
                       [c.kind for c in checked])
    if missing or any(c.io_failure for c in checked):
        return EXIT_USAGE
    return EXIT_ERRORS if any(not c.ok for c in checked) else EXIT_OK


# --- normalize ---------------------------------------------------------------------------

def configure_normalize(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", metavar="FILE",
                   help="a design file (GarmentCode's format or the plain one); - reads standard input")
    p.add_argument("--to", choices=("plain", "garmentcode"), default="plain",
                   help="output format: plain values (default) or GarmentCode's {v, range, type} leaves")
    p.add_argument("--sparse", action="store_true",
                   help="plain format only: just the values that differ from the defaults (GarmentCode's loader "
                        "needs every parameter, so --to garmentcode always writes them all)")
    p.add_argument("--json", action="store_true", help="write JSON instead of YAML")
    p.add_argument("-o", "--output", help="output file (default: standard output); never the input file")
    p.add_argument("--format", choices=("text", "json"), default="text", help="diagnostics format")


def _dump_document(data: dict, as_json: bool) -> str:
    if as_json:
        return json.dumps(data, indent=2, ensure_ascii=False) + "\n"
    return block_yaml.dump(data)


def run_normalize(args: argparse.Namespace, streams: Streams) -> int:
    if args.sparse and args.to == "garmentcode":
        raise UsageError("--sparse applies to --to plain only: GarmentCode's loader reads every parameter "
                         "of a design, so its format is always written in full")
    checked = check_input(args.file, streams)
    if not checked.ok or checked.design is None:
        if checked.ok and checked.kind != "design":
            streams.stderr.write(f"d2gc: {args.file} is not a design (kind: {checked.kind})\n")
            return EXIT_USAGE
        _print_diagnostics(streams if args.format == "json" else Streams(streams.stderr, streams.stderr),
                           [(checked.path, checked.diagnostics, checked.source)], args.format, [checked.kind])
        return EXIT_USAGE if checked.io_failure else EXIT_ERRORS
    design = checked.design
    data = design.to_gc() if args.to == "garmentcode" else design.to_plain(sparse=args.sparse)
    if checked.body is not None:
        data["body"] = dict(checked.body.to_gc()["body"])
    if checked.allowance is not None:
        data["allowance"] = checked.allowance.to_data()
    text = _dump_document(data, args.json)
    for d in checked.diagnostics:
        streams.stderr.write(format_text(d, checked.source) + "\n")
    if args.output:
        inputs = [] if args.file == STDIN_ARG else [Path(args.file)]
        write_atomic(Path(args.output), text.encode("utf-8"), protect=inputs)
    else:
        streams.stdout.write(text)
    return EXIT_OK
