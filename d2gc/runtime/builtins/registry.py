"""The one registry of the garment language's built-in functions.

Each entry is a :class:`~d2gc.lang.prelude.Signature` (parameter names and types, the result,
the context it may be called in: what the checker types calls with) together with the
implementation the evaluator calls. Adding a built-in is adding one ``@builtin(...)`` row in
one of the modules of this package; nothing else dispatches on names. The type strings and
result rules are described in :mod:`d2gc.lang.prelude`.

An implementation is called with a call context first (where it was called, what is being
built) and then the arguments. It raises :class:`BuiltinError` for values it cannot use and
:class:`ProgramFailure` for ``fail(message)``; the evaluator turns both into diagnostics.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from d2gc.lang.prelude import Signature, parse_param


class BuiltinError(Exception):
    """A run-time failure of a built-in with values it cannot use (becomes eval-error)."""


class ProgramFailure(Exception):
    """fail(message) was called."""


@dataclass(frozen=True)
class Builtin(Signature):
    """A built-in function: its signature and its implementation."""

    impl: Callable[..., Any] = field(kw_only=True)


REGISTRY: dict[str, Builtin] = {}


def builtin(name: str, params: list[str], result: str, context: str = "pure", varargs: str | None = None,
            doc: str = "", bound: str | None = None, diverges: bool = False):
    """Register the decorated function as the built-in ``name``; a name is registered once."""
    def register(fn):
        if name in REGISTRY:
            raise ValueError(f"the built-in {name!r} is registered twice")
        REGISTRY[name] = Builtin(name, tuple(parse_param(s) for s in params), result, context, varargs, doc,
                                 bound, diverges, impl=fn)
        return fn
    return register
