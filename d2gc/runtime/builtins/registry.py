"""The one registry of the garment language's built-in functions.

Each entry is a :class:`~d2gc.lang.prelude.Signature` (parameter names and types, the result,
the context it may be called in: what the checker types calls with) together with the
implementation the evaluator calls. Adding a built-in is adding one ``@builtin(...)`` row in
one of the modules of this package; nothing else dispatches on names. The type strings and
result rules are described in :mod:`d2gc.lang.prelude`.

An implementation is called with a call context first (where it was called, what is being
built) and then the arguments. It raises :class:`BuiltinError` for values it cannot use,
:class:`BuiltinLimit` for a value that would grow past a limit, and :class:`ProgramFailure` for
``fail(message)``; the evaluator turns them into diagnostics.

A row's ``cost`` is what the call costs in evaluation steps beyond the size of its arguments
(which the evaluator charges for every call: docs/language.md, "Limits"): a number, or a
function of the arguments for work that grows with them (curve fits, splits of a curve into many
pieces). It is charged before the call, so a call that would run past the step limit never starts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from d2gc.lang.prelude import Signature, parse_param


class BuiltinError(Exception):
    """A run-time failure of a built-in with values it cannot use (becomes eval-error)."""


class BuiltinLimit(BuiltinError):
    """A value a built-in would make is larger than the language allows (becomes eval-size-limit)."""

    def __init__(self, message: str, limit: int):
        super().__init__(message)
        self.limit = limit


class ProgramFailure(Exception):
    """fail(message) was called."""


Cost = int | Callable[..., int]


@dataclass(frozen=True)
class Builtin(Signature):
    """A built-in function: its signature and its implementation."""

    impl: Callable[..., Any] = field(kw_only=True)
    cost: Cost = field(default=0, kw_only=True)

    def extra_steps(self, args, kwargs) -> int:
        """The steps this call costs beyond the size of its arguments."""
        cost = self.cost
        if isinstance(cost, int):
            return cost
        try:
            return int(cost(*args, **kwargs))
        except (TypeError, ValueError, AttributeError):
            return 0  # arguments the implementation itself will refuse


REGISTRY: dict[str, Builtin] = {}

# Costs in evaluation steps (a step is about 5 µs of evaluation on the reference machine; the costs
# are what the built-ins take there, rounded up a few times over):
#: a curve fit (BFGS, bisection on the arc length): about 0.2-0.6 ms
FIT_STEPS = 400
#: a cut into an edge or a corner (Newton on the curve): about 0.5-0.7 ms
CUT_STEPS = 400
#: the sleeve cap's least-curvature solve: a few ms
CAP_STEPS = 2_000
#: each piece of a curve split by length (an inverse arc length): about 0.1-0.4 ms
CURVE_PIECE_STEPS = 100
#: each interface entry a stitch matches (fractions, and a split where they differ)
STITCH_ENTRY_STEPS = 50


def split_steps(e, fractions, *rest) -> int:
    return CURVE_PIECE_STEPS * len(fractions) if e.curvature is not None else 0


def split_at_steps(e, *rest) -> int:
    return 2 * CURVE_PIECE_STEPS if e.curvature is not None else 0


def stitch_steps(a, b) -> int:
    # matching may split an edge for every entry, and each split recomputes the fractions of all
    n = len(a.entries) + len(b.entries)
    return STITCH_ENTRY_STEPS * n + n * n // 32


def builtin(name: str, params: list[str], result: str, context: str = "pure", varargs: str | None = None,
            doc: str = "", bound: str | None = None, diverges: bool = False, cost: Cost = 0):
    """Register the decorated function as the built-in ``name``; a name is registered once."""
    def register(fn):
        if name in REGISTRY:
            raise ValueError(f"the built-in {name!r} is registered twice")
        REGISTRY[name] = Builtin(name, tuple(parse_param(s) for s in params), result, context, varargs, doc,
                                 bound, diverges, impl=fn, cost=cost)
        return fn
    return register
