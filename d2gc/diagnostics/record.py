"""The one diagnostic record every stage of d2gc reports with.

A diagnostic is data, not an exception: stages collect all problems they find in one
pass and hand them back next to their result, so that a person (or an LLM agent) gets
every problem in one round. The codes themselves live in :mod:`d2gc.diagnostics.codes`.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any, Iterable, Mapping


class Severity(enum.Enum):
    """How bad a problem is. Errors stop a stage from producing output."""

    ERROR = "error"
    WARNING = "warning"
    INFO = "info"

    @property
    def rank(self) -> int:
        return {"error": 0, "warning": 1, "info": 2}[self.value]


@dataclass(frozen=True, slots=True)
class Location:
    """Where a problem is: a span in a file and, for YAML/JSON documents, a JSON pointer.

    Lines and columns are 1-based; ``end_*`` point just past the span. Any part may be
    unknown (``None``): a problem found in a value built from defaults has a pointer but
    no line, a problem with a whole file has a file and nothing else.
    """

    file: str | None = None
    line: int | None = None
    column: int | None = None
    end_line: int | None = None
    end_column: int | None = None
    pointer: str | None = None

    def to_json(self) -> dict[str, Any]:
        return {
            "file": self.file,
            "line": self.line,
            "column": self.column,
            "end_line": self.end_line,
            "end_column": self.end_column,
            "pointer": self.pointer,
        }

    def short(self) -> str:
        """``file:line:col`` as compilers print it, with what is known."""
        parts = [self.file or "<input>"]
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)


def _freeze(value: Any) -> Any:
    if isinstance(value, Mapping):
        return MappingProxyType({k: _freeze(v) for k, v in value.items()})
    if isinstance(value, list):
        return tuple(_freeze(v) for v in value)
    return value


def _thaw(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _thaw(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return [_thaw(v) for v in value]
    return value


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One problem: a stable ``code``, what happened, where, how to fix it, and the numbers.

    ``ctx`` carries the values the message was made from (``value``, ``min``, ``max``,
    ``unit``, ``allowed``, ``effective`` ...) so a program can act on them without parsing
    the message; ``ctx.params`` names the design parameters involved, as dotted paths.
    ``related`` are the places in the design of those parameters (file, line and JSON pointer)
    when the diagnostic itself points elsewhere: an error the garment program reports points at
    the program's line, and ``related`` at the design values that led there.
    """

    code: str
    severity: Severity
    message: str
    location: Location = field(default_factory=Location)
    hint: str | None = None
    ctx: Mapping[str, Any] = field(default_factory=dict)
    related: tuple[Location, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "ctx", _freeze(dict(self.ctx)))
        object.__setattr__(self, "related", tuple(self.related))
        _check_severity(self.code, self.severity)

    def __reduce__(self):
        # the frozen ctx (mapping proxies) cannot be pickled; rebuild from its plain copy, so
        # that diagnostics can come back from worker processes
        return (type(self), (self.code, self.severity, self.message, self.location, self.hint, _thaw(self.ctx),
                             self.related))

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    def with_file(self, file: str | None) -> "Diagnostic":
        return replace(self, location=replace(self.location, file=file))

    def to_dict(self) -> dict[str, Any]:
        """Plain data (str, numbers, lists, dicts, None): the form ``--diagnostics json`` writes."""
        return self.to_json()

    def to_json(self) -> dict[str, Any]:
        return {
            "code": self.code,
            "severity": self.severity.value,
            "message": self.message,
            "location": self.location.to_json(),
            "hint": self.hint,
            "ctx": _thaw(self.ctx),
            "related": [loc.to_json() for loc in self.related],
        }

    def sort_key(self) -> tuple:
        loc = self.location
        return (
            loc.file or "",
            loc.line if loc.line is not None else 1 << 30,
            loc.column if loc.column is not None else 0,
            loc.pointer or "",
            self.severity.rank,
            self.code,
        )


def _check_severity(code: str, severity: Severity) -> None:
    """A registered code has one severity, the registry's, wherever it is emitted: a tool or an
    agent that reads ``d2gc explain`` or docs/codes.md must be able to rely on it."""
    from d2gc.diagnostics.codes import registry

    entry = registry().get(code)
    if entry is not None and entry.severity is not severity:
        raise ValueError(f"diagnostic code {code!r} is registered as {entry.severity.value}, "
                         f"not {severity.value}")


def make(
    code: str,
    message: str,
    location: Location | None = None,
    *,
    hint: str | None = None,
    **ctx: Any,
) -> Diagnostic:
    """Build a diagnostic for a registered code, with the code's severity and default hint."""
    from d2gc.diagnostics.codes import lookup

    entry = lookup(code)
    return Diagnostic(
        code=code,
        severity=entry.severity,
        message=message,
        location=location or Location(),
        hint=hint if hint is not None else entry.default_hint,
        ctx=ctx,
    )


def has_errors(diagnostics: Iterable[Diagnostic]) -> bool:
    return any(d.is_error for d in diagnostics)


def sorted_diagnostics(diagnostics: Iterable[Diagnostic]) -> list[Diagnostic]:
    """Source order, so that a reader meets problems as they meet the file."""
    return sorted(diagnostics, key=Diagnostic.sort_key)


def headline(diagnostics: Iterable[Diagnostic]) -> Diagnostic | None:
    """The one problem to show first: the earliest of the most severe."""
    ranked = sorted(diagnostics, key=lambda d: (d.severity.rank, d.sort_key()))
    return ranked[0] if ranked else None


class DiagnosticError(Exception):
    """An exception that carries diagnostics. No stage of d2gc raises it (every stage returns its
    diagnostics beside its result); ``bench/fuzz_parsers.py`` tolerates it from the parsers."""

    def __init__(self, diagnostics: Iterable[Diagnostic]):
        self.diagnostics = list(diagnostics)
        first = headline(self.diagnostics)
        super().__init__(first.message if first else "failed")
