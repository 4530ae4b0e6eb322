"""The ``projector`` backend: the trained projector answers the question flow, offline.

For each question of a request's answer schema it gives the label nearest to the value the
projector predicts for the garment description
(:attr:`~d2gc.agents.backends.base.Request.description`), so it runs wherever a backend does
(``d2gc design --backend projector``).
The projector reads the description once per request; the precise values themselves are
:func:`design_values` (what the label answers round to is the vocabulary's value).

In a repair round (the request carries the failing parameters' current values,
:attr:`~d2gc.agents.backends.base.Request.current_values`) answering the same prediction again
would change nothing, so the projector decodes again with each of them kept off the option its
value is now and answers its next most likely one, coherent with the rest of the garment.

Options: ``weights`` (a projector safetensors file; default: the shipped one).
"""

from __future__ import annotations

import json
from typing import Any, Mapping

from d2gc.agents.backends.base import BackendError, Reply, Request, Usage
from d2gc.inputs.params import Value

MODEL_NAME = "d2gc-projector"


def _projector(weights: str | None):
    try:
        from d2gc.agents.projector.infer import ProjectorUnavailable, load
    except ImportError as exc:  # torch or tokenizers missing
        raise BackendError("agent-backend-unavailable", f"the projector needs torch and tokenizers: {exc}",
                           "pip install 'd2gc[agents]'") from exc
    try:
        return load(weights)
    except ProjectorUnavailable as exc:
        raise BackendError("agent-backend-unavailable", str(exc), "pip install 'd2gc[agents]'") from exc


def design_values(text: str, weights: str | None = None) -> dict[str, Value]:
    """All 122 design values the projector gives for a description."""
    return _projector(weights).values(text)


def values_from_answers(text: str, answers: Mapping[str, str], body=None, weights: str | None = None) -> dict[str, Value]:
    """Label answers (``{path: label}``, from any backend's question flow) -> precise values."""
    return _projector(weights).values_from_answers(text, answers, body)


def current_options(request: Request, asked: Mapping[str, Any]) -> dict[str, str]:
    """``{path: label name}``: the option each asked parameter of a repair request's current
    values is at now ({} for any other request); a value no label offers has none to leave."""
    from d2gc.agents.vocabulary import nearest_label

    options = {}
    for path, value in (request.current_values or {}).items():
        if path not in asked:
            continue
        try:
            options[path] = nearest_label(path, value).name
        except KeyError:
            continue
    return options


class ProjectorBackend:
    name = "projector"
    accepts_images = False

    def __init__(self, weights: str | None = None):
        self.weights = weights
        self._last: tuple[str, dict] | None = None

    def _values(self, text: str) -> dict:
        if self._last is None or self._last[0] != text:
            self._last = (text, design_values(text, self.weights))
        return self._last[1]

    def complete(self, request: Request) -> Reply:
        from d2gc.agents.vocabulary import nearest_label

        properties = (request.schema or {}).get("properties", {})
        text = request.description or ""
        avoid = current_options(request, properties)
        values = _projector(self.weights).values_avoiding(text, avoid) if avoid else self._values(text)
        answers: dict[str, Any] = {}
        for path in properties:
            try:
                answers[path] = nearest_label(path, values[path]).name if path in values else "unsure"
            except KeyError:  # the value has no label (an option no label offers)
                answers[path] = "unsure"
            if avoid.get(path) == answers[path]:  # no other option fits: keep it
                answers[path] = "unsure"
        reply = json.dumps(answers, ensure_ascii=False)
        return Reply(reply, answers, Usage(0, len(answers)), MODEL_NAME)


def projector_backend(options: Mapping[str, Any]) -> ProjectorBackend:
    weights = options.get("weights")
    if weights is not None and not isinstance(weights, str):
        raise BackendError("agent-backend-unavailable", "the projector's 'weights' option is a file path",
                           "pass weights=PATH to a projector .safetensors file")
    backend = ProjectorBackend(weights)
    _projector(weights)  # fail here, not at the first question, when it cannot load
    return backend
