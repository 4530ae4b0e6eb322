"""``d2gc design`` and ``d2gc edit``: a description (words, pictures) or an edit becomes a design file.

``d2gc design PROMPT -o design.yaml`` asks a model the vocabulary's questions
(:mod:`d2gc.agents.flow`), compiles the design and repairs it (:mod:`d2gc.agents.repair_loop`),
writes the design file (with the ``body:`` section of ``--body``, the body it is drafted for),
the pattern (``<stem>_specification.json`` and ``<stem>_pattern.svg`` beside it, when it builds)
and the transcript of every model exchange (``<stem>.transcript.jsonl``), and prints the
diagnostics. ``d2gc edit DESIGN INSTRUCTION -o new.yaml`` changes only the parameters the
instruction names, keeps the design's own ``body:`` and ``allowance:`` sections (the edit is made
and checked on that body) and prints the parameter diff; it never writes over DESIGN.

The default backend is ``projector`` when it is registered and loads here, else ``local``,
else ``lookup``; the line ``backend: NAME`` says which ran. The agents' modules are imported only when one of
these commands runs.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from d2gc.cli.app import EXIT_ERRORS, EXIT_OK, EXIT_USAGE, Streams, UsageError, write_atomic

# the first of these that loads is the default; the lookup needs no model, so `d2gc design` works on
# the core install (the line `backend: ...` says which answered and why the others were skipped)
DEFAULT_BACKENDS = ("projector", "local", "lookup")
IMAGE_TYPES = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".webp": "image/webp"}
MAX_IMAGE_BYTES = 20 * 1024 * 1024
TRANSCRIPT_SUFFIX = ".transcript.jsonl"


def _backend_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--image", action="append", default=[], metavar="FILE",
                   help="a picture of the garment (PNG, JPEG, WebP); may be repeated")
    p.add_argument("--backend", help="the model: projector, local, local-lora, openai, scripted, lookup "
                   "(default: projector if it loads here, else local, else lookup)")
    p.add_argument("--model", help="the model name (openai backend; default from D2GC_MODEL / OPENAI_MODEL)")
    p.add_argument("--base-url", help="the server (openai backend; default from D2GC_BASE_URL / OPENAI_BASE_URL)")
    p.add_argument("--script", metavar="FILE", help="the reply script of the scripted backend (JSON or YAML)")
    p.add_argument("--seed", type=int, help="seed for the model's sampling (the same seed gives the same design)")
    p.add_argument("--body", help="body file the design is made for, where it has no body: section of its own "
                   "(default: the mean body)")
    p.add_argument("--format", choices=("text", "json"), default="text", help="diagnostics as text (default) or JSON")


def configure_design(p: argparse.ArgumentParser) -> None:
    p.add_argument("prompt", metavar="PROMPT", help="the garment in words")
    _backend_options(p)
    p.add_argument("--refine", type=int, default=0, metavar="N",
                   help="rounds of the comparison loop after the design builds (default 0)")
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="the design file to write (YAML)")


def configure_edit(p: argparse.ArgumentParser) -> None:
    p.add_argument("design", metavar="DESIGN", help="the design file to edit")
    p.add_argument("instruction", metavar="INSTRUCTION", help='what to change, e.g. "make the sleeves longer"')
    _backend_options(p)
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="the edited design file to write")


# --- shared ----------------------------------------------------------------------------------------

def _images(paths: list[str]):
    from d2gc.agents.backends.base import Image

    images = []
    for name in paths:
        path = Path(name)
        media_type = IMAGE_TYPES.get(path.suffix.lower())
        if media_type is None:
            raise UsageError(f"--image {name}: not a PNG, JPEG or WebP file")
        try:
            if path.stat().st_size > MAX_IMAGE_BYTES:
                raise UsageError(f"--image {name}: larger than {MAX_IMAGE_BYTES // (1024 * 1024)} MiB")
            images.append(Image(path.read_bytes(), media_type))
        except OSError as exc:
            raise UsageError(f"--image {name}: cannot read it ({exc.strerror or exc})") from None
    return tuple(images)


def _options(args: argparse.Namespace) -> dict:
    given = {"model": args.model, "base_url": args.base_url, "script": args.script}
    return {key: value for key, value in given.items() if value is not None}


def _backend(args: argparse.Namespace, streams: Streams, *, default: tuple[str, ...] = DEFAULT_BACKENDS):
    """The backend asked for, or the first default that loads; the line ``backend: NAME``."""
    from d2gc.agents.backends import BACKENDS, get_backend
    from d2gc.agents.backends.base import BackendError

    if args.backend:
        backend = get_backend(args.backend, _options(args))
        streams.stderr.write(f"backend: {args.backend}\n")
        return backend
    skipped = []
    for name in default:
        if name not in BACKENDS:
            skipped.append(f"{name} (not registered)")
            continue
        try:
            backend = get_backend(name, _options(args))
        except BackendError as error:
            skipped.append(f"{name} ({error.message})")
            continue
        streams.stderr.write(f"backend: {name} (default" + (f"; skipped {', '.join(skipped)}" if skipped else "")
                             + ")\n")
        return backend
    raise BackendError("agent-backend-unavailable", "no default backend loads here: " + "; ".join(skipped),
                       "install d2gc[agents] (local model) or name a backend with --backend")


def _body(path: str | None):
    if path is None:
        return None
    from d2gc.cli.commands import load_body_option
    from d2gc.diagnostics import has_errors

    body, problems = load_body_option(path)
    if body is None or has_errors(problems):
        raise UsageError(f"--body {path}: " + "; ".join(d.message for d in problems if d.is_error))
    return body


def _check_text(name: str, text: str) -> None:
    """Refuse a text argument that is not UTF-8: its bytes decode, as Python decodes a command
    line, to lone surrogates, which no model request, transcript or design file can carry."""
    from d2gc.inputs.source import LONE_SURROGATE

    if not text.isascii() and LONE_SURROGATE.search(text):
        raise UsageError(f"{name} is not UTF-8 text: write it in UTF-8")


def _print(streams: Streams, diagnostics, fmt: str) -> None:
    from d2gc.diagnostics.render import format_summary, format_text, json_report, summary_counts

    if fmt == "json":
        streams.stdout.write(json_report([{"path": None, "kind": "design", "diagnostics": list(diagnostics)}]))
        return
    for d in diagnostics:
        streams.stdout.write(format_text(d, None) + "\n")
    streams.stdout.write(format_summary(summary_counts(list(diagnostics)), 1) + "\n")


def _backend_failure(streams: Streams, error) -> int:
    streams.stderr.write(f"error [{error.code}]: {error.message}\n" + (f"  hint: {error.hint}\n" if error.hint else ""))
    return EXIT_USAGE


# --- design -----------------------------------------------------------------------------------------

def run_design(args: argparse.Namespace, streams: Streams) -> int:
    from d2gc.agents.backends.base import BackendError
    from d2gc.agents.designer import design_from_brief, design_yaml
    from d2gc.agents.flow import Brief
    from d2gc.agents.repair_loop import own_sections
    from d2gc.agents.transcript import Transcript

    if args.refine < 0:
        raise UsageError("--refine takes 0 or more rounds")
    _check_text("PROMPT", args.prompt)
    output = Path(args.output)
    images, body = _images(args.image), _body(args.body)
    transcript = Transcript()
    brief = Brief(args.prompt, images)
    try:
        backend = _backend(args, streams)
        run = design_from_brief(backend, brief, body=body, seed=args.seed, transcript=transcript)
        document, result, notes = _refined(args, backend, run, brief, body)
    except BackendError as error:
        _write_transcript(output, transcript, _inputs(args))
        return _backend_failure(streams, error)
    seed = "" if args.seed is None else f", seed {args.seed}"
    header = f"d2gc design (backend {getattr(backend, 'name', args.backend)}{seed}): {args.prompt}"
    # drafted for --body, the file keeps that body: `d2gc compile` on it builds the pattern written beside it
    write_atomic(output, design_yaml({**document, **own_sections(body)}, " ".join(header.split())),
                 protect=_inputs(args))
    written = _write_transcript(output, run.transcript, _inputs(args))
    _print(streams, [*_images_ignored(images, backend), *run.diagnostics, *notes, *result.diagnostics], args.format)
    streams.stderr.write(f"design: {output}\ntranscript: {written}\n")
    if not result.ok:
        streams.stderr.write("pattern: not written (the design has errors)\n")
        return EXIT_ERRORS
    for path in _write_pattern(output, result.pattern, _inputs(args)):
        streams.stderr.write(f"pattern: {path}\n")
    return EXIT_OK


def _images_ignored(images, backend) -> list:
    """A warning when images were given to a backend that answers from words alone."""
    if not images or getattr(backend, "accepts_images", False):
        return []
    from d2gc.diagnostics import make

    return [make("agent-images-ignored", f"{len(images)} image(s) left out: the backend "
                 f"{getattr(backend, 'name', '?')} takes words only", count=len(images))]


def _refined(args, backend, run, brief, body):
    """(document, compile result, the loop's diagnostics) after ``--refine N`` rounds of the
    comparison loop (:func:`d2gc.agents.refine.refine`) on a design that builds; the session's
    own otherwise. The loop's exchanges join the session's transcript."""
    if not args.refine or not run.ok:
        return run.document, run.result, ()
    from d2gc.agents.refine import refine
    from d2gc.agents.repair_loop import design_document
    from d2gc.inputs.design import Design

    refined = refine(Design(run.repair.values), backend, rounds=args.refine, body=body, seed=args.seed,
                     transcript=run.transcript, brief=brief)
    return design_document(refined.design.values), refined.compiled, tuple(refined.diagnostics)


def _inputs(args: argparse.Namespace) -> list[Path]:
    """The files a run reads, which none of its outputs may replace."""
    named = [*args.image, *([args.body] if args.body else []), *([args.script] if args.script else [])]
    return [Path(name) for name in named]


def _write_transcript(output: Path, transcript, protect: list[Path]) -> Path:
    path = output.with_name(output.stem + TRANSCRIPT_SUFFIX)
    write_atomic(path, transcript.to_jsonl(), protect=[output, *protect])
    return path


def _write_pattern(output: Path, pattern, protect: list[Path]) -> list[Path]:
    written = []
    for suffix, data in (("_specification.json", pattern.to_json()), ("_pattern.svg", pattern.to_svg())):
        path = output.with_name(output.stem + suffix)
        write_atomic(path, data, protect=[output, *protect])
        written.append(path)
    return written


# --- edit -------------------------------------------------------------------------------------------

def _drafted_for(design, source: Path, given):
    """The design with the body it is edited on as its own section: its own, else ``--body``, else
    the body.yaml beside the source (the body ``d2gc compile SOURCE --body ...`` compiles it on), so
    that the edited file, wherever it is written, is compiled on the body it was edited for. The mean
    body is not written. None, with the sibling's diagnostics, when that body.yaml has errors."""
    from dataclasses import replace

    from d2gc.inputs.documents import resolve_body, sibling_body

    if design.body is not None or (given is None and sibling_body(source) is None):
        return design, []
    body, found = resolve_body(source, None, given)
    return (None, found) if body is None else (replace(design, body=body), found)


def _edit_inputs(source: Path, args: argparse.Namespace) -> list[Path]:
    """The files an edit reads, which none of its outputs may replace: the source, the body.yaml
    beside it (the body it is edited on, where it has none of its own) and the run's options."""
    from d2gc.inputs.documents import sibling_body

    beside = sibling_body(source)
    return [source, *([beside] if beside is not None else []), *_inputs(args)]


def run_edit(args: argparse.Namespace, streams: Streams) -> int:
    import d2gc
    from d2gc.agents.backends.base import BackendError
    from d2gc.agents.designer import design_yaml
    from d2gc.agents.edit import edit_design
    from d2gc.inputs.safe_files import IO_CODES

    _check_text("INSTRUCTION", args.instruction)
    source = Path(args.design)
    design, problems = d2gc.read_design(source)
    if design is None or any(d.is_error for d in problems):
        _print(streams, problems, args.format)
        return EXIT_USAGE if any(d.code in IO_CODES for d in problems) else EXIT_ERRORS
    images, body = _images(args.image), _body(args.body)
    design, found = _drafted_for(design, source, body)
    if design is None:
        _print(streams, found, args.format)
        return EXIT_ERRORS
    try:
        backend = _backend(args, streams, default=()) if args.backend else None
        result = edit_design(design, args.instruction, images=images, backend=backend, body=body, seed=args.seed)
    except BackendError as error:
        return _backend_failure(streams, error)
    output = Path(args.output)
    header = " ".join(f"d2gc edit {source.name}: {args.instruction}".split())
    protect = _edit_inputs(source, args)
    write_atomic(output, design_yaml(result.document(), header), protect=protect)
    if backend is not None:
        _write_transcript(output, result.transcript, protect)
    streams.stdout.write((result.diff() or "no parameter changed") + "\n")
    for note in result.notes:
        streams.stderr.write(f"note: {note}\n")
    # the file written, compiled as `d2gc compile OUT` compiles it: on the body section it keeps
    compiled = d2gc.compile(output, body=body)
    _print(streams, [*result.diagnostics, *compiled.diagnostics], args.format)
    return EXIT_OK if compiled.ok else EXIT_ERRORS
