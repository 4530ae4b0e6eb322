"""The one registry of diagnostic codes.

Every code d2gc can emit is declared exactly once, in one of the tables below, with its
default severity, a one-line title, the hint shown when a stage has no better one, and a
documented explanation (``d2gc explain CODE``). A test asserts that every code a stage
emits is registered here and documented, so the codes stay a stable contract for the
tools and LLM agents that read them.

Each pipeline stage keeps its codes in its own table module; ``TABLE_MODULES`` lists
them explicitly (a registry, not reflection), in pipeline order.
"""

from __future__ import annotations

import importlib
import re
from dataclasses import dataclass
from functools import lru_cache

from d2gc.diagnostics import Severity

TABLE_MODULES: tuple[str, ...] = (
    "d2gc.diagnostics.codes.input_codes",
    "d2gc.diagnostics.codes.design_codes",
    "d2gc.diagnostics.codes.body_codes",
    "d2gc.diagnostics.codes.pattern_codes",
    "d2gc.diagnostics.codes.lang_codes",
    "d2gc.diagnostics.codes.garment_codes",
    "d2gc.diagnostics.codes.sim_codes",
    "d2gc.diagnostics.codes.lint_codes",
    "d2gc.diagnostics.codes.agent_codes",
    "d2gc.diagnostics.codes.fit_codes",
)

_CODE_SHAPE = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)+$")


@dataclass(frozen=True, slots=True)
class Code:
    """A registered diagnostic code and its documentation."""

    code: str
    severity: Severity
    title: str
    explanation: str
    default_hint: str | None = None


def code(
    name: str, severity: str, title: str, explanation: str, hint: str | None = None
) -> Code:
    """Declare a code in a table module; used as ``CODES = (code(...), ...)``."""
    return Code(name, Severity(severity), title, " ".join(explanation.split()), hint)


@lru_cache(maxsize=1)
def registry() -> dict[str, Code]:
    table: dict[str, Code] = {}
    for module_name in TABLE_MODULES:
        for entry in importlib.import_module(module_name).CODES:
            if entry.code in table:
                raise RuntimeError(f"diagnostic code {entry.code!r} declared twice")
            if not _CODE_SHAPE.match(entry.code):
                raise RuntimeError(f"diagnostic code {entry.code!r} is not kebab-case")
            table[entry.code] = entry
    return table


def lookup(name: str) -> Code:
    try:
        return registry()[name]
    except KeyError:
        raise KeyError(f"unregistered diagnostic code {name!r}") from None


def explain(name: str) -> str | None:
    """The long explanation of a code as plain text, or None for an unknown code."""
    entry = registry().get(name)
    if entry is None:
        return None
    lines = [f"{entry.code} ({entry.severity.value}): {entry.title}", "", entry.explanation]
    if entry.default_hint:
        lines += ["", f"Usual fix: {entry.default_hint}"]
    return "\n".join(lines)


def reference_markdown() -> str:
    """docs/codes.md: every code with its severity, title, explanation and usual fix."""
    out = ["# Diagnostic codes", "",
           "Generated from the registry (`python -m d2gc.diagnostics.codes docs/codes.md`); `d2gc explain CODE` prints one.", "",
           "A code has one severity, the one given here, wherever it is emitted (validate, compile, drape, "
           "lint). Every diagnostic carries the same repair fields in its JSON (`schemas/diagnostics.schema.json`): "
           "`ctx.params`, the design parameters involved (dotted paths), `ctx.suggestions`, changes that repair the "
           "design as `{param, value, from}` items, nearest first (both lists, maybe empty), and `pointer`, the JSON "
           "pointer of what to change in the input; close names for a misspelt one are `ctx.candidates`. When "
           "`d2gc compile` reports one that points into a garment program (`library/*.d2g`), its `related` "
           "locations are the places of those parameters in the design file (line and column where the file gives the value, the "
           "JSON pointer always).", ""]
    for module_name in TABLE_MODULES:
        module = importlib.import_module(module_name)
        out += [f"## {(module.__doc__ or module_name).strip().splitlines()[0]}", ""]
        for entry in module.CODES:
            out += [f"### `{entry.code}` ({entry.severity.value})", "", f"**{entry.title}.** {entry.explanation}", ""]
            if entry.default_hint:
                out += [f"Usual fix: {entry.default_hint}", ""]
    return "\n".join(out)

