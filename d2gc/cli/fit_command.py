"""``d2gc fit DESIGN [--body BODY] [--rounds N] [--resolution CM] [-o FITTED.yaml] [--report FILE]``.

Drapes the design on the body, finds the panels whose contact pressure or strain is too high,
loosens the parameters that set their width, drapes again and keeps what lowered the largest
contact pressure (:mod:`d2gc.agents.fit`); prints the numbers before and after. No language
model is used.

Exit codes: 0 the fit ran (whether or not it could loosen anything: its diagnostics say), 1
the design (or body) has errors, 2 a file could not be read or written, or the drape's extra
is missing.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TextIO

from d2gc.cli.app import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, Streams, UsageError, check_input, write_atomic
from d2gc.diagnostics import Diagnostic, Location, has_errors, make


def configure_fit(p: argparse.ArgumentParser) -> None:
    from d2gc.agents.fit import FitOptions

    defaults = FitOptions()
    p.add_argument("design", metavar="DESIGN", help="a design file (YAML/JSON)")
    p.add_argument("--body", help="body measurements (YAML/JSON: the design is drafted for them and the drape uses "
                                  "anny fitted to them, the fit extra) or a body mesh (OBJ/PLY, metres, Y up); "
                                  "default: the design's own body, else the mean body and its mesh")
    p.add_argument("--rounds", type=int, default=defaults.rounds,
                   help=f"at most this many loosen-and-drape rounds (default {defaults.rounds})")
    p.add_argument("--resolution", type=float, default=defaults.resolution_cm, metavar="CM",
                   help=f"cloth edge length of the drapes in cm (default {defaults.resolution_cm:g}: a coarse drape, "
                        "about a minute a round on a CPU)")
    p.add_argument("--frames", type=int, default=None, help="frame cap of each drape (default: the drape's)")
    p.add_argument("--device", choices=("cpu", "cuda"), default=defaults.device, help="where the drapes run")
    p.add_argument("-o", "--output", metavar="FILE", help="write the fitted design here (never the input file)")
    p.add_argument("--report", metavar="FILE", help="write the before/after numbers as JSON here")


def run_fit(args: argparse.Namespace, streams: Streams) -> int:
    from d2gc.agents.fit import FitOptions, drape_measure, fit
    from d2gc.diagnostics.render import format_text

    if args.rounds < 1:
        raise UsageError("--rounds must be at least 1")
    if not args.resolution > 0:
        raise UsageError("--resolution must be a positive length in cm")
    for name in (args.output, args.report):  # refused before the drapes, not after them
        if name and Path(args.design).exists() and Path(name).resolve() == Path(args.design).resolve():
            raise UsageError(f"refusing to overwrite the input file {args.design}")
    checked = check_input(args.design, streams, beside=True)
    if checked.io_failure or not checked.ok or checked.design is None:
        _print(streams.stderr, list(checked.diagnostics) + _not_a_design(checked))
        return EXIT_USAGE if checked.io_failure else EXIT_ERRORS
    body, body_mesh, problems = _bodies(args.body, checked.compile_body)
    if body_mesh is None or has_errors(problems):
        _print(streams.stderr, problems)
        return EXIT_ERRORS
    options = FitOptions(rounds=args.rounds, resolution_cm=args.resolution, frames=args.frames, device=args.device)
    try:
        result = fit(checked.design, drape_measure(body_mesh, body, options), options)
    except ImportError as exc:
        _print(streams.stderr, [make("drape-simulator-missing", f"d2gc fit drapes the design: {exc}", Location(),
                                     missing=str(exc))])
        return EXIT_USAGE
    if result.before.errors:
        _print(streams.stderr, list(result.before.errors))
        return EXIT_ERRORS
    for d in result.diagnostics:
        streams.stderr.write(format_text(d) + "\n")
    streams.stdout.write(summary(result))
    for written in _write_outputs(args, checked, result):
        streams.stdout.write(f"wrote {written}\n")
    return EXIT_OK


def _not_a_design(checked) -> list[Diagnostic]:
    if checked.ok and checked.kind != "design":
        return [make("document-kind-unknown", f"{checked.path} is a {checked.kind} document, not a design",
                     Location(file=checked.path, line=1, column=1, pointer=""))]
    return []


def _bodies(body_arg: str | None, design_body):
    """(the measurements the design is compiled on, the body mesh it is draped on, diagnostics)."""
    from d2gc.cli.commands import load_body_option
    from d2gc.cli.drape_command import _read_body

    path = Path(body_arg) if body_arg else None
    body = design_body
    problems: list[Diagnostic] = []
    if path is not None and path.suffix.lower() in (".yaml", ".yml", ".json"):
        body, problems = load_body_option(body_arg)
        if body is None or has_errors(problems):
            return None, None, problems
    mesh, _, more = _read_body(path, body)
    return body, mesh, problems + list(more)


def _write_outputs(args: argparse.Namespace, checked, result) -> list[str]:
    """Write the fitted design (``-o``) and the report (``--report``); the paths written."""
    from d2gc.inputs import block_yaml

    protect = [Path(args.design)]
    if args.output:
        data = result.design.to_plain(sparse=True)
        if checked.body is not None:  # the input's own body section stays with it
            data["body"] = dict(checked.body.to_gc()["body"])
        text = "# fitted by d2gc fit: " + _changes_line(result) + "\n"
        text += block_yaml.dump(data)
        write_atomic(Path(args.output), text.encode("utf-8"), protect=protect)
    if args.report:
        report = json.dumps(result.to_dict(), indent=2, ensure_ascii=False, allow_nan=False) + "\n"
        write_atomic(Path(args.report), report.encode("utf-8"), protect=protect)
    return [name for name in (args.output, args.report) if name]


def _changes_line(result) -> str:
    changes = result.changes()
    return ", ".join(f"{p} {a} -> {b}" for p, (a, b) in changes.items()) if changes else "no change"


def summary(result) -> str:
    """The before/after table: each panel's largest pressure (kPa) and strain (%), then the changes."""
    before, after = result.before, result.after
    lines = [f"{'panel':18} {'pressure max kPa':>22} {'strain max %':>18}"]
    for name, b in before.panels.items():
        a = after.panels.get(name, b)
        lines.append(f"{name:18} {b['pressure_max'] / 1000:>10.1f} -> {a['pressure_max'] / 1000:<8.1f} "
                     f"{100 * b['strain_max']:>7.1f} -> {100 * a['strain_max']:<7.1f}")
    lines.append(f"largest contact pressure: {before.max_pressure / 1000:.1f} kPa -> {after.max_pressure / 1000:.1f} kPa; "
                 f"over 1 % of a panel (the score): {before.score / 1000:.1f} kPa -> {after.score / 1000:.1f} kPa")
    lines.append(f"drape: {_verdict(before)} -> {_verdict(after)}; {len(result.rounds)} round(s), "
                 f"{sum(r.kept for r in result.rounds)} kept")
    lines.append(f"changes: {_changes_line(result)}")
    return "\n".join(lines) + "\n"


def _verdict(measured) -> str:
    return "ok" if measured.drape_success else f"FAILED ({measured.drape_reason})"


def _print(stream: TextIO, diags: list[Diagnostic]) -> None:
    from d2gc.diagnostics.render import format_text

    for d in diags:
        stream.write(format_text(d) + "\n")
