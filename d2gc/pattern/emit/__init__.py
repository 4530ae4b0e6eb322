"""Emitters: a pattern IR in, the bytes of one output file out.

``EMITTERS`` maps a format name to an :class:`Emitter`; each renders a Pattern (never
mutating it) into bytes and names the file after the pattern, as GarmentCode does:
``<name>_specification.json``, ``<name>_pattern.svg``, ``<name>_pattern.dxf``. Every
emitter writes the pattern at the precision of :mod:`precision` (1e-6 cm), so that the same
design gives the same bytes on any machine.

:func:`write_outputs` validates the pattern, renders every requested format, and only then
writes, each file atomically (a temporary file in the target folder, then ``os.replace``),
so a failure never leaves a half-written file; it never overwrites one of the pattern's
input files. The files are build outputs, made again by compiling again: they are not synced
to disk one by one (``fsync``) unless ``durable`` asks for it (``d2gc compile --durable``).
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass, field
from itertools import chain
from operator import attrgetter
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

from d2gc.files.reading import FileRefused
from d2gc.files.writing import Protected, look_at, protected, safe_name, write_file
from d2gc.pattern import gcjson
from d2gc.pattern.ir import Pattern
from d2gc.pattern.precision import emitted_pattern
from d2gc.pattern.validate import UNWRITABLE_CODES, validate_pattern
from d2gc.diagnostics import Diagnostic, Location, has_errors, make


@dataclass(frozen=True)
class Emitted:
    file_name: str
    data: bytes


@dataclass(frozen=True)
class Emitter:
    """One output format: ``render(pattern, **options) -> bytes`` and the file name suffix."""

    format: str
    suffix: str
    render: Callable[..., bytes]
    description: str
    requires: tuple[str, ...] = ()  # modules it needs beyond the core install (an extra's)
    extra: str | None = None        # the extra that installs them

    def missing(self) -> list[str]:
        """The required modules that cannot be imported here."""
        import importlib.util

        return [m for m in self.requires if importlib.util.find_spec(m) is None]

    def emit(self, pattern: Pattern, **options: Any) -> Emitted:
        data = self.render(emitted_pattern(pattern), **options)
        return Emitted(file_name=safe_file_stem(pattern.name) + self.suffix, data=data)


# The SVG and DXF writers (and ezdxf) are imported only when a pattern is drawn in them.
def _render_svg(pattern: Pattern, *, markings: bool = False, **options: Any) -> bytes:
    if markings:  # the drawing ready to cut: seam allowances, notches, grainlines, labels, legend
        from d2gc.pattern.emit.printing import render_marked_svg_file
        return render_marked_svg_file(pattern, **options)
    from d2gc.pattern.emit.svg import render_svg
    return render_svg(pattern, **{k: v for k, v in options.items() if k not in PRINT_OPTIONS})


#: the options of the print emitters (d2gc.pattern.emit.printing) that a plain drawing ignores
PRINT_OPTIONS = ("seam_allowance", "hem_allowance", "edge_allowances", "paper")


def _render_pdf(pattern: Pattern, **options: Any) -> bytes:
    from d2gc.pattern.emit.printing import render_pdf_file
    return render_pdf_file(pattern, **options)


def _render_aama(pattern: Pattern, **options: Any) -> bytes:
    from d2gc.pattern.emit.printing import render_aama_file
    return render_aama_file(pattern, **{k: v for k, v in options.items() if k != "paper"})


def _render_cutlist(pattern: Pattern, **options: Any) -> bytes:
    from d2gc.pattern.emit.printing import render_cutlist_file
    return render_cutlist_file(pattern, **{k: v for k, v in options.items() if k != "paper"})


def _render_dxf(pattern: Pattern, **options: Any) -> bytes:
    from d2gc.pattern.emit.dxf import render_dxf
    return render_dxf(pattern, **options)


def _render_json(pattern: Pattern, *, marker: dict | None = None) -> bytes:
    return gcjson.dumps(pattern, marker=marker).encode("utf-8")


SPECIFICATION_SUFFIX = "_specification"
RECORD_SUFFIX = "_design.yaml"  # the design and body a pattern was compiled from, beside its files

EMITTERS: dict[str, Emitter] = {
    "json": Emitter("json", SPECIFICATION_SUFFIX + ".json", _render_json, "GarmentCode specification JSON"),
    "svg": Emitter("svg", "_pattern.svg", _render_svg, "flat drawing at 1:1 scale (cm), with stitch marks"),
    "dxf": Emitter("dxf", "_pattern.dxf", _render_dxf, "DXF R2010 in cm: one layer and block per panel"),
    "pdf": Emitter("pdf", "_pattern.pdf", _render_pdf, "tiled printable PDF ready to cut (A4, Letter, A0, roll)",
                   requires=("reportlab",), extra="print"),
    "aama": Emitter("aama", "_aama.dxf", _render_aama, "DXF-AAMA / ASTM D6673 pieces (mm) for pattern CAD"),
    "cutlist": Emitter("cutlist", "_cutlist.json", _render_cutlist, "cut list and seam matching record (JSON)"),
}
#: formats drawn from the cut plan: they take the print options and mark an invalid pattern
PRINT_FORMATS = ("pdf", "aama", "cutlist")


def safe_file_stem(name: str) -> str:
    """A pattern name made safe as a file name (no folders, no hidden or empty names)."""
    stem = re.sub(r"[^A-Za-z0-9._-]", "_", name).lstrip(".")
    return safe_name(stem)


@dataclass(frozen=True)
class WriteResult:
    """What :func:`write_outputs` did: the files written and every problem found."""

    written: tuple[Path, ...] = ()
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not has_errors(self.diagnostics)


def write_outputs(pattern: Pattern, out_dir: str | os.PathLike, formats: Iterable[str], *,
                  allow_invalid: bool = False, inputs: Iterable[str | os.PathLike] = (),
                  records: Iterable[Emitted] = (), within: str | os.PathLike | None = None,
                  options: Mapping[str, Mapping[str, Any]] | None = None, durable: bool = False) -> WriteResult:
    """Validate, render and atomically write ``formats`` of ``pattern`` into ``out_dir``.

    An invalid pattern is refused (nothing written) unless ``allow_invalid``; then it is written
    and its JSON carries the top-level marker ``"d2gc": {"valid": false, "errors": [codes]}``.
    ``records`` are files written beside the pattern's, under the same checks (what the
    pattern was made from).
    ``inputs`` (plus every file named in the pattern's provenance) are never overwritten.
    Every file stays inside ``within`` (default ``out_dir``; the compile passes its -o folder),
    through :mod:`d2gc.files.writing`: no file through a linked folder, onto a device or link.
    ``options`` are each format's render options (the print options: docs/print.md); an invalid
    pattern's drawings and print files are marked invalid too. A format whose extra is not
    installed is refused before anything is written.
    Each file is written atomically: a reader sees the old file or the new one, never a part.
    ``durable`` also syncs each file to disk before it replaces the old one, so that it survives
    a power cut whole; without it (the default: the files are made again by compiling again, as
    a compiler's are) a crash right after the write may leave an older or an empty file.
    """
    formats = list(dict.fromkeys(formats))
    unknown = [f for f in formats if f not in EMITTERS]
    if unknown:
        return WriteResult(diagnostics=[make("output-format-unknown", f"unknown output format {f!r}",
                                             value=f, allowed=sorted(EMITTERS)) for f in unknown])
    unavailable = _unavailable(formats)
    if unavailable:
        return WriteResult(diagnostics=unavailable)
    diagnostics = validate_pattern(emitted_pattern(pattern))  # what is written, as written
    invalid = has_errors(diagnostics)
    unwritable = sorted({d.code for d in diagnostics if d.code in UNWRITABLE_CODES})
    if invalid and (unwritable or not allow_invalid):
        why = f" ({', '.join(unwritable)}: no file can hold these numbers)" if unwritable and allow_invalid else ""
        return WriteResult(diagnostics=diagnostics + [make(
            "output-invalid-pattern", f"pattern {pattern.name!r} has errors; nothing was written{why}",
            hint="Fix the listed errors: even --allow-invalid writes only finite numbers within the bounds."
            if why else None, errors=sorted({d.code for d in diagnostics if d.is_error}))])
    options = {f: dict(given) for f, given in (options or {}).items()}
    if invalid:
        marker = _invalid_marker(diagnostics)
        options.setdefault("json", {})["marker"] = marker
        for f in ("svg", *PRINT_FORMATS):
            options.setdefault(f, {})["invalid"] = tuple(marker["errors"])
    files = [EMITTERS[f].emit(pattern, **options.get(f, {})) for f in formats] + list(records)
    targets = [Path(out_dir) / f.file_name for f in files]
    kept = protected(inputs).plus(_provenance_files(pattern))
    looks = [_look(target) for target in targets]
    clashes = _input_clashes(targets, looks, kept)
    if clashes:
        return WriteResult(diagnostics=diagnostics + clashes)
    written, problems = _write_all(zip(targets, files, looks), Path(within or out_dir), kept, durable)
    return WriteResult(written=tuple(written), diagnostics=diagnostics + problems)


def _unavailable(formats: list[str]) -> list[Diagnostic]:
    out = []
    for f in formats:
        missing = EMITTERS[f].missing()
        if missing:
            out.append(make("output-format-unavailable", f"the {f} output needs {', '.join(missing)}, which is not "
                            f"installed (pip install \"d2gc[{EMITTERS[f].extra}]\")", value=f, missing=missing,
                            extra=EMITTERS[f].extra))
    return out


def _invalid_marker(diagnostics: list[Diagnostic]) -> dict:
    return {"valid": False, "errors": sorted({d.code for d in diagnostics if d.is_error})}


def _provenance_files(pattern: Pattern) -> list[str]:
    nodes = chain(pattern.panels, chain.from_iterable(p.edges for p in pattern.panels), pattern.stitches)
    files = {where.file for where in map(_PROVENANCE, nodes) if where is not None}
    return sorted(f for f in files if f)


_PROVENANCE = attrgetter("provenance")


def _look(target: Path) -> dict[str, Any]:
    """The target's ``lstat`` as :func:`write_file` takes it (``looked``), or nothing when it cannot
    be looked at (the writer looks again and reports why): each target is looked at once."""
    try:
        return {"looked": look_at(target)}
    except (OSError, ValueError):
        return {}


def _input_clashes(targets: list[Path], looks: list[dict[str, Any]], inputs: Protected) -> list[Diagnostic]:
    """The targets that are inputs (links followed), before anything is written."""
    return [make("output-overwrites-input", f"refusing to overwrite input file {target}",
                 Location(file=str(target)), path=str(target))
            for target, look in zip(targets, looks) if _input_at(target, look, inputs) is not None]


def _input_at(target: Path, look: dict[str, Any], inputs: Protected) -> str | None:
    """``inputs.match(target)`` from the target's ``lstat`` (a link is followed)."""
    st = look.get("looked")
    if st is None or stat.S_ISLNK(st.st_mode):
        return inputs.match(target) if "looked" not in look or st is not None else None
    return inputs.match_stat(st)


def _write_all(items, within: Path, inputs: Protected, durable: bool) -> tuple[list[Path], list[Diagnostic]]:
    """Write each file through the safe-output layer, confined to ``within`` (the -o folder, resolved
    once for them all)."""
    written, problems = [], []
    real_within = os.path.realpath(within)
    for target, emitted, look in items:
        try:
            written.append(write_file(target, emitted.data, folder=within, inputs=inputs, durable=durable,
                                      real_folder=real_within, **look))
        except FileRefused as refusal:
            problems.append(make(refusal.code, refusal.message, Location(file=refusal.path), path=refusal.path))
    return written, problems

