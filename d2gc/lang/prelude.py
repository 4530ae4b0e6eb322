"""What a garment program may name without defining it, as the language sees it.

* ``design.<group>.<parameter>``: the design parameters. GarmentCode's hyphenated groups
  (``flare-skirt``) are written with ``_`` in programs (``design.flare_skirt.suns``):
  :func:`design_path` gives the parameter table's path for either spelling.
* The built-in functions: each is declared by a :class:`Signature`, what the checker types a
  call with. The implementations live in :mod:`d2gc.runtime.builtins`, one registry whose
  entries are signatures with an implementation; whoever checks a program passes that table
  to :func:`d2gc.lang.check.check_modules`, so the checker never depends on the evaluator.

A signature's types are written as strings: ``length angle ratio count bool text point vec3
pair edge panel interface component rotation any``, ``num`` (length, angle, ratio or count),
``edges`` (an edge or a list of edges, flattened), ``placeable`` (panel or component) and
``[T]`` a list of T. Its result is a type, ``none``, or a rule over the argument types:

* ``=1``: the type of the first argument;
* ``=join``: the type of the first argument, except that unit-less numbers join (all counts
  give a count, a ratio among them a ratio): ``min``, ``max``, ``clamp``;
* ``=blend``: the type of the first argument, except that unit-less numbers give a ratio (a
  blend of counts is not a count): ``lerp``;
* ``=elem``: the element type of the first argument, a list.

Contexts: ``pure`` may be called anywhere (functions, panels, components); ``panel`` only in a
panel body (it acts on the panel being built: outline, interfaces, pivots); ``component`` only
in a component body (placement, stitching, labels); ``builder`` in either body.
"""

from __future__ import annotations

from dataclasses import dataclass

from d2gc.inputs.params import PROGRAM_SPELLINGS, program_spelling

CONTEXTS = ("pure", "panel", "component", "builder")
#: how the checker may bound a call's result (loops need a provable bound): ``least``, the
#: smallest bound among the arguments; ``items``, the number of items of a list literal argument
BOUND_RULES = ("least", "items")


@dataclass(frozen=True)
class Signature:
    """A built-in function as the checker sees it."""

    name: str
    params: tuple[tuple[str, str, bool], ...]  # (name, type, has default)
    result: str
    context: str = "pure"
    varargs: str | None = None  # type of extra positional arguments
    doc: str = ""
    bound: str | None = None  # one of BOUND_RULES
    diverges: bool = False  # the call never returns (fail): a body may end with it instead of `return`

    def __post_init__(self) -> None:
        if self.context not in CONTEXTS:
            raise ValueError(f"built-in {self.name}: context {self.context!r} is not one of {CONTEXTS}")
        if self.bound is not None and self.bound not in BOUND_RULES:
            raise ValueError(f"built-in {self.name}: bound {self.bound!r} is not one of {BOUND_RULES}")

    @property
    def min_args(self) -> int:
        return sum(1 for _, _, has_default in self.params if not has_default)


def parse_param(spec: str) -> tuple[str, str, bool]:
    """``"name: type"`` or ``"name: type = default"`` -> (name, type, has default)."""
    name, rest = spec.split(":", 1)
    has_default = "=" in rest
    return name.strip(), rest.split("=")[0].strip(), has_default


#: GarmentCode's hyphenated group names written with underscores (flare-skirt -> flare_skirt)
DESIGN_ALIASES: dict[str, str] = {written: path for written, path in PROGRAM_SPELLINGS.items() if written != path}


def design_path(prefix: str, name: str) -> str:
    """The parameter table's path of ``name`` read from the design group ``prefix``."""
    # The prefix may already be a real hyphenated group (flare-skirt): normalise the whole path.
    path = f"{prefix}.{name}" if prefix else name
    return DESIGN_ALIASES.get(program_spelling(path), path)
