"""``d2gc drape DESIGN_OR_PATTERN [--body BODY] [--device cpu|cuda] [--resolution CM] [-o DIR]``.

``drape_command(args, stdout, stderr) -> int`` is registered by d2gc/cli.py; ``configure``
adds the arguments to its sub-parser. A GarmentCode specification JSON is draped as is.
A design (YAML) is compiled into a pattern first, on the body it is drafted for.

A pattern file first gets the compiler's pattern checks (as a compiled design has): with errors
it is not draped.

Exit codes follow d2gc's: 0 drape succeeded, 1 the drape failed (diagnostics printed, files
still written) or the input has errors (diagnostics printed, nothing draped), 2 a file could
not be read/written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TextIO

from d2gc.diagnostics import Diagnostic, Location, has_errors, make

EXIT_OK, EXIT_ERRORS, EXIT_USAGE = 0, 1, 2
DEFAULT_BODY = Path(__file__).resolve().parents[2] / ".." / "shared" / "garmentcode" / "bodies" / "mean_all.obj"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", metavar="DESIGN_OR_PATTERN", help="GarmentCode specification JSON (or a design)")
    p.add_argument("--body", help="body mesh (OBJ/PLY, metres, Y up) or body measurements (YAML/JSON: "
                                  "anny is fitted to them); default: GarmentCode's mean_all.obj")
    p.add_argument("--device", choices=("cpu", "cuda"), default="cpu")
    p.add_argument("--resolution", type=float, default=1.0, metavar="CM", help="target edge length (cm)")
    p.add_argument("-o", "--out", default="drape_out", metavar="DIR", help="output folder")
    p.add_argument("--frames", type=int, default=None, help="frame cap (default: the simulator's)")
    p.add_argument("--no-pictures", action="store_true", help="skip the PNG renders")


def _print(stream: TextIO, diags: list[Diagnostic]) -> None:
    from d2gc.render import format_text

    for d in diags:
        stream.write(format_text(d) + "\n")


def _pattern_from_design(path: Path):
    """Compile a design first (its body: the design's own, a body.yaml beside it, or the mean body)."""
    from d2gc.compile_command import _body_for, pattern_name, promote_empty_design
    from d2gc.compiler.pipeline import compile_design
    from d2gc.spec.documents import check_path

    checked = check_path(str(path))
    diags = promote_empty_design(list(checked.diagnostics))
    if checked.design is None or has_errors(diags):
        return None, diags, None
    body, body_diags = _body_for(path, checked.body, None)
    diags += body_diags
    if has_errors(body_diags):
        return None, diags, None
    result = compile_design(checked.design, body, name=pattern_name(path))
    return (result.pattern if result.ok else None), diags + list(result.diagnostics), body


def _read_pattern(path: Path):
    """(pattern, diagnostics, body measurements the pattern was drafted for, or None if unknown).

    A pattern file gets the compiler's pattern checks (``validate_pattern``) that a compiled design
    has had already: a pattern from another tool with a twisted or mismatched seam, or a panel
    whose outline crosses itself, is refused with those diagnostics before anything is simulated."""
    if path.suffix.lower() != ".json":
        return _pattern_from_design(path)
    from d2gc.compiler.gcjson import read_pattern_file
    from d2gc.compiler.validate import validate_pattern

    pattern, diags = read_pattern_file(str(path))
    if pattern is not None:
        diags = list(diags) + validate_pattern(pattern)
    return pattern, list(diags), None


def _read_body(path: Path | None, drafted_for=None):
    """(body mesh, fit report or None, diagnostics) for --body.

    Without --body: GarmentCode's mean_all.obj when the pattern was drafted for the mean body (or
    is unknown) and the mesh is at hand; otherwise anny fitted to the drafting measurements.
    """
    if path is not None and path.suffix.lower() in (".yaml", ".yml", ".json"):
        return _fit_body(path)
    from d2gc.sim.bodymesh import BodyMeshError, read_body_mesh
    from d2gc.spec.body import MEAN_ALL

    if path is None:
        measurements = dict(drafted_for.measurements) if drafted_for is not None else dict(MEAN_ALL)
        if measurements != dict(MEAN_ALL) or not DEFAULT_BODY.is_file():
            return _fit_measurements(measurements, None)
    path = path or DEFAULT_BODY
    try:
        return read_body_mesh(path), None, []
    except BodyMeshError as exc:
        return None, None, [make("drape-body-unreadable", f"body mesh {path}: {exc.reason}", Location(str(path)))]


def _fit_body(path: Path):
    from d2gc.spec.body import read_body
    from d2gc.spec.source import load_path

    doc, diags = load_path(str(path))
    body = None
    if doc is not None:
        body, more = read_body(doc)
        diags = list(diags) + list(more)
    if body is None or has_errors(diags):
        return None, None, list(diags)
    mesh, fit, more = _fit_measurements(dict(body.measurements), path)
    return mesh, fit, list(diags) + more


def _fit_measurements(measurements: dict, path: Path | None):
    try:
        from d2gc.sim.fitted_body import fitted_body

        fit = fitted_body(measurements)
    except ImportError as exc:
        return None, None, [make("drape-simulator-missing", f"fitting a body needs anny and torch ({exc})",
                                 Location(str(path) if path else None), missing=str(exc))]
    return fit.mesh, fit.to_json(), []


class _Progress:
    """A one-line progress bar on stderr when it is a terminal; silent otherwise."""

    def __init__(self, stream: TextIO):
        self.stream = stream
        self.tty = hasattr(stream, "isatty") and stream.isatty()

    def __call__(self, frame: int, total: int) -> None:
        if self.tty and (frame % 5 == 0 or frame == total):
            filled = int(30 * frame / max(total, 1))
            self.stream.write(f"\rdraping [{'#' * filled}{'.' * (30 - filled)}] frame {frame}/{total}")
            self.stream.flush()

    def done(self) -> None:
        if self.tty:
            self.stream.write("\n")


def drape_command(args: argparse.Namespace, stdout: TextIO = sys.stdout, stderr: TextIO = sys.stderr) -> int:
    from dataclasses import replace

    from d2gc.sim.drape import DrapeOptions, drape, write_drape
    from d2gc.sim.solver import SimOptions

    src = Path(args.input)
    if not src.exists():
        stderr.write(f"d2gc drape: {src}: no such file\n")
        return EXIT_USAGE
    pattern, diags, drafted_for = _read_pattern(src)
    if pattern is None or has_errors(diags):
        _print(stderr, diags)
        return EXIT_ERRORS
    body, body_fit, body_diags = _read_body(Path(args.body) if args.body else None, drafted_for)
    diags += body_diags
    if pattern is None or body is None or has_errors(diags):
        _print(stderr, diags)
        return EXIT_ERRORS
    sim = SimOptions(device=args.device)
    if getattr(args, "frames", None):
        sim = replace(sim, max_frames=args.frames)
    progress = _Progress(stderr)
    result = drape(pattern, body, DrapeOptions(args.resolution, sim), progress)
    progress.done()
    result.body_fit = body_fit
    # the drape's own findings are about the garment as a whole: they point at the input file
    drape_diags = [d if d.location.file else d.with_file(str(src)) for d in result.diagnostics]
    try:
        diags += drape_diags + write_drape(result, body, Path(args.out), not args.no_pictures)
    except OSError as exc:
        stderr.write(f"d2gc drape: cannot write {args.out}: {exc}\n")
        return EXIT_USAGE
    _print(stderr, diags)
    verdict = "ok" if result.success else f"FAILED ({result.reason})"
    stdout.write(f"drape {verdict}: {result.report().get('frames', 0)} frames, "
                 f"{result.report().get('vertex_count', 0)} vertices, "
                 f"{result.timings.get('total_s', 0.0):.1f} s; wrote {args.out}/\n")
    return EXIT_OK if result.success else EXIT_ERRORS
