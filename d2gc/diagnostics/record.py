"""The one diagnostic record every stage of d2gc reports with.

A diagnostic is data, not an exception: stages collect all problems they find in one
pass and hand them back next to their result, so that a person (or an LLM agent) gets
every problem in one round. The codes themselves live in :mod:`d2gc.diagnostics.codes`.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field, replace
from types import MappingProxyType
# collections.abc's, not typing's aliases: the same isinstance tests without typing's slow
# __instancecheck__ (every diagnostic made checks and freezes its context)
from collections.abc import Iterable, Mapping
from typing import Any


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


#: the values a ctx mostly holds, returned as they are without the (slower) abstract Mapping test
_PLAIN_LEAVES = frozenset((str, int, float, bool, type(None)))


def _freeze(value: Any) -> Any:
    if type(value) in _PLAIN_LEAVES:
        return value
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
    the message. Two of its entries have one shape for every code, checked here, because a
    repair loop (an agent, ``d2gc compile``'s search) acts on them: ``ctx.params``, the design
    parameters involved as dotted paths (:attr:`params`), and ``ctx.suggestions``, changes
    that repair the design as ``{param, value, from}`` items, nearest first (a pair that only
    repairs together adds ``with``: the other items) (:attr:`suggestions`). Close names for a
    misspelt one are ``ctx.candidates``. The JSON form always has both entries.
    ``related`` are the places in the design of those parameters (file, line and JSON pointer)
    when the diagnostic itself points elsewhere: an error the garment program reports points at
    the program's line, and ``related`` at the design values that led there; :attr:`pointer`
    is where to change the input either way.
    """

    code: str
    severity: Severity
    message: str
    location: Location = field(default_factory=Location)
    hint: str | None = None
    ctx: Mapping[str, Any] = field(default_factory=dict)
    related: tuple[Location, ...] = ()

    def __post_init__(self) -> None:
        ctx = dict(self.ctx)
        _check_repair_fields(self.code, ctx)
        object.__setattr__(self, "ctx", _freeze(ctx))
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

    @property
    def params(self) -> tuple[str, ...]:
        """The design parameters involved (``ctx.params``), as dotted paths; () when none is known."""
        return tuple(self.ctx.get("params", ()))

    @property
    def suggestions(self) -> tuple[Mapping[str, Any], ...]:
        """Changes that repair the design (``ctx.suggestions``): ``{param, value, from}``, nearest first."""
        return tuple(self.ctx.get("suggestions", ()))

    @property
    def pointer(self) -> str | None:
        """The JSON pointer of what to change in the input: the diagnostic's own, or, for one that
        points into a garment program, that of the first design value that led there."""
        if self.location.pointer is not None:
            return self.location.pointer
        return next((loc.pointer for loc in self.related if loc.pointer is not None), None)

    def with_file(self, file: str | None) -> "Diagnostic":
        return replace(self, location=replace(self.location, file=file))

    def to_dict(self) -> dict[str, Any]:
        """Plain data (str, numbers, lists, dicts, None): the form ``--diagnostics json`` writes."""
        return self.to_json()

    def to_json(self) -> dict[str, Any]:
        ctx = _thaw(self.ctx)
        return {
            "code": self.code,
            "severity": self.severity.value,
            "message": self.message,
            "location": self.location.to_json(),
            "pointer": self.pointer,
            "hint": self.hint,
            "ctx": {"params": ctx.pop("params", []), "suggestions": ctx.pop("suggestions", []), **ctx},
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


SUGGESTION_KEYS = ("param", "value", "from")


def _check_repair_fields(code: str, ctx: Mapping[str, Any]) -> None:
    """``ctx.params`` and ``ctx.suggestions`` have one shape whatever the code (see
    :class:`Diagnostic`): a producer that strays from it is a bug, found where it is made."""
    params = ctx.get("params", ())
    if isinstance(params, (str, Mapping)) or not all(isinstance(p, str) for p in params):
        raise ValueError(f"diagnostic {code!r}: ctx.params must be a list of dotted parameter paths, "
                         f"not {params!r}")
    suggestions = ctx.get("suggestions", ())
    if isinstance(suggestions, (str, Mapping)) or not all(_is_suggestion(s, pair=True) for s in suggestions):
        raise ValueError(f"diagnostic {code!r}: ctx.suggestions must be a list of {{param, value, from}} items "
                         f"(close names for a misspelt one go in ctx.candidates), not {suggestions!r}")


def _is_suggestion(item: Any, *, pair: bool) -> bool:
    if not isinstance(item, Mapping) or not isinstance(item.get("param"), str):
        return False
    extra = set(item) - set(SUGGESTION_KEYS)
    if not set(SUGGESTION_KEYS) <= set(item) or extra - ({"with"} if pair else set()):
        return False
    together = item.get("with", ())
    return not isinstance(together, (str, Mapping)) and all(_is_suggestion(t, pair=False) for t in together)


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
