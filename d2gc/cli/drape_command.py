"""``d2gc drape DESIGN_OR_PATTERN [--body BODY] [--device cpu|cuda] [--resolution CM] [-o/--output DIR]``.

``drape_command(args, stdout, stderr) -> int`` is registered in d2gc/cli/commands.py; ``configure``
adds the arguments to its sub-parser. A GarmentCode specification JSON is draped as is.
A design (YAML) is compiled into a pattern first, on the body it is drafted for.

A pattern file first gets the compiler's pattern checks (as a compiled design has): with errors
it is not draped.

Exit codes follow d2gc's: 0 drape succeeded, 1 the drape failed (diagnostics printed, files
still written) or the input has errors (diagnostics printed, nothing draped), 2 a file could
not be read/written or the device asked for is not on this machine.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TextIO

from d2gc.cli.app import EXIT_ERRORS, EXIT_OK, EXIT_USAGE
from d2gc.diagnostics import Diagnostic, Location, has_errors, make

DEFAULT_RESOLUTION_CM = 1.0


#: the coarsest --resolution (cm): a coarser mesh cannot follow a garment's curves
MAX_RESOLUTION_CM = 50.0
#: the largest --frames: at 30 frames a second, over nine hours of simulated time
MAX_FRAMES = 1_000_000


def _resolution(text: str) -> float:
    """--resolution: a finite length in cm, above 0 and at most MAX_RESOLUTION_CM (how fine a
    mesh may be is the vertex budget's to say, from the pattern's size: drape-mesh-too-large)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of cm") from None
    if not (math.isfinite(value) and 0 < value <= MAX_RESOLUTION_CM):
        raise argparse.ArgumentTypeError(f"{text} cm: the resolution must be above 0 and at most "
                                         f"{MAX_RESOLUTION_CM:g} cm")
    return value


