"""``d2gc compile`` and ``d2gc check``: designs to pattern files, and the static checks of garment programs.

The body of each design is, in this order: the design file's own ``body:`` section, the
``--body`` file, a ``body.yaml`` beside the design (GarmentCode's corpus layout), and
otherwise the embedded mean body (:func:`d2gc.inputs.documents.resolve_body`); the design
rules run on that body. The compile itself is :func:`d2gc.pipeline.compile_document`.

Each design gets its own subfolder of the output folder, named after the design file (a
corpus ``design.yaml`` after its folder; ``-``, standard input, is ``stdin``). When two
designs would share a subfolder, the later ones on the command line get ``-2``, ``-3`` ...,
so no output replaces another; a design file named twice is compiled once. No output is
ever written over an input of the same run (design, body and program files, the library
modules the program imports among them).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Iterator, Sequence, TextIO

from d2gc import __version__
from d2gc.cli.app import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, STDIN_ARG, STDIN_NAME, Streams, check_input, stdin_once
from d2gc.cli.pool import SERIAL_BELOW_S, available_cores, ordered_map
from d2gc.diagnostics import Diagnostic, Location, has_errors, make, sorted_diagnostics
from d2gc.diagnostics.render import format_summary, format_text, json_report, summary_counts
from d2gc.inputs import block_yaml
from d2gc.inputs.allowance_section import MAX_ALLOWANCE_CM
from d2gc.inputs.body import Body
from d2gc.inputs.design import Design
from d2gc.inputs.documents import DOCUMENT_SUFFIXES, document_kind, point_at_design, sibling_body
from d2gc.inputs.safe_files import IO_CODES as FILE_IO_CODES
from d2gc.inputs.safe_files import excerpt_text, scan
from d2gc.inputs.source import load_path
from d2gc.files.writing import Protected, protected, safe_name

if TYPE_CHECKING:
    from d2gc.pattern.emit import Emitted

DEFAULT_FORMATS = ("json", "svg")
KNOWN_FORMATS = ("json", "svg", "dxf", "pdf", "aama", "cutlist")  # the emitter registry's keys; kept here so --help needs no emitters
PAPERS = ("a4", "letter", "a0", "roll91")  # d2gc.pattern.pieces.tiling.PAPERS' keys, for the same reason
STDIN_PATTERN = "stdin"  # the subfolder and pattern name of a design read from standard input
OUTPUT_CODES = "output-"
# Codes about the file system, not the design: exit code 2, like any other I/O or usage error.
IO_CODES = frozenset({"output-write-failed", "output-overwrites-input", "output-path-refused",
                      "output-format-unavailable"})
# Measurements are recorded to a micrometre: a body file's own values unchanged, estimated ones stable.
RECORD_DIGITS = 6


@dataclass(frozen=True)
class Job:
    """One design to compile and the subfolder of the output folder it goes to."""

    path: Path
    subfolder: Path
    #: why the file is not read (a file of a searched folder that the safe-file layer refused)
    refused: tuple[Diagnostic, ...] = ()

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
    """The file's stem, or its folder's name for a generic ``design.yaml`` (corpus layout), made
    a plain file name (:func:`d2gc.files.writing.safe_name`: never ``..``, a separator or a
    control character, so the design's subfolder stays inside -o)."""
    folder = Path(os.path.abspath(path)).parent.name  # `sub/../design.yaml` is in the folder above sub
    return safe_name(folder if path.stem == "design" and folder else path.stem, "design")


def _design_files(folder: Path) -> Iterator[Path | Diagnostic]:
    """The designs of a folder, and a diagnostic for each file of it that is not read."""
    found, refused = scan(folder, DOCUMENT_SUFFIXES)
    yield from refused
    for f in found:
        doc, problems = load_path(str(f))
        # a file that cannot be read may be a design: reported, never silently left out
        yield from [d for d in problems if d.code in FILE_IO_CODES][:1]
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
                if isinstance(f, Diagnostic):
                    jobs.append(Job(Path(f.location.file), Path(pattern_name(Path(f.location.file))), (f,)))
                    continue
                rel = Path(*(safe_name(part, "_") for part in f.parent.relative_to(p).parts))
                name = pattern_name(f)
                jobs.append(Job(f, rel if rel.name == name else rel / name))
        elif os.path.lexists(p) and not p.is_dir():  # a pipe or a device named outright: the reader refuses it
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
        out.append(replace(job, subfolder=subfolder))
    return out


def run_inputs(jobs: Sequence[Job], args: argparse.Namespace) -> list[Path]:
    """Every file the run reads: the design files, the bodies beside them, --body and --program."""
    files = [job.path for job in jobs if not job.from_stdin]
    files += [body for body in (sibling_body(job.path) for job in jobs) if body is not None]
    return files + [Path(f) for f in (args.body, args.program) if f]


#: the last program files made protected: (the run's inputs, the loaded program, both protected)
_PROGRAM_INPUTS: list[tuple[Protected, object, Protected]] = []


def program_inputs(args: argparse.Namespace, inputs: Protected) -> Protected:
    """``inputs`` and every file of the garment program the compile ran: the entry and each
    module it imports (from its folder, a --library folder or the built-in library), by the
    real paths it read them from. Diagnostics name those files relative to their library, so
    the names cannot say which files they are. The program is the one this process loaded
    (:func:`d2gc.lang.modules.load` reuses it while no file of it changed)."""
    from d2gc.lang import modules as library
    from d2gc.pipeline import program_location

    loaded = library.load(*program_location(args.program or None, args.library or ()))
    if _PROGRAM_INPUTS and _PROGRAM_INPUTS[0][0] is inputs and _PROGRAM_INPUTS[0][1] is loaded:
        return _PROGRAM_INPUTS[0][2]  # stat'ed once for the batch, like the run's own inputs
    kept = inputs.plus(loaded.paths.values())
    _PROGRAM_INPUTS[:] = [(inputs, loaded, kept)]
    return kept


def design_record(name: str, design: Design, body: Body, allowance=None) -> Emitted:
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
    if allowance is not None:  # the design's own allowance section, as given
        data["allowance"] = allowance.to_data()
    header = (f"# d2gc {__version__}: the design and body the pattern beside this file was compiled from;\n"
              "# `d2gc compile` on this file rebuilds it.\n")
    text = header + block_yaml.dump(data)
    return Emitted(file_name=safe_file_stem(name) + RECORD_SUFFIX, data=text.encode("utf-8"))


@dataclass
class Outcome:
    path: str
    diagnostics: list[Diagnostic]
    source: str | None  # the design's text, for the report's excerpts: kept only when there is a diagnostic
    written: tuple[Path, ...] = ()
    io_failure: bool = False
    seconds: float = 0.0


def compile_job(job: Job, args: argparse.Namespace, option_body: Body | None, streams: Streams,
                inputs: Sequence[Path] = ()) -> Outcome:
    """Compile one design and write its files; ``inputs`` (the run's) are never overwritten."""
    from d2gc.pipeline import compile_document

    started = time.perf_counter()
    if job.refused:
        return Outcome(job.display, list(job.refused), None, io_failure=any(d.code in FILE_IO_CODES for d in job.refused))
    checked = check_input(str(job.path), streams, option_body, beside=True)
    if checked.design is None or has_errors(checked.diagnostics):
        problems = list(checked.diagnostics)
        if checked.kind not in (None, "design") and not has_errors(problems):
            problems.append(make("document-kind-unknown", f"{job.display} is a {checked.kind} file, not a design",
                                 Location(file=job.display, line=1, column=1, pointer="")))
        return Outcome(job.display, problems, checked.source, io_failure=checked.io_failure)
    writing = _Writer(job, args, checked, inputs)
    result = compile_document(checked, repair=_search_repair if args.repair else None,
                              write=writing, library_dirs=args.library or (), program=args.program, name=job.name)
    problems = list(result.diagnostics) + point_at_design(writing.diagnostics, checked)
    # a worker sends the outcome back through a pipe: the text (most of its bytes) only where needed
    return Outcome(job.display, sorted_diagnostics(problems), checked.source if problems else None, writing.written,
                   io_failure=any(d.code in IO_CODES for d in writing.diagnostics)
                   or any(d.code in FILE_IO_CODES for d in result.diagnostics),  # --program unreadable
                   seconds=time.perf_counter() - started)


def _search_repair(design: Design, body: Body, result, options: dict) -> list[Diagnostic]:
    """The repair step of a compile with errors: the search, within its own bounds
    (d2gc.tools.repair.attribute's defaults), not the fuzzer's. Its modules load only when a
    design has errors."""
    from d2gc.tools.space import repair_step

    return repair_step("full", limits={})(design, body, result, options)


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
        edges, unknown = _edge_allowances(pattern, self.checked)
        outcome = write_outputs(pattern, Path(args.output) / job.subfolder, args.formats, within=args.output,
                                allow_invalid=args.allow_invalid,
                                inputs=program_inputs(args, protected(self.inputs)).plus([job.path]),
                                records=[design_record(job.name, self.checked.design, self.checked.compile_body,
                                                       self.checked.allowance)],
                                options=print_options(args, self.checked.allowance, edges),
                                # a namespace made without the parser (the API, tests) asks for none
                                durable=getattr(args, "durable", False))
        self.diagnostics = [d for d in outcome.diagnostics if d.code.startswith(OUTPUT_CODES)]
        self.written = outcome.written
        return unknown + [d for d in outcome.diagnostics if not d.code.startswith(OUTPUT_CODES)]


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


def _allowance(value: str) -> float:
    try:
        cm = float(value)
    except ValueError:
        cm = -1.0
    if not 0.0 <= cm <= MAX_ALLOWANCE_CM:
        raise argparse.ArgumentTypeError(f"an allowance is a number of cm from 0 to {MAX_ALLOWANCE_CM:g}, not {value!r}")
    return cm


def print_options(args: argparse.Namespace, allowance=None, edges: tuple = ()) -> dict[str, dict]:
    """The render options of the print formats (docs/print.md): the design's ``allowance:``
    section (a :class:`d2gc.inputs.allowance_section.Allowance`; ``edges``, its edge overrides resolved
    on the pattern), with --seam-allowance and --hem-allowance taking precedence over its seam
    and hem. The SVG gets its markings with --markings or an allowance given on the command line."""
    given = {key: getattr(args, key, None) for key in ("seam_allowance", "hem_allowance")}
    given = {key: value for key, value in given.items() if value is not None}
    from_file = {"seam_allowance": getattr(allowance, "seam", None), "hem_allowance": getattr(allowance, "hem", None)}
    allowances = {**{k: v for k, v in from_file.items() if v is not None}, **given}
    if edges:
        allowances["edge_allowances"] = tuple(edges)
    options = {fmt: dict(allowances) for fmt in ("aama", "cutlist")}
    options["pdf"] = {**allowances, "paper": getattr(args, "paper", "a4")}
    if getattr(args, "markings", False) or given:
        options["svg"] = {"markings": True, **allowances}
    return options


def _edge_allowances(pattern, checked) -> tuple[tuple, list[Diagnostic]]:
    if checked.allowance is None or not checked.allowance.edges:
        return (), []  # the print modules load only when a design names edges
    from d2gc.pattern.emit.printing import design_edge_allowances

    return design_edge_allowances(pattern, checked)


def _add_print_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seam-allowance", type=_allowance, metavar="CM",
                   help="seam allowance of the pdf, aama and cutlist outputs, and of a marked svg (default 1 cm)")
    p.add_argument("--hem-allowance", type=_allowance, metavar="CM", help="hem allowance of the same (default 3 cm)")
    p.add_argument("--paper", choices=PAPERS, default="a4",
                   help="paper of the pdf output: tiled a4 or letter pages, one a0 sheet, or a 91.4 cm roll (default a4)")
    p.add_argument("--markings", action="store_true",
                   help="draw the svg ready to cut: seam allowances, notches, grainlines, labels and a legend")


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
    p.add_argument("--durable", action="store_true",
                   help="sync each written file to disk before it replaces the old one, so that it survives a "
                        "power cut (slower; by default the files are build outputs, written atomically but "
                        "not synced, as a compiler's are)")
    p.add_argument("--diagnostics", choices=("text", "json"), default="text", help="diagnostics format")
    p.add_argument("--no-repair", dest="repair", action="store_false",
                   help="do not search for the design parameters behind errors that name none "
                        "(the search recompiles the design with single parameters moved towards their defaults)")
    _add_print_arguments(p)
    p.add_argument("--jobs", "-j", type=_jobs, default=None, metavar="N",
                   help="compile up to N designs at a time in worker processes (default: one per core, "
                        "started once the designs left would take a second or more in one process); "
                        "the files and the report are the same as with --jobs 1")


