"""Telling design and body documents apart, and checking one document completely.

A document's kind comes from its content, not its name: a top-level ``design:`` key makes
a design (a ``body:`` key beside it is that design's body), a ``body:`` key alone makes a
body. This is the pure core of ``d2gc validate``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Iterable, Iterator

from d2gc.diagnostics import Diagnostic, Location, has_errors, make, sorted_diagnostics
from d2gc.inputs.allowance_section import Allowance, read_allowance
from d2gc.inputs.body import Body, read_body
from d2gc.inputs.body import default_body as mean_body
from d2gc.inputs.design import Design, read_design
from d2gc.inputs.params import BY_PATH
from d2gc.inputs.rules import apply_rules
from d2gc.diagnostics.pointers import pointer_to_path
from d2gc.inputs.safe_files import IO_CODES, scan
from d2gc.inputs.source import Document, decode, load_text, read_text

DOCUMENT_SUFFIXES = (".yaml", ".yml", ".json")


def document_kind(doc: Document) -> str | None:
    data = doc.data
    if not isinstance(data, dict):
        return None
    if "design" in data:
        return "design"
    # A `body:` that is not a mapping, beside other keys, is some other file's field (e.g. a
    # corpus meta.json naming its body), not a body document.
    if "body" in data and (isinstance(data["body"], dict) or len(data) == 1):
        return "body"
    return None


@dataclass(frozen=True)
class Checked:
    """A checked document: its kind, what was read from it, and every problem found."""

    path: str | None
    kind: str | None
    diagnostics: tuple[Diagnostic, ...]
    source: str | None = None
    design: Design | None = None
    body: Body | None = None
    io_failure: bool = False
    document: Document | None = None
    # a design's: the body its rules ran with and that it is compiled on (see resolve_body)
    compile_body: Body | None = None
    # a design's `allowance:` section (d2gc.inputs.allowance_section), None when it has none
    allowance: Allowance | None = None

    @property
    def ok(self) -> bool:
        return not any(d.is_error for d in self.diagnostics)


SIBLING_BODY = "body.yaml"


def sibling_body(design_path: str | Path | None) -> Path | None:
    """The ``body.yaml`` beside a design file, if there is one (none for standard input or text)."""
    if design_path is None or not Path(design_path).is_file():
        return None
    sibling = Path(design_path).parent / SIBLING_BODY
    return sibling if sibling.is_file() and sibling != Path(design_path) else None


def resolve_body(design_path: str | Path | None, own: Body | None, given: Body | None = None,
                 *, beside: bool = True) -> tuple[Body | None, list[Diagnostic]]:
    """The body a design is compiled on, the first there is of: the design's own ``body:``
    section, the ``given`` body (``--body``), a ``body.yaml`` beside the design file (GarmentCode's
    corpus layout; looked for only with ``beside``), the embedded mean body. None, with the
    sibling's diagnostics, when the body.yaml beside the design has errors; otherwise its
    diagnostics are the sibling's findings (measurements estimated ...)."""
    if own is not None:
        return own, []
    if given is not None:
        return given, []
    sibling = sibling_body(design_path) if beside else None
    if sibling is not None:
        checked = check_path(str(sibling))
        if has_errors(checked.diagnostics):
            return None, list(checked.diagnostics)
        if checked.body is not None:
            return checked.body, list(checked.diagnostics)
    return mean_body(), []


def check_document(doc: Document, load_problems: Iterable[Diagnostic] = (), default_body: Body | None = None,
                   *, beside: bool = False) -> Checked:
    """Check one document. A design's rules run on the body :func:`resolve_body` gives
    (``default_body`` is the given one; the body.yaml beside the file counts only with
    ``beside``, as ``d2gc compile`` does), so that they see the body it is compiled on."""
    problems = list(load_problems)
    kind = document_kind(doc)
    design = body = compile_body = allowance = None
    found_beside: list[Diagnostic] = []
    if kind is None:
        problems.append(make("document-kind-unknown", "the document has neither a `design:` nor a `body:` key",
                             Location(file=doc.path, line=1, column=1, pointer="")))
    elif kind == "body":
        body, found = read_body(doc)
        problems += found
    else:
        design, found = read_design(doc)
        problems += found
        allowance, found = read_allowance(doc)
        problems += found
        if isinstance(doc.data, dict) and doc.data.get("body") is not None:
            body, found = read_body(doc)
            problems += found
        if design is not None:
            compile_body, found_beside = resolve_body(doc.path, body, default_body, beside=beside)
            # a body.yaml beside the design that cannot be read: its errors say so, the rules use the mean body
            rules = apply_rules(design, compile_body or mean_body(), doc)
            problems += _about_valid_values(rules, problems)
    problems = [with_params(d) for d in _without_tag_followups(problems) + found_beside]
    return Checked(doc.path, kind, tuple(sorted_diagnostics(problems)), doc.text, design, body, document=doc,
                   compile_body=compile_body, allowance=allowance)


def point_at_design(diagnostics: Iterable[Diagnostic], checked: Checked) -> list[Diagnostic]:
    """The diagnostics of compiling a checked design, each tied to the design: one without a file
    (about the pattern as a whole) gets the design's file; one that points into the garment
    program and names design parameters gets ``ctx.params`` (their dotted paths) and, in
    ``related``, where each is in the design (its line when given, its JSON pointer always)."""
    return [_tied_to_design(d, checked) for d in diagnostics]


