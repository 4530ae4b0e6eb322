"""The question flow: a garment description becomes answers, answers become design values.

Stage 1 asks the switches (which garment, asymmetry, sleeves, strapless, collar piece, cuffs);
each later stage asks the parameters the garment chosen so far reads and that were not asked
yet (the rules say which: :func:`d2gc.agents.vocabulary.active_parameters`), until none is left.
Every answer must be one of its question's labels or ``unsure``; missing and invalid answers are
asked again, at most twice. What is still unanswered after that, and every ``unsure``, keeps
the parameter's default -- never a random value -- and the result's diagnostics say so.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from d2gc.agents.backends.base import Backend, BackendError, Image, Message, Reply, Request
from d2gc.agents.questions import Checked, answer_schema, check_answers, questionnaire
from d2gc.agents.transcript import Transcript
from d2gc.agents.vocabulary import ParamVocabulary, active_parameters, nearest_label, switches
from d2gc.diagnostics import Diagnostic, Location, make
from d2gc.inputs.design import Design
from d2gc.inputs.labels import UNSURE
from d2gc.inputs.params import BY_PATH, Value, defaults
from d2gc.inputs.value_checks import spelled

MAX_REASKS = 2  # rounds of re-asking missing or invalid answers, per stage
MAX_STAGES = 5  # stage 1 (switches) and the detail stages a garment can open in turn
TOKENS_PER_ANSWER = 24

SYSTEM_PROMPT = """You are the design-understanding assistant of a sewing-pattern compiler.
You read a garment description (and any pictures) and answer multiple-choice questions about
the garment, one per design parameter. Answer every question with exactly one of the option
names listed under it; answer "unsure" when the description and pictures do not tell.
Reply with one JSON object mapping each question id to the option name, nothing else."""


@dataclass(frozen=True)
class Brief:
    """What the designer gave: words and pictures."""

    text: str
    images: tuple[Image, ...] = ()

    @property
    def words(self) -> str:
        """The description on one line: it never runs into the questions that follow it."""
        return " ".join(self.text.split())

    def user_message(self, body: str) -> Message:
        return Message("user", f"Garment description:\n{self.words}\n\n{body}", self.images)


@dataclass
class Session:
    """One conversation's settings: the backend, the seed, and the transcript it fills."""

    backend: Backend
    transcript: Transcript = field(default_factory=Transcript)
    seed: int | None = None
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def ask(self, step: str, messages: Sequence[Message], paths: Sequence[str],
            vocab: Mapping[str, ParamVocabulary], schema_name: str, *, description: str | None = None,
            current_values: Mapping[str, Value] | None = None) -> Reply:
        request = Request(tuple(_for_backend(messages, self.backend)), answer_schema(paths, vocab), schema_name,
                          seed=self.seed, max_tokens=64 + TOKENS_PER_ANSWER * len(paths), temperature=0.0,
                          description=description, current_values=current_values)
        try:
            reply = self.backend.complete(request)
        except BackendError as error:
            self.transcript.exchange(step, request, error=error)
            raise
        self.transcript.exchange(step, request, reply)
        return reply


def _for_backend(messages: Sequence[Message], backend: Backend) -> list[Message]:
    """The messages as sent: a backend that takes no images gets the words alone."""
    if getattr(backend, "accepts_images", False):
        return list(messages)
    return [Message(m.role, m.content) for m in messages]


def parse_reply(reply: Reply) -> Any:
    """The reply's JSON value: the backend's parsed value, else the last JSON object in the text."""
    if reply.value is not None:
        return reply.value
    text = reply.text.strip()
    try:
        return json.loads(text)
    except ValueError:
        pass
    for match in reversed(list(re.finditer(r"\{", text))):
        try:
            return json.JSONDecoder().raw_decode(text[match.start():])[0]
        except ValueError:
            continue
    return None


@dataclass(frozen=True)
class Asked:
    """The outcome of asking one set of questions: valid answers, what stayed unanswered, and
    how many re-asks it took."""

    valid: Mapping[str, str]
    unanswered: Mapping[str, str]
    reasks: int


def ask_questions(session: Session, brief: Brief, paths: Sequence[str], vocab: Mapping[str, ParamVocabulary],
                  step: str, context: str = "", current_values: Mapping[str, Value] | None = None) -> Asked:
    """Ask ``paths`` and re-ask what is missing or invalid, at most :data:`MAX_REASKS` times.
    ``current_values``: a repair's failing parameters as they are now, sent with every request
    (:attr:`~d2gc.agents.backends.base.Request.current_values`)."""
    body = (context + "\n\n" if context else "") + "Questions:\n" + questionnaire(paths, vocab)
    messages = [Message("system", SYSTEM_PROMPT), brief.user_message(body)]
    valid: dict[str, str] = {}
    pending, reasks = list(paths), 0
    while True:
        reply = session.ask(step if not reasks else f"{step}.reask{reasks}", messages, pending, vocab, step,
                            description=brief.words, current_values=current_values)
        checked = _checked(session, reply, pending, vocab, step)
        valid.update(checked.valid)
        pending = [p for p in pending if p in checked.problems]
        if not pending or reasks == MAX_REASKS:
            return Asked(valid, dict(checked.problems), reasks)
        reasks += 1
        session.transcript.event(f"{step}.invalid", problems=dict(checked.problems))
        messages = [*messages, Message("assistant", reply.text), Message("user", reask_text(checked, vocab))]


