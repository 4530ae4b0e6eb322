"""Questions, the strict answer schema and the label -> value map, all from the vocabulary.

A questionnaire is a list of parameter paths. Its schema is an object with one required
property per path whose value is one of that parameter's label names or ``unsure``
(OpenAI-strict: every property required, no others). Answers are checked against the same
lists, so whatever a backend does with the schema, only labels become values.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

from d2gc.agents.vocabulary import ParamVocabulary
from d2gc.inputs.labels import UNSURE

Vocabulary = Mapping[str, ParamVocabulary]


def answer_schema(paths: Sequence[str], vocab: Vocabulary) -> dict:
    """The strict JSON Schema of the answers to ``paths``: each an enum of labels plus ``unsure``."""
    return {
        "type": "object",
        "properties": {path: {"type": "string", "enum": [*vocab[path].names, UNSURE],
                              "description": vocab[path].question} for path in paths},
        "required": list(paths),
        "additionalProperties": False,
    }


def question_lines(path: str, vocab: Vocabulary) -> list[str]:
    """One question as the model reads it: the id, the question, each option with its words."""
    entry = vocab[path]
    options = [f"    {label.name}: {label.text}" for label in entry.labels]
    return [f"- {path}: {entry.question}", *options, f"    {UNSURE}: the description does not say"]


def questionnaire(paths: Sequence[str], vocab: Vocabulary) -> str:
    return "\n".join(line for path in paths for line in question_lines(path, vocab))


def label_map(vocab: Vocabulary) -> dict[str, dict[str, Any]]:
    """``{path: {label name: value}}`` for every parameter of the vocabulary."""
    return {path: {label.name: label.value for label in entry.labels} for path, entry in vocab.items()}


@dataclass(frozen=True)
class Checked:
    """Answers checked against a questionnaire: the valid ones (label names, ``unsure``
    included) and, for each question without a valid answer, why."""

    valid: Mapping[str, str]
    problems: Mapping[str, str]


def check_answers(reply: Any, paths: Sequence[str], vocab: Vocabulary) -> Checked:
    """Which of ``paths`` the reply (a parsed JSON value) answers with one of their labels."""
    answers = reply if isinstance(reply, Mapping) else {}
    valid: dict[str, str] = {}
    problems: dict[str, str] = {}
    for path in paths:
        if path not in answers:
            problems[path] = "missing"
            continue
        answer = answers[path]
        allowed = (*vocab[path].names, UNSURE)
        if isinstance(answer, str) and answer in allowed:
            valid[path] = answer
        else:
            problems[path] = f"{_shown(answer)} is not one of: {', '.join(allowed)}"
    return Checked(valid, problems)


def _shown(value: Any) -> str:
    text = repr(value) if not isinstance(value, str) else f'"{value}"'
    return text if len(text) <= 60 else text[:57] + "..."
