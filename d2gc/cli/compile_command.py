"""``d2gc compile`` and ``d2gc check``: designs to pattern files, and the static checks of garment programs.

The body of each design is, in this order: the design file's own ``body:`` section, the
``--body`` file, a ``body.yaml`` beside the design (GarmentCode's corpus layout), and
otherwise the embedded mean body (:func:`d2gc.inputs.documents.resolve_body`); the design
rules run on that body. The compile itself is :func:`d2gc.pipeline.compile_document`.

Each design gets its own subfolder of the output folder, named after the design file (a
corpus ``design.yaml`` after its folder; ``-``, standard input, is ``stdin``). When two
designs would share a subfolder, the later ones on the command line get ``-2``, ``-3`` ...,
so no output replaces another; a design file named twice is compiled once. No output is
ever written over an input of the same run (design, body and program files).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Iterator, Sequence, TextIO

import yaml

from d2gc import __version__
from d2gc.cli.app import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, STDIN_ARG, STDIN_NAME, Streams, check_input, stdin_once
from d2gc.diagnostics import Diagnostic, Location, has_errors, make, sorted_diagnostics
from d2gc.diagnostics.render import format_summary, format_text, json_report, summary_counts
from d2gc.inputs.body import Body
from d2gc.inputs.design import Design
from d2gc.inputs.documents import DOCUMENT_SUFFIXES, document_kind, point_at_design, sibling_body
from d2gc.inputs.source import load_path

if TYPE_CHECKING:
    from d2gc.pattern.emit import Emitted

DEFAULT_FORMATS = ("json", "svg")
KNOWN_FORMATS = ("json", "svg", "dxf")  # the emitter registry's keys; kept here so --help needs no emitters
STDIN_PATTERN = "stdin"  # the subfolder and pattern name of a design read from standard input
OUTPUT_CODES = "output-"
# Codes about the file system, not the design: exit code 2, like any other I/O or usage error.
IO_CODES = frozenset({"output-write-failed", "output-overwrites-input"})
# Measurements are recorded to a micrometre: a body file's own values unchanged, estimated ones stable.
RECORD_DIGITS = 6


@dataclass(frozen=True)
class Job:
    """One design to compile and the subfolder of the output folder it goes to."""

    path: Path
    subfolder: Path

    @property
    def name(self) -> str:
        """The pattern's name, which its files are named after: its subfolder's."""
        return self.subfolder.name

    @property
    def from_stdin(self) -> bool:
        return str(self.path) == STDIN_ARG

    @property
    def display(self) -> str:
        return STDIN_NAME if self.from_stdin else str(self.path)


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
        if arg == STDIN_ARG:
            jobs.append(Job(p, Path(STDIN_PATTERN)))
        elif p.is_dir():
            for f in _design_files(p):
                rel = f.parent.relative_to(p)
                name = pattern_name(f)
                jobs.append(Job(f, rel if rel.name == name else rel / name))
        elif p.is_file():
            jobs.append(Job(p, Path(pattern_name(p))))
        else:
            missing.append(arg)
    return distinct_jobs(jobs), missing


def distinct_jobs(jobs: Sequence[Job]) -> list[Job]:
    """One job per design file, and no two jobs writing to the same subfolder: a later one
    gets ``NAME-2``, ``NAME-3`` ... in command-line order (compared case-insensitively, for
    the file systems that do)."""
    seen_files: set[Path] = set()
    taken: set[str] = set()
    out = []
    for job in jobs:
        identity = job.path if job.from_stdin else job.path.resolve()
        if identity in seen_files:
            continue
        seen_files.add(identity)
        subfolder, n = job.subfolder, 2
        while subfolder.as_posix().casefold() in taken:
            subfolder, n = job.subfolder.with_name(f"{job.subfolder.name}-{n}"), n + 1
        taken.add(subfolder.as_posix().casefold())
        out.append(Job(job.path, subfolder))
    return out


def run_inputs(jobs: Sequence[Job], args: argparse.Namespace) -> list[Path]:
    """Every file the run reads: the design files, the bodies beside them, --body and --program."""
    files = [job.path for job in jobs if not job.from_stdin]
    files += [body for body in (sibling_body(job.path) for job in jobs) if body is not None]
    return files + [Path(f) for f in (args.body, args.program) if f]


def design_record(name: str, design: Design, body: Body) -> Emitted:
    """``<name>_design.yaml`` beside the pattern: every design parameter (the plain format) and
    the body measurements it was compiled with, headed by the d2gc version. It is itself a
    design file: ``d2gc compile`` on it rebuilds the same pattern. The specification JSON
    stays GarmentCode's four keys (its schema admits no others), as GarmentCodeData keeps a
    sample's design and body in YAML files beside it. No time and no path in it: the same
    design gives the same bytes."""
    from d2gc.pattern.emit import RECORD_SUFFIX, Emitted, safe_file_stem

    measurements = body.to_gc()["body"]
    data = {**design.to_plain(),
            "body": {key: round(float(value), RECORD_DIGITS) for key, value in measurements.items()}}
    header = (f"# d2gc {__version__}: the design and body the pattern beside this file was compiled from;\n"
              "# `d2gc compile` on this file rebuilds it.\n")
    text = header + yaml.safe_dump(data, sort_keys=False, allow_unicode=True, default_flow_style=False)
    return Emitted(file_name=safe_file_stem(name) + RECORD_SUFFIX, data=text.encode("utf-8"))


@dataclass
class Outcome:
    path: str
    diagnostics: list[Diagnostic]
    source: str | None
    written: tuple[Path, ...] = ()
    io_failure: bool = False
    seconds: float = 0.0


def compile_job(job: Job, args: argparse.Namespace, option_body: Body | None, streams: Streams,
                inputs: Sequence[Path] = ()) -> Outcome:
    """Compile one design and write its files; ``inputs`` (the run's) are never overwritten."""
    from d2gc.pipeline import compile_document
    from d2gc.tools.space import repair_step

    started = time.perf_counter()
    checked = check_input(str(job.path), streams, option_body, beside=True)
    if checked.design is None or has_errors(checked.diagnostics):
        problems = list(checked.diagnostics)
        if checked.kind not in (None, "design") and not has_errors(problems):
            problems.append(make("document-kind-unknown", f"{job.display} is a {checked.kind} file, not a design",
                                 Location(file=job.display, line=1, column=1, pointer="")))
        return Outcome(job.display, problems, checked.source, io_failure=checked.io_failure)
    writing = _Writer(job, args, checked, inputs)
    # the repair search's own bounds (d2gc.tools.repair.attribute's defaults), not the fuzzer's
    result = compile_document(checked, repair=repair_step("full", limits={}) if args.repair else None,
                              write=writing, library_dirs=args.library or (), program=args.program, name=job.name)
    problems = list(result.diagnostics) + point_at_design(writing.diagnostics, checked)
    return Outcome(job.display, sorted_diagnostics(problems), checked.source, writing.written,
                   io_failure=any(d.code in IO_CODES for d in writing.diagnostics),
                   seconds=time.perf_counter() - started)


class _Writer:
    """The compile's write step: validates and writes the pattern's files with its design record;
    the validation's findings are the compile's, the output-* ones (about writing files) are kept
    here."""

    def __init__(self, job: Job, args: argparse.Namespace, checked, inputs: Sequence[Path]):
        self.job, self.args, self.checked, self.inputs = job, args, checked, inputs
        self.diagnostics: list[Diagnostic] = []
        self.written: tuple[Path, ...] = ()

    def __call__(self, pattern) -> list[Diagnostic]:
        from d2gc.pattern.emit import write_outputs

        job, args = self.job, self.args
        outcome = write_outputs(pattern, Path(args.output) / job.subfolder, args.formats,
                                allow_invalid=args.allow_invalid, inputs=[job.path, *self.inputs],
                                records=[design_record(job.name, self.checked.design, self.checked.compile_body)])
        self.diagnostics = [d for d in outcome.diagnostics if d.code.startswith(OUTPUT_CODES)]
        self.written = outcome.written
        return [d for d in outcome.diagnostics if not d.code.startswith(OUTPUT_CODES)]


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
    p.add_argument("designs", nargs="+", metavar="DESIGN",
                   help="design files or folders of designs; - reads one design from standard input")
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
    from d2gc.cli.commands import load_body_option

    stdin_once(args.designs)
    jobs, missing = collect_jobs(args.designs)
    for m in missing:
        streams.stderr.write(f"d2gc: no such file or folder: {m}\n")
    option_body, body_problems = load_body_option(args.body)
    for d in body_problems:  # the --body file's own findings: its errors, or the measurements estimated
        streams.stderr.write(format_text(d) + "\n")
    if has_errors(body_problems):
        return EXIT_USAGE
    progress = Progress(streams.stderr, len(jobs))
    inputs = run_inputs(jobs, args)
    outcomes = []
    for job in jobs:
        outcomes.append(compile_job(job, args, option_body, streams, inputs))
        progress.step(job.display)
    progress.close()
    _report(streams, outcomes, args.diagnostics)
    if missing or any(o.io_failure for o in outcomes):
        return EXIT_USAGE
    return EXIT_ERRORS if any(has_errors(o.diagnostics) for o in outcomes) else EXIT_OK


def _report(streams: Streams, outcomes: list[Outcome], fmt: str) -> None:
    if fmt == "json":
        streams.stdout.write(json_report([{"path": o.path, "kind": "design", "diagnostics": o.diagnostics,
                                           "written": [str(p) for p in o.written]} for o in outcomes]))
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
    from d2gc.pipeline import check_programs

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