def _checked(session: Session, reply: Reply, paths: Sequence[str], vocab, step: str) -> Checked:
    value = parse_reply(reply)
    if not isinstance(value, Mapping):
        session.diagnostics.append(make("agent-reply-not-json", f"{step}: the reply is not a JSON object",
                                        Location(), step=step, reply=reply.text[:200]))
    checked = check_answers(value, paths, vocab)
    if checked.problems:
        listed = "; ".join(f"{path}: {problem}" for path, problem in checked.problems.items())
        session.diagnostics.append(make(
            "agent-answer-invalid", f"{step}: {len(checked.problems)} of {len(paths)} answers missing or invalid "
            f"({_shortened(listed)})", Location(pointer=_pointer(next(iter(checked.problems)))),
            params=list(checked.problems), problems=dict(checked.problems), step=step))
    return checked


def _shortened(text: str, limit: int = 300) -> str:
    return text if len(text) <= limit else text[:limit - 3] + "..."


def reask_text(checked: Checked, vocab: Mapping[str, ParamVocabulary]) -> str:
    problems = "\n".join(f"- {path}: {problem}" for path, problem in checked.problems.items())
    return ("These answers were missing or not one of the options:\n" + problems +
            "\n\nAnswer only these questions, each with one of its option names (or \"unsure\"):\n" +
            questionnaire(list(checked.problems), vocab))


def _pointer(path: str) -> str:
    return "/design/" + path.replace(".", "/")


@dataclass(frozen=True)
class FlowResult:
    """The design values the answers make (all parameters), each asked parameter's label and
    where its value came from (``answer``, ``unsure``, ``default``: no valid answer; ``repair``:
    set by the repair loop), the stages' questions, and the re-asks spent."""

    values: Mapping[str, Value]
    labels: Mapping[str, str]
    sources: Mapping[str, str]
    stages: tuple[tuple[str, ...], ...]
    reasks: int
    diagnostics: tuple[Diagnostic, ...]

    @property
    def design(self) -> Design:
        return Design(self.values, frozenset(p for p, s in self.sources.items() if s == "answer"))

    @property
    def defaulted(self) -> tuple[str, ...]:
        return tuple(p for p, s in self.sources.items() if s != "answer")


def run_flow(session: Session, brief: Brief, vocab: Mapping[str, ParamVocabulary]) -> FlowResult:
    """Stage by stage, ask what the garment chosen so far reads; see the module."""
    return _stages(session, brief, vocab, defaults(), {}, {}, [], 0, list(switches()))


def continue_flow(session: Session, brief: Brief, vocab: Mapping[str, ParamVocabulary], earlier: FlowResult,
                  values: Mapping[str, Value]) -> FlowResult:
    """Ask what ``values`` (the earlier answers as the repair loop left them: it may have chosen
    another garment) read that no stage asked yet; the labels of values the repair changed are
    their labels now."""
    labels, sources = dict(earlier.labels), dict(earlier.sources)
    for path in labels:
        if values[path] != earlier.values[path] or type(values[path]) is not type(earlier.values[path]):
            labels[path], sources[path] = nearest_label(path, values[path]).name, "repair"
    asked = {p for stage in earlier.stages for p in stage}
    paths = [p for p in active_parameters(Design(values)) if p not in asked]
    return _stages(session, brief, vocab, dict(values), labels, sources, list(earlier.stages), earlier.reasks, paths)


def _stages(session: Session, brief: Brief, vocab, values: dict, labels: dict, sources: dict,
            stages: list, reasks: int, paths: list[str]) -> FlowResult:
    first = len(stages)
    while paths and len(stages) - first < MAX_STAGES:
        step = f"stage{len(stages) + 1}"
        asked = ask_questions(session, brief, paths, vocab, step, known_so_far(labels, vocab))
        reasks += asked.reasks
        for path in paths:
            _settle(path, asked, vocab, values, labels, sources)
        _report_defaults(session, step, paths, sources)
        stages.append(tuple(paths))
        done = {p for stage in stages for p in stage}
        paths = [p for p in active_parameters(Design(values)) if p not in done]
    session.transcript.event("answers", labels=labels, sources=sources)
    return FlowResult(values, labels, sources, tuple(stages), reasks, tuple(session.diagnostics))


def _settle(path: str, asked: Asked, vocab, values, labels, sources) -> None:
    label = asked.valid.get(path)
    if label is not None and label != UNSURE:
        values[path] = vocab[path].label(label).value
        labels[path], sources[path] = label, "answer"
        return
    labels[path], sources[path] = UNSURE, "unsure" if label == UNSURE else "default"


def _report_defaults(session: Session, step: str, paths: Sequence[str], sources: Mapping[str, str]) -> None:
    """One note per stage: which parameters keep their defaults, and why."""
    reasons = {p: "unsure" if sources[p] == "unsure" else "no-valid-answer" for p in paths if sources[p] != "answer"}
    if not reasons:
        return
    listed = ", ".join(f"{p} = {spelled(BY_PATH[p].default)}" for p in reasons)
    session.diagnostics.append(make(
        "agent-answer-defaulted", f"{step}: {len(reasons)} parameters keep their defaults ({_shortened(listed)})",
        Location(pointer=_pointer(next(iter(reasons)))), params=list(reasons), reasons=reasons,
        values={p: BY_PATH[p].default for p in reasons}, step=step))


def known_so_far(labels: Mapping[str, str], vocab: Mapping[str, ParamVocabulary]) -> str:
    """What earlier stages settled, for the model to stay consistent with."""
    if not labels:
        return ""
    lines = [f"- {path}: {label}" + (f" ({vocab[path].label(label).text})" if label != UNSURE else "")
             for path, label in labels.items()]
    return "Already settled about this garment:\n" + "\n".join(lines)