def _jobs(value: str) -> int:
    try:
        jobs = int(value)
    except ValueError:
        jobs = 0
    if jobs < 1:
        raise argparse.ArgumentTypeError(f"--jobs takes a whole number of at least 1, not {value!r}")
    return jobs


def _single_threaded_blas() -> None:
    """A compile's linear algebra is on matrices of a few rows: the BLAS thread pool numpy
    starts when it loads costs a tenth of a second of CPU time per process and speeds up
    nothing. Unless the user set it (or numpy is loaded already), one thread."""
    if "numpy" not in sys.modules:
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def run_compile(args: argparse.Namespace, streams: Streams) -> int:
    from d2gc.cli.commands import load_body_option

    _single_threaded_blas()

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
    inputs = Protected(run_inputs(jobs, args))  # stat'ed once for the whole batch
    outcomes = []
    workers = 1 if any(job.from_stdin for job in jobs) else (args.jobs or available_cores())
    # --jobs N: N processes from the start; by default the workers start once the batch proves long
    serial_below_s = 0.0 if args.jobs else SERIAL_BELOW_S
    for job, outcome in zip(jobs, ordered_map(lambda job: compile_job(job, args, option_body, streams, inputs),
                                              jobs, workers, serial_below_s=serial_below_s)):
        outcomes.append(outcome)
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
    return _read(file)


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
    if any(d.code in FILE_IO_CODES for d in diagnostics):
        return EXIT_USAGE
    return EXIT_ERRORS if has_errors(diagnostics) else EXIT_OK


def _read(file: str | None) -> str | None:
    """The text a diagnostic's file had when it was read in this run (a program by its display
    name, any other file by its path); never the file opened again."""
    from d2gc.lang.modules import program_source

    return program_source(file) or excerpt_text(file)
