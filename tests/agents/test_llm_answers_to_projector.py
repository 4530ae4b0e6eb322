"""A language model's label answers made exact values by the projector (LLM answers -> Ψ): the
answered parameters stay within their labels, the garment is the one answered, and a backend
that does not ask for it keeps the labels' own values."""

from __future__ import annotations

import pytest

from d2gc.agents.backends.scripted import ScriptedBackend
from d2gc.agents.designer import design_from_brief
from d2gc.agents.flow import Brief
from d2gc.agents.vocabulary import vocabulary

pytest.importorskip("torch")
pytest.importorskip("tokenizers")

VOCAB = vocabulary()
BRIEF = Brief("a knee-length pencil skirt with a high front slit and a wide waistband")
ANSWERS = {"meta.upper": "none", "meta.wb": "straight", "meta.bottom": "pencil-skirt",
           "pencil-skirt.length": "knee", "pencil-skirt.front_slit": "high"}


class LabelModel(ScriptedBackend):
    projector_refines = True


def _answering(cls):
    def respond(request):
        return {p: ANSWERS.get(p, "unsure") if ANSWERS.get(p, "unsure") in VOCAB[p].names else "unsure"
                for p in request.schema["properties"]}
    return cls([], respond)


@pytest.fixture(scope="module")
def projector():
    from d2gc.agents.projector.infer import ProjectorUnavailable, load

    try:
        return load()
    except ProjectorUnavailable as exc:
        pytest.skip(str(exc))


def test_the_answers_bound_the_projectors_exact_values(projector):
    run = design_from_brief(_answering(LabelModel), BRIEF)
    assert run.ok
    values = run.repair.values
    assert (values["meta.upper"], values["meta.wb"], values["meta.bottom"]) == (None, "StraightWB", "PencilSkirt")
    for path in ("pencil-skirt.length", "pencil-skirt.front_slit"):
        assert run.flow.sources[path] == "answer"
        marks = [float(label.value) for label in VOCAB[path].labels]
        chosen = float(VOCAB[path].label(run.flow.labels[path]).value)
        nearest = min(marks, key=lambda mark: abs(mark - float(values[path])))
        assert abs(nearest - chosen) < 1e-9  # still inside the answered label's share
    assert any(r.get("step") == "projector" for r in run.transcript.records)


def test_a_backend_that_does_not_ask_for_it_keeps_the_labels_values(projector):
    run = design_from_brief(_answering(ScriptedBackend), BRIEF)
    assert not any(r.get("step") == "projector" for r in run.transcript.records)
    for path, source in run.flow.sources.items():
        if source == "answer" and VOCAB[path].labels:
            assert run.flow.values[path] == VOCAB[path].label(run.flow.labels[path]).value