def _tied_to_design(d: Diagnostic, checked: Checked) -> Diagnostic:
    if d.location.file is None:
        return d.with_file(checked.path)
    if d.location.file == checked.path or checked.design is None or d.related:
        return d
    params = design_parameters(d)
    if not params:
        return d
    related = tuple(_parameter_location(path, checked) for path in params)
    return replace(d, ctx={**d.ctx, "params": list(params)}, related=related)


def with_params(d: Diagnostic) -> Diagnostic:
    """``d`` with ``ctx.params`` (the design parameters it involves: the one its pointer names,
    those its ctx or message names) where its producer gave none, so that every diagnostic of a
    design document names its parameters the same way."""
    if "params" in d.ctx:
        return d
    params = design_parameters(d)
    return replace(d, ctx={**d.ctx, "params": list(params)}) if params else d


def design_parameters(d: Diagnostic) -> tuple[str, ...]:
    """The design parameters a diagnostic involves: ``ctx.params`` where a stage gave them, else
    those its ctx or message names."""
    from d2gc.inputs.mentions import named_parameters  # the one reader of parameter names in diagnostics

    given = [p for p in d.ctx.get("params", ()) if isinstance(p, str) and p in BY_PATH]
    return tuple(dict.fromkeys(given + list(named_parameters(d))))


def _parameter_location(path: str, checked: Checked) -> Location:
    pointer = checked.design.pointer(path)
    if path in checked.design.given and checked.document is not None:
        return checked.document.location(pointer)
    return Location(file=checked.path, pointer=pointer)


def _errored_params(problems: Iterable[Diagnostic]) -> set[str]:
    """Dotted paths of the design parameters whose value was refused."""
    out = set()
    for d in problems:
        pointer = d.location.pointer or ""
        if d.is_error and pointer.startswith("/design/"):
            path = pointer_to_path(pointer, skip=1)
            out.add(path[:-2] if path.endswith(".v") else path)
    return out


def _about_valid_values(rules: Iterable[Diagnostic], problems: Iterable[Diagnostic]) -> list[Diagnostic]:
    # A refused value is replaced by its default; a rule about that default would confuse
    # whoever wrote the value (a misspelt meta.bottom is not an "empty design").
    errored = _errored_params(problems)
    def involved(d: Diagnostic) -> set[str]:
        return set(d.ctx.get("params", ())) | ({d.ctx["param"]} if "param" in d.ctx else set())
    return [d for d in rules if not involved(d) & errored]


def _without_tag_followups(problems: list[Diagnostic]) -> list[Diagnostic]:
    # A value under a refused tag (`!!python/object`, `!cm`) is reported once, by the tag.
    tagged = {d.location.pointer for d in problems if d.code == "yaml-unsupported-tag"}
    def follows(d: Diagnostic) -> bool:
        pointer = d.location.pointer
        return d.code != "yaml-unsupported-tag" and pointer is not None and \
            any(pointer == t or pointer.startswith(t + "/") for t in tagged)
    return [d for d in problems if not follows(d)]


def check_path(path: str, default_body: Body | None = None, *, beside: bool = False) -> Checked:
    text, problems = read_text(path)
    if text is None:
        io = any(p.code in IO_CODES for p in problems)
        return Checked(path, None, tuple(problems), None, io_failure=io)
    return check_text(text, path, default_body, beside=beside)


def check_bytes(raw: bytes, path: str, default_body: Body | None = None) -> Checked:
    """:func:`check_path` for bytes read elsewhere (standard input), under the name ``path``."""
    text, problems = decode(raw, path)
    if text is None:
        return Checked(path, None, tuple(problems))
    return check_text(text, path, default_body)


def check_text(text: str, path: str | None, default_body: Body | None = None, *, beside: bool = False) -> Checked:
    doc, problems = load_text(text, path)
    if doc is None:  # a syntax error: its text is kept so that the error is shown in its line
        return Checked(path, None, tuple(problems), text)
    return check_document(doc, problems, default_body, beside=beside)


@dataclass
class Expansion:
    files: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)
    #: files of the folders searched that are not read (links out of the folder, pipes, devices)
    refused: list[Diagnostic] = field(default_factory=list)


def expand_paths(args: Iterable[str]) -> Expansion:
    """Files, folders (searched recursively for .yaml/.yml/.json) and glob patterns, in a stable order."""
    out = Expansion()
    for arg in args:
        p = Path(arg)
        if p.is_dir():
            found, refused = scan(p, DOCUMENT_SUFFIXES)
            out.files += [str(f) for f in found]
            out.refused += refused
        elif os.path.lexists(p):  # a pipe or a device named outright: the reader refuses it
            out.files.append(arg)
        elif any(ch in arg for ch in "*?["):
            matches = sorted(str(f) for f in Path().glob(arg) if f.is_file()) if not p.is_absolute() else \
                sorted(str(f) for f in Path(p.anchor).glob(str(p.relative_to(p.anchor))) if f.is_file())
            if matches:
                out.files += matches
            else:
                out.missing.append(arg)
        else:
            out.missing.append(arg)
    return out


def refused_file(diagnostic: Diagnostic) -> Checked:
    """A file of a searched folder that was not read (:attr:`Expansion.refused`), as checked."""
    return Checked(diagnostic.location.file, None, (diagnostic,), io_failure=diagnostic.code in IO_CODES)


def iter_checked(paths: Iterable[str], *, from_folder: set[str], default_body: Body | None = None) -> Iterator[Checked]:
    """Check each path; documents found by folder search that are neither designs nor bodies are skipped."""
    for path in paths:
        checked = check_path(path, default_body)
        unknown_only = checked.kind is None and all(d.code == "document-kind-unknown" for d in checked.diagnostics)
        if path in from_folder and unknown_only:
            continue
        yield checked
