"""From a brief to a checked design file: the question flow, then the repair loop.

:func:`design_from_brief` asks the model (:mod:`d2gc.agents.flow`), compiles and repairs the
design (:mod:`d2gc.agents.repair_loop`) and returns the design document, the compile's result
and the transcript of every exchange. :func:`design_yaml` gives the file's bytes: the same
brief, seed and replies give the same bytes.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from typing import Any

from d2gc.agents.backends.base import Backend
from d2gc.agents.flow import Brief, FlowResult, Session, continue_flow, run_flow
from d2gc.agents.repair_loop import MAX_MODEL_ROUNDS, RepairOutcome, design_document, repair
from d2gc.agents.transcript import Transcript
from d2gc.agents.vocabulary import active_parameters, vocabulary
from d2gc.diagnostics import Diagnostic
from d2gc.inputs import block_yaml


@dataclass(frozen=True)
class DesignRun:
    """A finished session: the design document, the flow's answers, the repair's outcome
    (its ``result`` is the last :class:`d2gc.Result`), the agent's own diagnostics (answers
    re-asked or defaulted) and the transcript."""

    document: dict
    flow: FlowResult
    repair: RepairOutcome
    diagnostics: tuple[Diagnostic, ...]
    transcript: Transcript

    @property
    def result(self) -> Any:
        return self.repair.result

    @property
    def ok(self) -> bool:
        return self.repair.ok


def design_from_brief(backend: Backend, brief: Brief, *, body=None, seed: int | None = None,
                      repair_rounds: int = MAX_MODEL_ROUNDS, transcript: Transcript | None = None) -> DesignRun:
    """Ask, compile, repair; when the repair chose another garment (a design that was empty,
    say), ask about the parts it opened and repair once more, within the same ``repair_rounds``.
    ``body`` (a :class:`d2gc.inputs.body.Body`, default the mean body) converts labels in cm and
    is the body the design is compiled on. A backend that cannot answer raises
    :class:`d2gc.agents.backends.base.BackendError` (the transcript keeps what was exchanged
    until then)."""
    session = Session(backend, transcript or Transcript(), seed)
    vocab = vocabulary(body)
    flow = _precise(session, brief, run_flow(session, brief, vocab), body)
    outcome = repair(session, brief, flow.values, vocab, body, max_model_rounds=repair_rounds)
    if _opened(flow, outcome.values):  # the repair chose another garment: ask about its parts, once
        flow = continue_flow(session, brief, vocab, flow, outcome.values)
        earlier = outcome
        outcome = repair(session, brief, flow.values, vocab, body, max_model_rounds=repair_rounds,
                         rounds_done=earlier.model_rounds)
        outcome.applied[:0] = earlier.applied
    document = design_document(outcome.values)
    return DesignRun(document, flow, outcome, tuple(session.diagnostics), session.transcript)


def _precise(session: Session, brief: Brief, flow: FlowResult, body) -> FlowResult:
    """A language model's label answers made exact values by the projector (the paper's
    pipeline: LLM answers -> Ψ): each answered parameter kept within its label's share of the
    range (selects and switches exactly), the rest read from the description. Only for a
    backend that says its answers gain from it (``projector_refines``) and where the projector
    is installed; otherwise the labels' own values stay."""
    if not getattr(session.backend, "projector_refines", False):
        return flow
    try:
        from d2gc.agents.projector.infer import ProjectorUnavailable, load
    except ImportError:  # torch or tokenizers missing
        return flow
    try:
        projector = load()
    except ProjectorUnavailable:
        return flow
    answers = {p: label for p, label in flow.labels.items() if flow.sources.get(p) == "answer"}
    values = projector.values_from_answers(brief.text, answers, body)
    changes = {p: v for p, v in values.items() if v != flow.values[p] or type(v) is not type(flow.values[p])}
    session.transcript.event("projector", changes=changes)
    return replace(flow, values=values)


def _opened(flow: FlowResult, values) -> bool:
    """Whether ``values`` read parameters that no stage of ``flow`` asked about."""
    asked = {p for stage in flow.stages for p in stage}
    return any(p not in asked for p in active_parameters(values))


def design_yaml(document: dict, header: str = "") -> bytes:
    """The design file: ``header`` as comment lines, then the document as YAML. A character YAML
    does not read in a file (a control character, a lone surrogate: a byte of a command line that
    is not UTF-8) is written escaped (``\\x1b``, ``\\udcff``), so that d2gc reads the file it wrote."""
    comments = "".join(f"# {_readable(line)}".rstrip() + "\n" for line in header.splitlines())
    return (comments + block_yaml.dump(document)).encode("utf-8")


#: a character YAML refuses in a stream (its printable set is tab, the line breaks, and these ranges)
_NOT_YAML = re.compile("[^\t\n\r\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _readable(line: str) -> str:
    return _NOT_YAML.sub(lambda found: found.group().encode("unicode_escape").decode("ascii"), line)
