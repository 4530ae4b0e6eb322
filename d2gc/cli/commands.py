"""The subcommands of ``d2gc``, each a (configure, handler) pair in the COMMANDS registry.

Handlers only parse arguments, call the pure core and print; they return an exit code.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import yaml

from d2gc.cli import body_command, compile_command, lint_command, stats_command
from d2gc.cli import design_command
from d2gc.cli.app import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, STDIN_ARG, Command, Streams, UsageError, check_input, \
    stdin_once, write_atomic
from d2gc.diagnostics.codes import Code, explain, registry
from d2gc.diagnostics import Diagnostic, has_errors
from d2gc.diagnostics.render import JSON_FORMAT_VERSION, format_summary, format_text, json_report, summary_counts
from d2gc.inputs.body import Body, read_body
from d2gc.inputs.documents import expand_paths, iter_checked, refused_file
from d2gc.inputs.schema import PROFILES, body_schema, design_schema, dumps
from d2gc.agents.dialects import DIALECTS, in_dialect
from d2gc.inputs.source import load_path
from d2gc.inputs.value_checks import suggest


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


def load_body_option(path: str | None) -> tuple[Body | None, list[Diagnostic]]:
    """The body given with --body, or (None, []) to use the embedded default."""
    if path is None:
        return None, []
    doc, problems = load_path(path)
    if doc is None:
        return None, problems
    body, found = read_body(doc)
    return body, problems + found


# --- drape (the simulator is imported only when a drape runs) ----------------------------

def _configure_drape(p: argparse.ArgumentParser) -> None:
    from d2gc.cli.drape_command import configure
    configure(p)


def _drape(args: argparse.Namespace, streams: Streams) -> int:
    from d2gc.cli.drape_command import drape_command
    return drape_command(args, streams.stdout, streams.stderr)


# --- fit (the drape is imported only when a fit runs) -------------------------------------

def _configure_fit(p: argparse.ArgumentParser) -> None:
    from d2gc.cli.fit_command import configure_fit
    configure_fit(p)


def _fit(args: argparse.Namespace, streams: Streams) -> int:
    from d2gc.cli.fit_command import run_fit
    return run_fit(args, streams)


# --- validate ----------------------------------------------------------------------------

def _configure_validate(p: argparse.ArgumentParser) -> None:
    p.add_argument("paths", nargs="+", metavar="PATH",
                   help="design or body files, folders, or glob patterns; - reads one document from standard input")
    p.add_argument("--body", help="body file for the rules that depend on measurements (default: mean body)")
    p.add_argument("--format", choices=("text", "json"), default="text", help="output format (default text)")


def _validate(args: argparse.Namespace, streams: Streams) -> int:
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

def _configure_normalize(p: argparse.ArgumentParser) -> None:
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
    return yaml.safe_dump(data, sort_keys=False, allow_unicode=True, default_flow_style=False)


def _normalize(args: argparse.Namespace, streams: Streams) -> int:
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


# --- schema ------------------------------------------------------------------------------

def _configure_schema(p: argparse.ArgumentParser) -> None:
    p.add_argument("which", choices=("design", "body"), help="which schema")
    p.add_argument("--profile", choices=PROFILES, default="standard",
                   help="standard (editors, validators) or llm (a strict output contract for an LLM)")
    p.add_argument("--dialect", choices=tuple(DIALECTS),
                   help="rewrite the schema into a provider's structured-output dialect (for the wire)")
    p.add_argument("-o", "--output", help="output file (default: standard output)")


def _schema(args: argparse.Namespace, streams: Streams) -> int:
    schema = (design_schema if args.which == "design" else body_schema)(args.profile)
    if args.dialect:
        schema = in_dialect(schema, args.dialect)
    text = dumps(schema)
    if args.output:
        write_atomic(Path(args.output), text.encode("utf-8"))
    else:
        streams.stdout.write(text)
    return EXIT_OK


# --- explain -----------------------------------------------------------------------------

def _configure_explain(p: argparse.ArgumentParser) -> None:
    p.add_argument("code", nargs="?", metavar="CODE", help="a diagnostic code, e.g. out-of-range")
    p.add_argument("--list", action="store_true", help="list every code with its severity and title")
    p.add_argument("--format", choices=("text", "json"), default="text",
                   help="text (default) or json: the code's entry, or with --list every entry")


def _code_json(entry: Code) -> dict:
    return {"code": entry.code, "severity": entry.severity.value, "title": entry.title,
            "explanation": entry.explanation, "hint": entry.default_hint}


def _explain(args: argparse.Namespace, streams: Streams) -> int:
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


def _json_text(payload: dict) -> str:
    return json.dumps(payload, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


COMMANDS: tuple[Command, ...] = (
    Command("compile", "compile designs to sewing patterns (GarmentCode JSON, SVG, DXF)",
            compile_command.configure_compile, compile_command.run_compile),
    Command("check", "lint garment programs (syntax, names, types and units, bounds)",
            compile_command.configure_check, compile_command.run_check),
    Command("drape", "drape a design or a GarmentCode pattern on a body (Newton cloth on Warp)",
            _configure_drape, _drape),
    Command("fit", "loosen a design where its drape is tight (contact pressure and strain per panel), "
            "drape again, report before and after", _configure_fit, _fit),
    Command("validate", "check design and body files (exit 0 clean, 1 errors, 2 usage/I/O)",
            _configure_validate, _validate),
    Command("normalize", "write the effective full design (plain or GarmentCode format)",
            _configure_normalize, _normalize),
    Command("schema", "print the JSON Schema of designs or bodies", _configure_schema, _schema),
    Command("body", "print a full body file: the default body (--example) or FILE's body completed from the "
            "measurements it gives (--complete)", body_command.configure_body, body_command.run_body),
    Command("explain", "explain a diagnostic code", _configure_explain, _explain),
    Command("lint", "lint garment library folders for CI: programs, parameter corners, designs "
            "(text, JSON, SARIF, GitHub annotations)", lint_command.configure_lint, lint_command.run_lint),
    Command("stats", "diversity statistics: panels, edges and stitches per pattern, by garment type",
            stats_command.configure_stats, stats_command.run_stats),
    Command("design", "a garment described in words (and pictures) becomes a checked design file, "
            "through a model's answers and the compiler's repairs", design_command.configure_design,
            design_command.run_design),
    Command("edit", "change a design as an instruction says (only the parameters it names); prints the diff",
            design_command.configure_edit, design_command.run_edit),
)
