"""Emitters: a pattern IR in, the bytes of one output file out.

``EMITTERS`` maps a format name to an :class:`Emitter`; each renders a Pattern (never
mutating it) into bytes and names the file after the pattern, as GarmentCode does:
``<name>_specification.json``, ``<name>_pattern.svg``, ``<name>_pattern.dxf``. Every
emitter writes the pattern at the precision of :mod:`precision` (1e-6 cm), so that the same
design gives the same bytes on any machine.

:func:`write_outputs` validates the pattern, renders every requested format, and only then
writes, each file atomically (a temporary file in the target folder, then ``os.replace``),
so a failure never leaves a half-written file; it never overwrites one of the pattern's
input files.
"""

from __future__ import annotations

import contextlib
import os
import re
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

from d2gc.pattern import gcjson
from d2gc.pattern.ir import Pattern
from d2gc.pattern.precision import emitted_pattern
from d2gc.pattern.validate import validate_pattern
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

    def emit(self, pattern: Pattern, **options: Any) -> Emitted:
        data = self.render(emitted_pattern(pattern), **options)
        return Emitted(file_name=safe_file_stem(pattern.name) + self.suffix, data=data)


# The SVG and DXF writers (and ezdxf) are imported only when a pattern is drawn in them.
def _render_svg(pattern: Pattern, **options: Any) -> bytes:
    from d2gc.pattern.emit.svg import render_svg
    return render_svg(pattern, **options)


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
}


def safe_file_stem(name: str) -> str:
    """A pattern name made safe as a file name (no folders, no hidden or empty names)."""
    stem = re.sub(r"[^A-Za-z0-9._-]", "_", name).lstrip(".")
    return stem or "pattern"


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
                  records: Iterable[Emitted] = ()) -> WriteResult:
    """Validate, render and atomically write ``formats`` of ``pattern`` into ``out_dir``.

    An invalid pattern is refused (nothing written) unless ``allow_invalid``; then it is written
    and its JSON carries the top-level marker ``"d2gc": {"valid": false, "errors": [codes]}``.
    ``records`` are files written beside the pattern's, under the same checks (what the
    pattern was made from).
    ``inputs`` (plus every file named in the pattern's provenance) are never overwritten.
    """
    formats = list(dict.fromkeys(formats))
    unknown = [f for f in formats if f not in EMITTERS]
    if unknown:
        return WriteResult(diagnostics=[make("output-format-unknown", f"unknown output format {f!r}",
                                             value=f, allowed=sorted(EMITTERS)) for f in unknown])
    diagnostics = validate_pattern(emitted_pattern(pattern))  # what is written, as written
    invalid = has_errors(diagnostics)
    if invalid and not allow_invalid:
        return WriteResult(diagnostics=diagnostics + [make(
            "output-invalid-pattern", f"pattern {pattern.name!r} has errors; nothing was written",
            errors=sorted({d.code for d in diagnostics if d.is_error}))])
    options = {"json": {"marker": _invalid_marker(diagnostics)}} if invalid else {}
    files = [EMITTERS[f].emit(pattern, **options.get(f, {})) for f in formats] + list(records)
    targets = [Path(out_dir) / f.file_name for f in files]
    clashes = _input_clashes(targets, list(inputs) + _provenance_files(pattern))
    if clashes:
        return WriteResult(diagnostics=diagnostics + clashes)
    written, problems = _write_all(Path(out_dir), zip(targets, files))
    return WriteResult(written=tuple(written), diagnostics=diagnostics + problems)


def _invalid_marker(diagnostics: list[Diagnostic]) -> dict:
    return {"valid": False, "errors": sorted({d.code for d in diagnostics if d.is_error})}


def _provenance_files(pattern: Pattern) -> list[str]:
    nodes = [*pattern.panels, *(e for p in pattern.panels for e in p.edges), *pattern.stitches]
    return sorted({n.provenance.file for n in nodes if n.provenance is not None and n.provenance.file})


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
        return a.resolve() == b.resolve()
    except OSError:
        return False


def _input_clashes(targets: list[Path], inputs: list[str | os.PathLike]) -> list[Diagnostic]:
    return [make("output-overwrites-input", f"refusing to overwrite input file {target}",
                 Location(file=str(target)), path=str(target))
            for target in targets if any(_same_file(target, Path(i)) for i in inputs)]


def _write_all(out_dir: Path, items) -> tuple[list[Path], list[Diagnostic]]:
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        return [], [_write_failed(out_dir, exc)]
    written, problems = [], []
    for target, emitted in items:
        try:
            write_atomic(target, emitted.data)
            written.append(target)
        except OSError as exc:
            problems.append(_write_failed(target, exc))
    return written, problems


def _write_failed(path: Path, exc: OSError) -> Diagnostic:
    return make("output-write-failed", f"cannot write {path}: {exc.strerror or exc}",
                Location(file=str(path)), path=str(path))


def write_atomic(target: Path, data: bytes) -> None:
    """Write ``data`` to ``target`` so that readers see the old file or the new one, never
    a part: a temporary file in the same folder, flushed to disk, then renamed over it."""
    fd, temp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600 files; outputs get the usual mode
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask

