"""The repair loop: compile the design, give the model the compiler's diagnostics, then repair.

1. The design is compiled with the public API (:func:`d2gc.compile`).
2. While it has errors, at most :data:`MAX_MODEL_ROUNDS` times: the errors go back to the model
   as JSON -- code, message, hint, the JSON pointer into the design, the parameters involved
   and the compiler's verified suggestions (``{param, value, from}``: values that were compiled
   and build) -- with the questions of the parameters they name; its new labels are applied.
   The request carries those parameters' values as data too
   (:attr:`~d2gc.agents.backends.base.Request.current_values`), for a backend that answers
   from its own prediction rather than from the words.
3. Then d2gc's own verified suggestions are applied, deterministically: for each error in
   order, its first suggestion (and the pair value it carries), until the design builds or no
   suggestion is left.
4. Last, if it still does not build: the parameters the remaining errors name go back to their
   defaults, kept only when the design then builds (the transcript's ``defaults`` step lists
   them), so a design that can be made to build is never handed back broken.

Only labels (step 2) and compiled values (step 3) ever become values; the model's words are
never run.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

from d2gc.agents.flow import Brief, Session, ask_questions
from d2gc.agents.vocabulary import ParamVocabulary, active_parameters, nearest_label
from d2gc.diagnostics import Diagnostic
from d2gc.inputs.design import nest
from d2gc.inputs.labels import UNSURE
from d2gc.inputs.params import BY_PATH, PARAMS, Value, defaults

MAX_MODEL_ROUNDS = 2
MAX_VERIFIED_ROUNDS = 4  # each applies one suggestion per error; a design rarely needs more than two
ALWAYS_WRITTEN = ("meta.upper", "meta.wb", "meta.bottom")


def design_document(values: Mapping[str, Value], keep: Sequence[str] = ()) -> dict:
    """The plain design document of ``values``: the garment switches, the paths in ``keep``,
    and every value the garment reads that differs from its default, in the parameter table's
    order (a value the garment does not read changes nothing, so it is left out)."""
    kept = set(ALWAYS_WRITTEN) | set(keep)
    read = set(active_parameters(values))
    leaves = {p.path: values[p.path] for p in PARAMS
              if p.path in kept or (p.path in read and not _same_value(values[p.path], p.default))}
    return {"design": nest(leaves)}


def own_sections(body=None, allowance=None) -> dict:
    """The ``body:`` and ``allowance:`` sections a design document carries beside its values, as
    they were given: the body's measurements less those it estimated (estimated again, the same,
    when the file is read) and the allowances named; none for None."""
    sections: dict = {}
    if body is not None:
        sections["body"] = {name: value for name, value in body.to_gc()["body"].items() if name not in body.estimated}
    if allowance is not None:
        sections["allowance"] = allowance.to_data()
    return sections


def _same_value(a: Any, b: Any) -> bool:
    return a == b and (type(a) is type(b) or not isinstance(a, bool) and not isinstance(b, bool))


def compile_values(values: Mapping[str, Value], body=None):
    """:func:`d2gc.compile` of the values' design document on ``body`` (default: the mean body)."""
    import d2gc

    return d2gc.compile(design_document(values), body=body)


# --- what the model is told -------------------------------------------------------------------------

def suggestions_of(diagnostic: Diagnostic) -> list[dict]:
    """The diagnostic's verified suggestions as ``[{param, value, from, with?}]``, whichever shape
    its ``ctx.suggestions`` has (a list of such items, or a ``{param: value}`` mapping)."""
    raw = diagnostic.ctx.get("suggestions")
    given = diagnostic.ctx.get("parameters") if isinstance(diagnostic.ctx.get("parameters"), Mapping) else {}
    if isinstance(raw, Mapping):
        raw = [{"param": p, "value": v, "from": given.get(p)} for p, v in raw.items()]
    if not isinstance(raw, (list, tuple)):
        return []
    return [_plain(s) for s in raw if isinstance(s, Mapping) and s.get("param") in BY_PATH and "value" in s]


