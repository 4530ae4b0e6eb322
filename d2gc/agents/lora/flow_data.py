"""The LoRA model's training pairs: the question flow's own requests, answered by the design.

A pair of the projector's data set (:mod:`d2gc.agents.projector.dataset`: a description of a
sampled design, the parameters it mentions, the design's body) becomes the requests
:func:`d2gc.agents.flow.run_flow` makes for that description, each with the answers the design
implies: the flow is run with :class:`DesignAnswers`, a backend that answers every question with
the label nearest to the design's value on its body when the description mentions the parameter
(the garment triple always), and ``unsure`` when it does not -- the flow's own contract ("answer
unsure when the description does not tell"), so an unmentioned parameter keeps its default at run
time instead of a guess. The later stages therefore ask what a perfect model's answers open, with
the same "Already settled" context, in the very prompt format the local backend decodes.

Each :class:`Example` is one request: its messages, its questions, and the reply text the
constrained decoder writes for those answers (compact JSON in the schema's order,
:func:`reply_text`). The loss is taken on the answers' characters only (:func:`answer_spans`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from d2gc.agents.backends.base import Message, Reply, Request
from d2gc.agents.data import sampling
from d2gc.agents.data.parallel import map_jobs
from d2gc.agents.flow import Brief, Session, run_flow
from d2gc.agents.vocabulary import ParamVocabulary
from d2gc.inputs.labels import UNSURE
from d2gc.inputs.params import PARAMS, Value


@dataclass(frozen=True)
class Example:
    """One request of the flow for one description, and the answers its design implies."""

    messages: tuple[Message, ...]
    paths: tuple[str, ...]
    answers: Mapping[str, str]
    design: int
    body: int
    step: str

    @property
    def reply(self) -> str:
        return reply_text(self.answers, self.paths)


def reply_text(answers: Mapping[str, str], paths: Sequence[str]) -> str:
    """The reply as the schema-constrained decoder writes it: compact JSON, the schema's order."""
    return json.dumps({path: answers[path] for path in paths}, separators=(",", ":"))


def answer_spans(answers: Mapping[str, str], paths: Sequence[str]) -> list[tuple[int, int]]:
    """The character spans of :func:`reply_text` the model chooses: each answer and its closing
    quote (where a label ends is a choice when another label extends it: ``long``, ``long-sleeve``)."""
    spans, offset = [], 1  # past "{"
    for path in paths:
        offset += len(json.dumps(path)) + 1  # the key and the colon
        value = json.dumps(answers[path])
        spans.append((offset + 1, offset + len(value)))  # past the opening quote, through the closing one
        offset += len(value) + 1  # the value and the comma (or the closing brace)
    return spans


def label_of(entry: ParamVocabulary, value: Value) -> str:
    """The name of the label whose value is ``value``, else the nearest number's (selects and
    bools always have their own label)."""
    for label in entry.labels:
        if label.value == value and type(label.value) is type(value):
            return label.name
    numbers = [label for label in entry.labels if _is_number(label.value)]
    if _is_number(value) and numbers:
        return min(numbers, key=lambda label: abs(float(label.value) - float(value))).name
    for label in entry.labels:
        if label.value == value:
            return label.name
    return UNSURE


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class DesignAnswers:
    """A backend that answers as the design does: its labels for the mentioned parameters,
    ``unsure`` for the rest; it keeps the requests it was asked."""

    name = "design-answers"
    accepts_images = False

    def __init__(self, values: Mapping[str, Value], mentioned: frozenset[str], vocab: Mapping[str, ParamVocabulary]):
        self.values, self.mentioned, self.vocab = values, mentioned, vocab
        self.asked: list[tuple[Request, dict[str, str]]] = []

    def answer(self, path: str) -> str:
        if path not in self.mentioned:
            return UNSURE
        return label_of(self.vocab[path], self.values[path])

    def complete(self, request: Request) -> Reply:
        answers = {path: self.answer(path) for path in request.schema["required"]}
        self.asked.append((request, answers))
        return Reply(reply_text(answers, list(answers)), answers, model=self.name)


def flow_examples(text: str, values: Mapping[str, Value], mentioned: frozenset[str],
                  vocab: Mapping[str, ParamVocabulary], design: int = -1, body: int = -1) -> list[Example]:
    """The flow's requests for ``text`` and the answers ``values`` imply, one example each."""
    oracle = DesignAnswers(values, mentioned, vocab)
    run_flow(Session(oracle), Brief(text), vocab)
    return [Example(tuple(request.messages), tuple(answers), answers, design, body, f"stage{n + 1}")
            for n, (request, answers) in enumerate(oracle.asked)]


_STATE: dict = {}


def _init(seed: int) -> None:
    from d2gc.agents.vocabulary import vocabulary

    _STATE["seed"] = seed
    _STATE["vocab"] = [vocabulary(body) for body in sampling.body_pool(seed)]


def _job(job: tuple[str, int, int, tuple[str, ...]]) -> list[Example]:
    text, index, body, mentioned = job
    values = sampling.design_values(_STATE["seed"], index)
    return flow_examples(text, values, frozenset(mentioned), _STATE["vocab"][body], index, body)


def examples_from_pairs(pairs, seed: int, workers: int = 1) -> list[Example]:
    """The examples of a split's pairs (:class:`d2gc.agents.projector.dataset.Pairs`) of ``seed``."""
    paths = [p.path for p in PARAMS]
    jobs = [(text, int(index), int(body), tuple(p for p, on in zip(paths, row) if on))
            for text, index, body, row in zip(pairs.texts, pairs.design, pairs.body, pairs.mentioned)]
    chunks = map_jobs(_job, jobs, workers, _init, (seed,), chunksize=64)
    return [example for chunk in chunks for example in chunk]


def answered_fraction(examples: Sequence[Example]) -> float:
    """The share of answers that are labels rather than ``unsure``."""
    answers = [a for e in examples for a in e.answers.values()]
    return float(np.mean([a != UNSURE for a in answers])) if answers else 0.0
