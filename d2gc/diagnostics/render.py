"""Diagnostics as text (for people: the offending line with a caret) and as JSON (for programs and LLMs)."""

from __future__ import annotations

import json
from typing import Iterable, Mapping, Sequence

from d2gc.diagnostics import Diagnostic, Location, Severity
from d2gc.diagnostics.pointers import pointer_to_path

JSON_FORMAT_VERSION = 1


_split: tuple[str | None, list[str]] = (None, [])


def _lines_of(text: str) -> list[str]:
    """``text.splitlines()``, kept for the last text: a file's diagnostics are rendered one after
    another with the same source, and splitting it for each one is quadratic."""
    global _split
    if _split[0] is not text:
        _split = (text, text.splitlines())
    return _split[1]


def _source_lines(text: str | None, line: int | None, end_line: int | None) -> list[tuple[int, str]]:
    if text is None or line is None:
        return []
    lines = _lines_of(text)
    if not 1 <= line <= len(lines):
        return []
    last = min(end_line or line, line + 2, len(lines))
    return [(n, lines[n - 1]) for n in range(line, max(line, last) + 1)]


def _caret(line_text: str, column: int | None, end_column: int | None, same_line_end: bool) -> str:
    start = max((column or 1) - 1, 0)
    if same_line_end and end_column and end_column > (column or 1):
        width = end_column - (column or 1)
    else:
        width = max(len(line_text.rstrip()) - start, 1)
    width = min(width, max(len(line_text) - start, 1), 80)
    return " " * start + "^" * max(width, 1)


def format_text(diag: Diagnostic, source: str | None = None) -> str:
    """One diagnostic as a compiler prints it, with the source line and a caret when known."""
    loc = diag.location
    where = loc.short()
    if loc.pointer and loc.line is None:
        where += f" ({loc.pointer or '/'})"
    out = [f"{where}: {diag.severity.value}[{diag.code}]: {diag.message}"]
    shown = _source_lines(source, loc.line, loc.end_line)[:1]
    if shown:
        number, text = shown[0]
        text = _printable(text)
        gutter = " " * len(str(number))
        same = loc.end_line in (None, loc.line)
        out += [f"{gutter} |", f"{number} | {text}", f"{gutter} | {_caret(text, loc.column, loc.end_column, same)}"]
    if diag.related:
        out.append(f"  = design: {_related_text(diag.related)}")
    if diag.hint:
        out.append(f"  = hint: {diag.hint}")
    return "\n".join(out)


def _printable(line: str) -> str:
    """A source line safe to print on a terminal: control and format characters (an escape
    sequence, a NUL, a carriage return, a right-to-left override that would make the line read
    otherwise than it parses) shown as U+FFFD, one character each so the caret stays under its
    column; tabs kept."""
    if line.isprintable():
        return line
    return "".join(ch if ch.isprintable() or ch == "\t" else "\ufffd" for ch in line)


RELATED_SHOWN = 4  # design places a text diagnostic lists; the JSON output has them all


def _related_text(related: Sequence[Location]) -> str:
    """``collar.bc_depth (d.yaml:10:15), skirt.length (d.yaml, default) and 3 more``."""
    shown = [_related_one(loc) for loc in related[:RELATED_SHOWN]]
    more = len(related) - RELATED_SHOWN
    return ", ".join(shown) + (f" and {more} more" if more > 0 else "")


def _related_one(loc: Location) -> str:
    name = pointer_to_path(loc.pointer or "", skip=1).removesuffix(".v") or "the design"
    return f"{name} ({loc.short()})" if loc.line is not None else f"{name} ({loc.file or '<input>'}, default)"


def summary_counts(diagnostics: Iterable[Diagnostic]) -> dict[str, int]:
    counts = {s.value + "s": 0 for s in Severity}
    for d in diagnostics:
        counts[d.severity.value + "s"] += 1
    return counts


def format_summary(counts: Mapping[str, int], files: int) -> str:
    parts = [f"{counts['errors']} error{'s' * (counts['errors'] != 1)}",
             f"{counts['warnings']} warning{'s' * (counts['warnings'] != 1)}"]
    return f"{files} file{'s' * (files != 1)} checked: " + ", ".join(parts)


def json_report(files: Sequence[Mapping]) -> str:
    """``{"version", "files": [{"path", "kind", "diagnostics"[, "written"]}], "summary"}`` as stable
    JSON; ``written`` (the output files made from that input) where the command writes files."""
    all_diags = [d for f in files for d in f["diagnostics"]]
    payload = {
        "version": JSON_FORMAT_VERSION,
        "files": [{"path": f["path"], "kind": f["kind"], "diagnostics": [d.to_json() for d in f["diagnostics"]],
                   **({"written": list(f["written"])} if "written" in f else {})}
                  for f in files],
        "summary": summary_counts(all_diags),
    }
    text = json.dumps(payload, indent=2, ensure_ascii=False, allow_nan=False) + "\n"
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:  # a lone surrogate (from a JSON escape or a file name): escape it, as JSON may
        text = json.dumps(payload, indent=2, ensure_ascii=True, allow_nan=False) + "\n"
    return text
