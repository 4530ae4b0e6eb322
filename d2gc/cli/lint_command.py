"""``d2gc lint DIR...``: garment library linting for CI, as text, JSON, SARIF 2.1.0 or GitHub annotations.

Exit codes: 0 clean (warnings and infos allowed), 1 errors found, 2 a folder is missing or
the report cannot be written.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterable

from d2gc import __version__
from d2gc.cli.app import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, Streams, write_atomic
from d2gc.diagnostics.codes import registry
from d2gc.diagnostics import Diagnostic, Severity
from d2gc.diagnostics.render import JSON_FORMAT_VERSION, format_text

if TYPE_CHECKING:  # the compiler is imported only when the command runs
    from d2gc.tools.lint import LintResult

SARIF_VERSION = "2.1.0"
SARIF_SCHEMA = "https://json.schemastore.org/sarif-2.1.0.json"
SARIF_LEVELS = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "note"}
GITHUB_COMMANDS = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "notice"}
# Which severities a format shows unless --min-severity says otherwise: machine formats keep
# everything, the formats a person reads in a terminal or a pull request leave infos out.
DEFAULT_MIN_SEVERITY = {"text": "warning", "github": "warning", "json": "info", "sarif": "info"}
RANKS = {s.value: s.rank for s in Severity}


def configure_lint(p: argparse.ArgumentParser) -> None:
    p.add_argument("folders", nargs="+", metavar="DIR", help="garment library folders (programs and designs)")
    p.add_argument("--format", choices=tuple(FORMATTERS), default="text",
                   help="text (default), json, sarif (SARIF 2.1.0) or github (workflow annotation lines)")
    p.add_argument("--min-severity", choices=tuple(RANKS), default=None,
                   help="least severe diagnostics shown (default: warning for text/github, info for json/sarif)")
    p.add_argument("--body", action="append", metavar="FILE",
                   help="compile the corners on this body too (repeatable; default: the mean body)")
    p.add_argument("--no-corners", action="store_true", help="skip the parameter-corner sweeps (faster)")
    p.add_argument("--coverage", choices=("each", "all"), default="each",
                   help="each: every parameter corner once, on the first garment type that reads it (default); "
                        "all: on every garment type that reads it (exhaustive, slow)")
    p.add_argument("-o", "--output", help="write the report to this file (default: standard output)")


def run_lint(args: argparse.Namespace, streams: Streams) -> int:
    from d2gc.cli.commands import load_body_option
    from d2gc.tools.lint import LintOptions, lint_paths

    bodies = []
    for path in args.body or ():
        body, problems = load_body_option(path)
        if body is None or any(d.is_error for d in problems):
            for d in problems:
                streams.stderr.write(format_text(d) + "\n")
            return EXIT_USAGE
        bodies.append(body)
    options = LintOptions(bodies=tuple(bodies), entry_corners=not args.no_corners,
                          component_corners=not args.no_corners, coverage=args.coverage)
    result = lint_paths(args.folders, options)
    least = RANKS[args.min_severity or DEFAULT_MIN_SEVERITY[args.format]]
    shown = [d for d in result.diagnostics if d.severity.rank <= least]
    text = FORMATTERS[args.format](result, shown)
    if args.output:  # never over a program or document of the linted folders
        write_atomic(Path(args.output), text.encode("utf-8"),
                     protect=[Path(f) for f in (*result.programs, *result.documents)])
    else:
        streams.stdout.write(text)
    if result.io_failure:
        return EXIT_USAGE
    return EXIT_OK if result.ok else EXIT_ERRORS


# --- text and JSON -----------------------------------------------------------------------------

def _source(file: str | None) -> str | None:
    """The text of a diagnostic's file as the lint read it; never the file opened again."""
    from d2gc.inputs.safe_files import excerpt_text

    return excerpt_text(file)


def format_lint_text(result: LintResult, shown: list[Diagnostic]) -> str:
    sources: dict[str | None, str | None] = {}
    lines = []
    for d in shown:
        if d.location.file not in sources:
            sources[d.location.file] = _source(d.location.file)
        lines.append(format_text(d, sources[d.location.file]))
    s = result.summary()
    built = s["built_garment_types"]
    types = ", ".join(built[:4]) + (f" and {len(built) - 4} more" if len(built) > 4 else "") if built else "none"
    lines.append(f"linted {s['programs']} program(s) and {s['documents']} document(s) with {s['compiles']} "
                 f"compile(s) in {s['seconds']:.1f} s; {len(built)} garment type(s) built: {types}")
    lines.append(f"{s['errors']} error(s), {s['warnings']} warning(s), {s['infos']} info(s)"
                 + (f" ({len(result.diagnostics) - len(shown)} not shown)" if len(shown) < len(result.diagnostics)
                    else ""))
    return "\n".join(lines) + "\n"


def format_lint_json(result: LintResult, shown: list[Diagnostic]) -> str:
    payload = {"version": JSON_FORMAT_VERSION, "diagnostics": [d.to_json() for d in shown],
               "summary": result.summary()}
    return json.dumps(payload, indent=2, ensure_ascii=False, allow_nan=False, default=str) + "\n"


# --- SARIF 2.1.0 -------------------------------------------------------------------------------

def sarif_rules() -> list[dict]:
    """tool.driver.rules: every registered code, in the registry's order."""
    rules = []
    for entry in registry().values():
        help_text = entry.explanation + (f"\n\nUsual fix: {entry.default_hint}" if entry.default_hint else "")
        rules.append({
            "id": entry.code,
            "name": "".join(part.capitalize() for part in entry.code.split("-")),
            "shortDescription": {"text": entry.title},
            "fullDescription": {"text": entry.explanation},
            "help": {"text": help_text, "markdown": f"**{entry.title}.** {entry.explanation}"
                     + (f"\n\n*Usual fix:* {entry.default_hint}" if entry.default_hint else "")},
            "defaultConfiguration": {"level": SARIF_LEVELS[entry.severity]},
        })
    return rules


def _sarif_location(d: Diagnostic) -> list[dict]:
    loc = d.location
    if not loc.file:
        return []
    physical: dict = {"artifactLocation": {"uri": Path(loc.file).as_posix()}}
    if loc.line is not None and loc.line >= 1:
        region = {"startLine": loc.line, "startColumn": max(loc.column or 1, 1)}
        if loc.end_line is not None and loc.end_line >= loc.line:
            region["endLine"] = loc.end_line
            if loc.end_column is not None and (loc.end_line > loc.line or loc.end_column > region["startColumn"]):
                region["endColumn"] = loc.end_column
        physical["region"] = region
    out = {"physicalLocation": physical}
    if loc.pointer is not None:
        out["logicalLocations"] = [{"fullyQualifiedName": loc.pointer or "/", "kind": "member"}]
    return [out]


def _sarif_result(d: Diagnostic, index: dict[str, int]) -> dict:
    message = d.message + (f" (hint: {d.hint})" if d.hint else "")
    result = {"ruleId": d.code, "level": SARIF_LEVELS[d.severity], "message": {"text": message},
              "locations": _sarif_location(d)}
    if d.code in index:
        result["ruleIndex"] = index[d.code]
    ctx = d.to_json()["ctx"]
    if ctx:
        result["properties"] = {"ctx": json.loads(json.dumps(ctx, default=str))}
    return result


def sarif_log(shown: Iterable[Diagnostic]) -> dict:
    rules = sarif_rules()
    index = {rule["id"]: i for i, rule in enumerate(rules)}
    return {
        "$schema": SARIF_SCHEMA,
        "version": SARIF_VERSION,
        "runs": [{
            "tool": {"driver": {"name": "d2gc", "version": __version__, "semanticVersion": __version__,
                                "rules": rules}},
            "columnKind": "unicodeCodePoints",
            "results": [_sarif_result(d, index) for d in shown],
        }],
    }


def format_lint_sarif(result: LintResult, shown: list[Diagnostic]) -> str:
    return json.dumps(sarif_log(shown), indent=2, ensure_ascii=False, allow_nan=False) + "\n"


# --- GitHub Actions workflow commands ----------------------------------------------------------

def _escape_data(text: str) -> str:
    return text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _escape_property(text: str) -> str:
    return _escape_data(text).replace(":", "%3A").replace(",", "%2C")


def github_annotation(d: Diagnostic) -> str:
    """``::error file=F,line=L,col=C,endLine=..,endColumn=..,title=CODE::message``."""
    loc = d.location
    props = []
    if loc.file:
        props.append(f"file={_escape_property(Path(loc.file).as_posix())}")
        if loc.line is not None:
            props.append(f"line={loc.line}")
            if loc.column is not None:
                props.append(f"col={loc.column}")
            if loc.end_line is not None:
                props.append(f"endLine={loc.end_line}")
                if loc.end_column is not None and loc.end_line == loc.line:
                    props.append(f"endColumn={loc.end_column}")
    props.append(f"title={_escape_property(d.code)}")
    message = d.message + (f" (hint: {d.hint})" if d.hint else "")
    return f"::{GITHUB_COMMANDS[d.severity]} {','.join(props)}::{_escape_data(message)}"


def format_lint_github(result: LintResult, shown: list[Diagnostic]) -> str:
    s = result.summary()
    lines = [github_annotation(d) for d in shown]
    lines.append(f"d2gc lint: {s['errors']} error(s), {s['warnings']} warning(s), {s['infos']} info(s) "
                 f"in {s['programs']} program(s) and {s['documents']} document(s)")
    return "\n".join(lines) + "\n"


FORMATTERS: dict[str, Callable[[LintResult, list[Diagnostic]], str]] = {
    "text": format_lint_text,
    "json": format_lint_json,
    "sarif": format_lint_sarif,
    "github": format_lint_github,
}