def _frames(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of frames") from None
    if not 1 <= value <= MAX_FRAMES:
        raise argparse.ArgumentTypeError(f"{text}: the frame cap must be from 1 to {MAX_FRAMES}")
    return value


def configure(p: argparse.ArgumentParser) -> None:
    from d2gc.sim.defaults import FRAME_CAP as cap

    p.add_argument("input", metavar="DESIGN_OR_PATTERN", help="GarmentCode specification JSON (or a design)")
    p.add_argument("--body", help="body mesh (OBJ/PLY, metres, Y up) or body measurements (YAML/JSON: "
                                  "anny is fitted to them, which needs the fit extra: pip install -e \".[fit]\"); "
                                  "default: GarmentCode's mean_all.obj")
    p.add_argument("--device", choices=("cpu", "cuda"), default="cpu",
                   help="where the cloth is simulated (default: cpu; cuda needs an NVIDIA GPU)")
    p.add_argument("--resolution", type=_resolution, default=DEFAULT_RESOLUTION_CM, metavar="CM",
                   help=f"target edge length in cm (default: {DEFAULT_RESOLUTION_CM:g}, slow on the CPU: "
                        "about 0.5 s a frame per 1000 vertices, 5 to 20 minutes a garment; "
                        "4 is a quick look, about a minute)")
    p.add_argument("-o", "--output", "--out", dest="output", default="drape_out", metavar="DIR",
                   help="output folder (default: drape_out)")
    p.add_argument("--frames", type=_frames, default=None,
                   help=f"frame cap (default: {cap}; the drape ends sooner once the cloth is at rest)")
    p.add_argument("--no-pictures", action="store_true", help="skip the PNG renders")


def _print(stream: TextIO, diags: list[Diagnostic]) -> None:
    from d2gc.diagnostics.render import format_text

    for d in diags:
        stream.write(format_text(d) + "\n")


def _pattern_from_design(path: Path):
    """Compile a design first, as ``d2gc compile`` does (its body: the design's own, a body.yaml
    beside it, or the mean body; errors that name no parameter get the parameters involved)."""
    from d2gc.cli.compile_command import pattern_name
    from d2gc.inputs.documents import check_path
    from d2gc.pipeline import compile_document
    from d2gc.tools.space import repair_step

    checked = check_path(str(path), beside=True)
    result = compile_document(checked, repair=repair_step("full", limits={}), name=pattern_name(path))
    return (result.pattern if result.ok else None), list(result.diagnostics), checked.compile_body


def _read_pattern(path: Path):
    """(pattern, diagnostics, body measurements the pattern was drafted for, or None if unknown).

    A pattern file gets the compiler's pattern checks (``validate_pattern``) that a compiled design
    has had already: a pattern from another tool with a twisted or mismatched seam, or a panel
    whose outline crosses itself, is refused with those diagnostics before anything is simulated."""
    if path.suffix.lower() != ".json":
        return _pattern_from_design(path)
    from d2gc.pattern.gcjson import read_pattern_file
    from d2gc.pattern.validate import validate_pattern

    pattern, diags = read_pattern_file(str(path))
    if pattern is not None:
        diags = list(diags) + validate_pattern(pattern)
    return pattern, list(diags), None


def _read_body(path: Path | None, drafted_for=None):
    """(body mesh, fit report or None, diagnostics) for --body.

    Without --body: GarmentCode's mean_all.obj (shipped with d2gc) when the pattern was drafted for
    the mean body (or is unknown); otherwise anny fitted to the drafting measurements.
    """
    if path is not None and path.suffix.lower() in (".yaml", ".yml", ".json"):
        return _fit_body(path)
    from d2gc.sim.bodymesh import BodyMeshError, default_body_path, read_body_mesh
    from d2gc.inputs.body import MEAN_ALL

    if path is None:
        measurements = dict(drafted_for.measurements) if drafted_for is not None else dict(MEAN_ALL)
        if measurements != dict(MEAN_ALL):
            return _fit_measurements(measurements, None)
        path = default_body_path()
    try:
        return read_body_mesh(path), None, []
    except BodyMeshError as exc:
        return None, None, [make("drape-body-unreadable", f"body mesh {path}: {exc.reason}", Location(str(path)))]


def _fit_body(path: Path):
    from d2gc.inputs.body import read_body
    from d2gc.inputs.source import load_path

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
        return None, None, [make("drape-body-fit-missing",
                                 f"fitting a body to measurements needs d2gc's fit extra (anny, torch): {exc}",
                                 Location(str(path) if path else None), missing=str(exc))]
    return fit.mesh, fit.to_json(), []


class _Progress:
    """What the drape is doing, on one line of stderr when it is a terminal (silent otherwise):
    each setup phase by name, then the frames run and the share of the cloth still moving, which
    is what ends a drape (it is at rest below ``settle_fraction``); the frame cap is only a bound."""

    def __init__(self, stream: TextIO, settle_fraction: float):
        self.stream = stream
        self.settle_fraction = settle_fraction
        self.tty = hasattr(stream, "isatty") and stream.isatty()
        self.width = 0

    def phase(self, name: str) -> None:
        self._show(f"draping: {name}")

    def __call__(self, frame: int, cap: int, moving: float | None = None) -> None:
        if frame % 5 and frame != cap:
            return
        still = "" if moving is None else (f", {100 * moving:.1f} % of the cloth moving "
                                           f"(at rest below {100 * self.settle_fraction:g} %)")
        self._show(f"draping: frame {frame}{still}")

    def _show(self, text: str) -> None:
        if self.tty:
            self.stream.write("\r" + text.ljust(self.width))
            self.stream.flush()
            self.width = len(text)

    def done(self) -> None:
        if self.tty and self.width:
            self.stream.write("\n")


def _verdict(result) -> str:
    """The summary's verdict: a drape the frame cap stopped says so first."""
    if result.success:
        return "ok"
    if result.reason == "not-settled":
        return f"FAILED (not settled within the frame cap of {result.report().get('frames', 0)} frames)"
    return f"FAILED ({result.reason})"


def drape_command(args: argparse.Namespace, stdout: TextIO = sys.stdout, stderr: TextIO = sys.stderr) -> int:
    from dataclasses import replace

    from d2gc.sim.device import device_unavailable
    from d2gc.sim.drape import DrapeOptions, drape, write_drape
    from d2gc.sim.solver import SimOptions

    src, out_dir = Path(args.input), Path(args.output)
    if not src.exists():
        stderr.write(f"d2gc drape: {src}: no such file\n")
        return EXIT_USAGE
    if not src.is_file():  # a pipe or a device: never opened (it could block or never end)
        stderr.write(f"d2gc drape: {src}: not a regular file\n")
        return EXIT_USAGE
    unavailable = device_unavailable(args.device)
    if unavailable:
        stderr.write(f"d2gc drape: --device {args.device}: {unavailable}; drape on the CPU with --device cpu\n")
        return EXIT_USAGE
    sim = SimOptions(device=args.device)
    if getattr(args, "frames", None):
        sim = replace(sim, max_frames=args.frames)
    progress = _Progress(stderr, sim.settle_fraction)
    progress.phase("compiling the design" if src.suffix.lower() != ".json" else "reading the pattern")
    pattern, diags, drafted_for = _read_pattern(src)
    if pattern is None or has_errors(diags):
        progress.done()
        _print(stderr, diags)
        return EXIT_ERRORS
    progress.phase("preparing the body")
    body, body_fit, body_diags = _read_body(Path(args.body) if args.body else None, drafted_for)
    diags += body_diags
    if pattern is None or body is None or has_errors(diags):
        progress.done()
        _print(stderr, diags)
        return EXIT_ERRORS
    result = drape(pattern, body, DrapeOptions(args.resolution, sim), progress, progress.phase)
    result.body_fit = body_fit
    # the drape's own findings are about the garment as a whole: they point at the input file
    drape_diags = [d if d.location.file else d.with_file(str(src)) for d in result.diagnostics]
    if not args.no_pictures:
        progress.phase("rendering the pictures")
    from d2gc.files.reading import FileRefused

    try:
        inputs = [src, *([args.body] if args.body else [])]
        diags += drape_diags + write_drape(result, body, out_dir, not args.no_pictures, inputs)
    except (OSError, FileRefused) as exc:
        progress.done()
        stderr.write(f"d2gc drape: cannot write {out_dir}: {exc}\n")
        return EXIT_USAGE
    progress.done()
    _print(stderr, diags)
    stdout.write(f"drape {_verdict(result)}: {result.report().get('frames', 0)} frames, "
                 f"{result.report().get('vertex_count', 0)} vertices, "
                 f"{result.timings.get('total_s', 0.0):.1f} s; wrote {out_dir}/\n")
    return EXIT_OK if result.success else EXIT_ERRORS
