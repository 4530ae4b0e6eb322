"""A repair round answered by the projector moves the failing parameters off their current
options (answering its first prediction again would leave the design as it was)."""

import pytest

from d2gc.agents.backends.base import Message, Request
from d2gc.agents.questions import answer_schema
from d2gc.agents.repair_loop import error_feedback
from d2gc.agents.vocabulary import nearest_label, vocabulary

SHORTS = "Could you draft shorts featuring straight leg shape, sits low rise plus legs: relaxed?"
REPAIRED = ["pants.length", "pants.cuff.type"]


def _question(text: str, paths, current_values=None) -> Request:
    """A request whose words list no current options: only ``current_values`` can say them."""
    return Request((Message("user", f"Garment description:\n{text}\n\nQuestions: ..."),),
                   answer_schema(paths, vocabulary()), "repair1", description=text, current_values=current_values)


@pytest.fixture(scope="module")
def projector_backend():
    pytest.importorskip("torch")
    pytest.importorskip("tokenizers")
    from d2gc.agents.backends import get_backend
    from d2gc.agents.backends.base import BackendError

    try:
        return get_backend("projector", {})
    except BackendError as exc:
        pytest.skip(str(exc))


def test_the_current_values_move_the_answers_off_the_current_options(projector_backend):
    predicted = projector_backend._values(SHORTS)
    current = {p: predicted[p] for p in REPAIRED}
    now = {p: nearest_label(p, current[p]).name for p in REPAIRED}
    asked = projector_backend.complete(_question(SHORTS, REPAIRED)).value
    assert asked == now  # no current values: the prediction's own options

    repaired = projector_backend.complete(_question(SHORTS, REPAIRED, current)).value
    for path in REPAIRED:
        assert repaired[path] != now[path]
        assert repaired[path] in vocabulary()[path].names


def test_current_values_of_parameters_not_asked_change_nothing(projector_backend):
    predicted = projector_backend._values(SHORTS)
    elsewhere = {"pants.cuff.type": predicted["pants.cuff.type"]}
    asked = projector_backend.complete(_question(SHORTS, ["pants.length"], elsewhere)).value
    assert asked == {"pants.length": nearest_label("pants.length", predicted["pants.length"]).name}


def test_shorts_with_a_cuff_too_long_for_them_are_repaired_by_the_projector(projector_backend):
    from d2gc.agents.flow import Brief, Session
    from d2gc.agents.repair_loop import compile_values, repair

    vocab = vocabulary()
    values = {**projector_backend._values(SHORTS), "pants.length": 0.2, "pants.cuff.type": "CuffBandSkirt"}
    failed = compile_values(values)
    assert not failed.ok
    assert "pants.length" in {p for item in error_feedback(failed.diagnostics) for p in item["params"]}

    session = Session(projector_backend)
    outcome = repair(session, Brief(SHORTS), values, vocab, max_model_rounds=2)
    assert outcome.ok
    assert outcome.model_rounds >= 1
    assert outcome.values["pants.length"] != 0.2 or outcome.values["pants.cuff.type"] is None
    first = next(r for r in session.transcript.exchanges() if r["step"] == "repair1")
    assert first["request"]["current_values"]["pants.length"] == 0.2
    assert first["reply"]["value"]["pants.length"] not in (nearest_label("pants.length", 0.2).name, "unsure")
