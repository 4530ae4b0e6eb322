"""Which design parameters a text or a diagnostic names: the one place that knows how a
parameter may be written (its dotted path, or with ``_`` for ``-`` as garment programs spell
``flare-skirt``)."""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any, Iterable

from d2gc.diagnostics import Diagnostic
from d2gc.inputs.params import BY_PATH, PROGRAM_SPELLINGS

# a parameter as a text may name it: its path, or its path as a program spells it
_FORMS = {**{path: path for path in BY_PATH},
          **{written: path for written, path in PROGRAM_SPELLINGS.items() if path in BY_PATH}}
_MENTION = re.compile(r"(?<![\w.-])(?:design\.)?(" + "|".join(
    re.escape(form) for form in sorted(_FORMS, key=len, reverse=True)) + r")(?![\w-])")


def parameter_path(written: str) -> str | None:
    """A parameter's path as a program may write it (``flare_skirt.skirt_many_panels.n_panels``)."""
    return _FORMS.get(written)


def _first_parts(forms: Iterable[str]) -> tuple[str, ...]:
    """The first part of every form and its dot, but those holding another (``flare-skirt.``
    holds ``skirt.``): a text without any of them names no parameter."""
    firsts = {form.split(".", 1)[0] + "." for form in forms}
    return tuple(sorted(f for f in firsts if not any(other != f and other in f for other in firsts)))


_FIRSTS = _first_parts(_FORMS)


def _mentions(text: str) -> list[str]:
    if "." not in text or not any(first in text for first in _FIRSTS):  # most texts: no search
        return []
    return [_FORMS[m.group(1)] for m in _MENTION.finditer(text)]


# ctx keys whose values are candidates for a misspelt name, not parameters involved
_NOT_INVOLVED = frozenset({"candidates"})


def _ctx_strings(value: Any) -> Iterable[str]:
    if isinstance(value, str):
        yield value
    elif isinstance(value, Mapping):
        for key, inner in value.items():
            if key in _NOT_INVOLVED:
                continue
            yield str(key)
            yield from _ctx_strings(inner)
    elif isinstance(value, (list, tuple, set, frozenset)):
        for inner in value:
            if isinstance(inner, str):
                yield inner
            elif isinstance(inner, _CONTAINERS):  # numbers, the most of such lists, hold no text
                yield from _ctx_strings(inner)


_CONTAINERS = (Mapping, list, tuple, set, frozenset)


def named_parameters(diagnostic: Diagnostic) -> tuple[str, ...]:
    """The design parameters the diagnostic names, ctx first, then its message; no repeats."""
    found: list[str] = []
    for text in _ctx_strings(diagnostic.ctx):
        found += [_FORMS[text]] if text in _FORMS else _mentions(text)
    found += _mentions(diagnostic.message)
    pointer = diagnostic.location.pointer or ""
    if pointer.startswith("/design/"):
        dotted = pointer[len("/design/"):].removesuffix("/v").replace("/", ".")
        found += [dotted] if dotted in BY_PATH else []
    return tuple(dict.fromkeys(found))