def _plain(value: Any) -> Any:
    """Read-only mappings and tuples (frozen diagnostics) as plain dicts and lists."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def params_of(diagnostic: Diagnostic) -> list[str]:
    """The design parameters a diagnostic involves (``ctx.params``, ``ctx.param``, suggestions)."""
    ctx = diagnostic.ctx
    named: list[str] = []
    for candidate in (ctx.get("params"), ctx.get("parameters"), [ctx.get("param")],
                      [s["param"] for s in suggestions_of(diagnostic)]):
        if isinstance(candidate, (list, tuple, Mapping)):
            named += [p for p in candidate if isinstance(p, str) and p in BY_PATH]
    return list(dict.fromkeys(named))


def pointer_of(diagnostic: Diagnostic) -> str | None:
    if diagnostic.location.pointer:
        return diagnostic.location.pointer
    return next((r.pointer for r in diagnostic.related if r.pointer), None)


def error_feedback(diagnostics: Sequence[Diagnostic]) -> list[dict]:
    """The errors as the model reads them."""
    return [{"code": d.code, "message": d.message, "hint": d.hint, "pointer": pointer_of(d),
             "params": params_of(d), "suggestions": suggestions_of(d)} for d in diagnostics if d.is_error]


def repair_text(feedback: list[dict], values: Mapping[str, Value], paths: Sequence[str],
                vocab: Mapping[str, ParamVocabulary]) -> str:
    current = "\n".join(f"- {path}: {_current_label(path, values[path], vocab)}" for path in paths)
    return ("The design made from your answers does not build. The compiler reports (JSON):\n" +
            json.dumps(feedback, indent=1, ensure_ascii=False, sort_keys=True, default=str) +
            "\n\nThe parameters involved are now:\n" + current +
            "\n\nChoose new options for them so that the garment still matches the description and builds; "
            f"answer \"{UNSURE}\" to keep a parameter as it is.")


def _current_label(path: str, value: Value, vocab) -> str:
    try:
        label = nearest_label(path, value) if path in vocab else None
    except KeyError:
        label = None
    return f"{value!r}" + (f" (nearest option: {label.name})" if label else "")


# --- the loop -----------------------------------------------------------------------------------------

@dataclass
class RepairOutcome:
    """The repaired values, the last compile's result, the model rounds spent and the verified
    suggestions applied (``{param, value, from}``)."""

    values: dict[str, Value]
    result: Any
    model_rounds: int = 0
    applied: list[dict] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return bool(self.result.ok)


def repair(session: Session, brief: Brief, values: Mapping[str, Value], vocab: Mapping[str, ParamVocabulary],
           body=None, *, max_model_rounds: int = MAX_MODEL_ROUNDS, rounds_done: int = 0,
           compile: Callable[[Mapping[str, Value]], Any] | None = None) -> RepairOutcome:
    """Compile ``values`` and repair them (see the module). ``rounds_done``: model rounds this
    session spent already (they count against ``max_model_rounds``)."""
    build = compile or (lambda v: compile_values(v, body))
    outcome = RepairOutcome(dict(values), build(values), rounds_done)
    _record(session, "compile", outcome)
    while not outcome.ok and outcome.model_rounds < max_model_rounds:
        if not _model_round(session, brief, outcome, vocab, build):
            break
    _apply_verified(session, outcome, build)
    _reset_named(session, outcome, build)
    return outcome


def _model_round(session: Session, brief: Brief, outcome: RepairOutcome, vocab, build) -> bool:
    feedback = error_feedback(outcome.result.diagnostics)
    paths = list(dict.fromkeys(p for item in feedback for p in item["params"] if p in vocab))
    if not paths:
        return False
    outcome.model_rounds += 1
    step = f"repair{outcome.model_rounds}"
    context = repair_text(feedback, outcome.values, paths, vocab)
    current = {p: outcome.values[p] for p in paths}
    asked = ask_questions(session, brief, paths, vocab, step, context, current_values=current)
    changes = {p: vocab[p].label(label).value for p, label in asked.valid.items() if label != UNSURE}
    outcome.values.update(changes)
    outcome.result = build(outcome.values)
    _record(session, step, outcome, feedback=feedback, changes=changes)
    return True


def _apply_verified(session: Session, outcome: RepairOutcome, build) -> None:
    for index in range(MAX_VERIFIED_ROUNDS):
        if outcome.ok:
            return
        changes = verified_changes(outcome.result.diagnostics)
        fresh = {p: v for p, v in changes.items() if not _same_value(outcome.values[p], v)}
        if not fresh:
            return
        outcome.applied += [{"param": p, "value": v, "from": outcome.values[p]} for p, v in fresh.items()]
        outcome.values.update(fresh)
        outcome.result = build(outcome.values)
        _record(session, f"verified{index + 1}", outcome, changes=fresh)


def _reset_named(session: Session, outcome: RepairOutcome, build) -> None:
    if outcome.ok:
        return
    base = defaults()
    named = (p for d in outcome.result.diagnostics if d.is_error for p in params_of(d))
    fresh = {p: base[p] for p in dict.fromkeys(named)
             if p in BY_PATH and p not in ALWAYS_WRITTEN and not _same_value(outcome.values[p], base[p])}
    if not fresh:
        return
    result = build({**outcome.values, **fresh})
    if not result.ok:
        return
    outcome.applied += [{"param": p, "value": v, "from": outcome.values[p]} for p, v in fresh.items()]
    outcome.values.update(fresh)
    outcome.result = result
    _record(session, "defaults", outcome, changes=fresh)


def verified_changes(diagnostics: Sequence[Diagnostic]) -> dict[str, Value]:
    """The first suggestion of each error (with the values it needs alongside), errors in order;
    a parameter two errors disagree on keeps the first error's value."""
    changes: dict[str, Value] = {}
    for diagnostic in diagnostics:
        if not diagnostic.is_error:
            continue
        suggestions = suggestions_of(diagnostic)
        if not suggestions:
            continue
        first = suggestions[0]
        for item in [first, *[w for w in first.get("with") or () if isinstance(w, Mapping)]]:
            if item.get("param") in BY_PATH:
                changes.setdefault(item["param"], item["value"])
    return changes


def _record(session: Session, step: str, outcome: RepairOutcome, **extra: Any) -> None:
    diagnostics = [d.to_dict() for d in outcome.result.diagnostics if d.is_error]
    session.transcript.event(step, ok=outcome.ok, errors=diagnostics, **extra)
