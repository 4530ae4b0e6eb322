"""``d2gc compile`` and ``d2gc check``: designs to pattern files, and linting of garment programs.

The body of each design is, in this order: the design file's own ``body:`` section, the
``--body`` file, a ``body.yaml`` beside the design (GarmentCode's corpus layout), and
otherwise the embedded mean body.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Iterator, TextIO

from d2gc.cli import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, Streams
from d2gc.diagnostics import Diagnostic, Location, Severity, has_errors, make, sorted_diagnostics
from d2gc.render import format_summary, format_text, json_report, summary_counts
from d2gc.spec.body import Body, default_body
from d2gc.spec.documents import DOCUMENT_SUFFIXES, check_path, document_kind
from d2gc.spec.source import load_path

SIBLING_BODY = "body.yaml"
DEFAULT_FORMATS = ("json", "svg")
KNOWN_FORMATS = ("json", "svg", "dxf")  # the emitter registry's keys; kept here so --help needs no emitters


@dataclass(frozen=True)
class Job:
    """One design to compile and the subfolder of the output folder it goes to."""

    path: Path
    subfolder: Path


def pattern_name(path: Path) -> str:
    """The file's stem, or its folder's name for a generic ``design.yaml`` (corpus layout)."""
    return path.parent.name if path.stem == "design" and path.parent.name else path.stem


def _design_files(folder: Path) -> Iterator[Path]:
    for f in sorted(folder.rglob("*")):
        if f.suffix.lower() in DOCUMENT_SUFFIXES and f.is_file():
            doc, _ = load_path(str(f))
            if doc is not None and document_kind(doc) == "design":
                yield f


def collect_jobs(args: list[str]) -> tuple[list[Job], list[str]]:
    jobs, missing = [], []
    for arg in args:
        p = Path(arg)
        if p.is_dir():
            for f in _design_files(p):
                rel = f.parent.relative_to(p)
                name = pattern_name(f)
                jobs.append(Job(f, rel if rel.name == name else rel / name))
        elif p.is_file():
            jobs.append(Job(p, Path(pattern_name(p))))
        else:
            missing.append(arg)
    return jobs, missing


def _body_for(design_path: Path, checked_body: Body | None, option_body: Body | None) -> tuple[Body, list[Diagnostic]]:
    if checked_body is not None:
        return checked_body, []
    if option_body is not None:
        return option_body, []
    sibling = design_path.parent / SIBLING_BODY
    if sibling.is_file() and sibling != design_path:
        checked = check_path(str(sibling))
        if checked.body is not None or has_errors(checked.diagnostics):
            return checked.body or default_body(), list(checked.diagnostics)
    return default_body(), []


def promote_empty_design(problems: list[Diagnostic]) -> list[Diagnostic]:
    """An empty design is a warning for `validate` (GarmentCode's template is one) but fatal to build."""
    return [replace(d, severity=Severity.ERROR) if d.code == "design-empty" else d for d in problems]


@dataclass
class Outcome:
    path: str
    diagnostics: list[Diagnostic]
    source: str | None
    written: tuple[Path, ...] = ()
    io_failure: bool = False
    seconds: float = 0.0


def compile_job(job: Job, args: argparse.Namespace, option_body: Body | None) -> Outcome:
    from d2gc.compiler.emit import write_outputs
    from d2gc.compiler.pipeline import compile_design

    started = time.perf_counter()
    checked = check_path(str(job.path))
    problems = list(checked.diagnostics)
    if checked.design is None or has_errors(problems):
        if checked.kind not in (None, "design") and not has_errors(problems):
            problems.append(make("document-kind-unknown", f"{job.path} is a {checked.kind} file, not a design",
                                 Location(file=str(job.path), line=1, column=1, pointer="")))
        return Outcome(str(job.path), problems, checked.source, io_failure=checked.io_failure)
    if any(d.code == "design-empty" for d in problems):
        return Outcome(str(job.path), promote_empty_design(problems), checked.source)
    body, body_problems = _body_for(job.path, checked.body, option_body)
    problems += body_problems
    if has_errors(body_problems):
        return Outcome(str(job.path), problems, checked.source)
    result = compile_design(checked.design, body, library_dirs=args.library or (),
                            program=args.program, name=pattern_name(job.path), validate=False)
    compiled, writing = list(result.diagnostics), []
    written: tuple[Path, ...] = ()
    if result.pattern is not None and not has_errors(result.diagnostics):
        outcome = write_outputs(result.pattern, Path(args.output) / job.subfolder, args.formats,
                                allow_invalid=args.allow_invalid, inputs=[job.path])
        # validation's findings are the compile's; output-* codes are about writing files
        compiled += [d for d in outcome.diagnostics if not d.code.startswith(OUTPUT_CODES)]
        writing = [d for d in outcome.diagnostics if d.code.startswith(OUTPUT_CODES)]
        written = outcome.written
    if args.repair:
        compiled = _attributed(checked.design, body, result.pattern, compiled, args, pattern_name(job.path))
    problems += compiled + writing
    return Outcome(str(job.path), sorted_diagnostics(problems), checked.source, written,
                   seconds=time.perf_counter() - started)


OUTPUT_CODES = "output-"


def _attributed(design, body: Body, pattern, diagnostics: list[Diagnostic], args: argparse.Namespace,
                name: str) -> list[Diagnostic]:
    """Errors that name no design parameter, enriched with the parameters involved and a
    nearby value that builds (d2gc.compiler.repair); unchanged otherwise."""
    from d2gc.compiler.pipeline import CompileResult
    from d2gc.compiler.repair import attribute, needs_attribution

    if not needs_attribution(diagnostics):
        return diagnostics
    return attribute(design, body, CompileResult(pattern, diagnostics), library_dirs=args.library or (),
                     program=args.program, name=name)


class Progress:
    """A one-line progress bar on a terminal; silent when the stream is not a terminal."""

    def __init__(self, stream: TextIO, total: int):
        self.stream, self.total, self.done = stream, total, 0
        self.active = total > 3 and getattr(stream, "isatty", lambda: False)()

    def step(self, label: str) -> None:
        self.done += 1
        if self.active:
            filled = int(30 * self.done / self.total)
            self.stream.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {self.done}/{self.total} {label[:40]:40}")
            self.stream.flush()

    def close(self) -> None:
        if self.active:
            self.stream.write("\n")


def _formats(value: str) -> list[str]:
    formats = [f.strip() for f in value.split(",") if f.strip()]
    unknown = [f for f in formats if f not in KNOWN_FORMATS]
    if unknown or not formats:
        raise argparse.ArgumentTypeError(f"unknown format(s) {', '.join(unknown) or value!r}; "
                                         f"choose from {', '.join(KNOWN_FORMATS)}")
    return formats


def configure_compile(p: argparse.ArgumentParser) -> None:
    p.add_argument("designs", nargs="+", metavar="DESIGN", help="design files or folders of designs")
    p.add_argument("--body", help="body file for designs without their own body (default: body.yaml beside the "
                                  "design, else the embedded mean body)")
    p.add_argument("-o", "--output", default="out", help="output folder (default: out); one subfolder per design")
    p.add_argument("--format", dest="formats", type=_formats, default=list(DEFAULT_FORMATS),
                   help=f"comma-separated output formats: {', '.join(KNOWN_FORMATS)} "
                        f"(default {','.join(DEFAULT_FORMATS)})")
    p.add_argument("--library", action="append", metavar="DIR", help="extra garment library folder (repeatable)")
    p.add_argument("--program", help="compile with this garment program instead of the library's garment.d2g")
    p.add_argument("--allow-invalid", action="store_true",
                   help="write patterns that fail validation too, marked invalid (for debugging)")
    p.add_argument("--diagnostics", choices=("text", "json"), default="text", help="diagnostics format")
    p.add_argument("--no-repair", dest="repair", action="store_false",
                   help="do not search for the design parameters behind errors that name none "
                        "(the search recompiles the design with single parameters moved towards their defaults)")


def run_compile(args: argparse.Namespace, streams: Streams) -> int:
    from d2gc.commands import load_body_option

    jobs, missing = collect_jobs(args.designs)
    for m in missing:
        streams.stderr.write(f"d2gc: no such file or folder: {m}\n")
    option_body, body_problems = load_body_option(args.body)
    if has_errors(body_problems):
        for d in body_problems:
            streams.stderr.write(format_text(d) + "\n")
        return EXIT_USAGE
    progress = Progress(streams.stderr, len(jobs))
    outcomes = []
    for job in jobs:
        outcomes.append(compile_job(job, args, option_body))
        progress.step(str(job.path))
    progress.close()
    _report(streams, outcomes, args.diagnostics)
    if missing or any(o.io_failure for o in outcomes):
        return EXIT_USAGE
    return EXIT_ERRORS if any(has_errors(o.diagnostics) for o in outcomes) else EXIT_OK


def _report(streams: Streams, outcomes: list[Outcome], fmt: str) -> None:
    if fmt == "json":
        streams.stdout.write(json_report([{"path": o.path, "kind": "design", "diagnostics": o.diagnostics}
                                          for o in outcomes]))
        return
    for o in outcomes:
        for d in o.diagnostics:
            streams.stdout.write(format_text(d, _source_for(d, o)) + "\n")
        for path in o.written:
            streams.stdout.write(f"wrote {path}\n")
    streams.stdout.write(format_summary(summary_counts(d for o in outcomes for d in o.diagnostics),
                                        len(outcomes)).replace("checked", "compiled") + "\n")


def _source_for(diag: Diagnostic, outcome: Outcome) -> str | None:
    file = diag.location.file
    if file is None or file == outcome.path:
        return outcome.source
    try:
        return Path(file).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None


def configure_check(p: argparse.ArgumentParser) -> None:
    p.add_argument("programs", nargs="+", metavar="PROGRAM_OR_DIR", help="garment program files or folders")
    p.add_argument("--library", action="append", metavar="DIR", help="extra library folder for imports")
    p.add_argument("--format", choices=("text", "json"), default="text", help="diagnostics format")


def run_check(args: argparse.Namespace, streams: Streams) -> int:
    from d2gc.compiler.pipeline import check_programs

    diagnostics = check_programs(args.programs, library_dirs=args.library or ())
    by_file: dict[str | None, list[Diagnostic]] = {}
    for d in diagnostics:
        by_file.setdefault(d.location.file, []).append(d)
    if args.format == "json":
        streams.stdout.write(json_report([{"path": f, "kind": "program", "diagnostics": ds}
                                          for f, ds in by_file.items()]))
    else:
        for d in diagnostics:
            streams.stdout.write(format_text(d, _read(d.location.file)) + "\n")
        streams.stdout.write(f"{len(diagnostics)} problem{'s' * (len(diagnostics) != 1)} "
                             f"({summary_counts(diagnostics)['errors']} errors)\n")
    if any(d.code == "file-not-found" for d in diagnostics):
        return EXIT_USAGE
    return EXIT_ERRORS if has_errors(diagnostics) else EXIT_OK


def _read(file: str | None) -> str | None:
    if not file:
        return None
    try:
        return Path(file).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None
