"""A repair round answered by the projector moves the failing parameters off their current
options (answering its first prediction again would leave the design as it was)."""

import pytest

from d2gc.agents.repair_loop import current_labels, error_feedback, repair_text
from d2gc.agents.vocabulary import nearest_label, vocabulary
from d2gc.inputs.params import defaults


def test_current_labels_reads_back_what_repair_text_listed():
    vocab = vocabulary()
    values = {**defaults(), "meta.bottom": "Pants", "pants.length": 0.2, "pants.cuff.type": "CuffBand"}
    text = repair_text([{"code": "eval-failed", "params": ["pants.length"]}], values,
                       ["pants.length", "pants.cuff.type"], vocab)
    assert current_labels(text) == {"pants.length": nearest_label("pants.length", 0.2).name,
                                    "pants.cuff.type": nearest_label("pants.cuff.type", "CuffBand").name}


def test_a_message_that_is_no_repair_request_lists_nothing():
    assert current_labels("Garment description:\nshorts\n\nQuestions:\n- pants.length: ...") == {}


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


def test_shorts_with_a_cuff_too_long_for_them_are_repaired_by_the_projector(projector_backend):
    from d2gc.agents.flow import Brief, Session
    from d2gc.agents.repair_loop import compile_values, repair

    text = "Could you draft shorts featuring straight leg shape, sits low rise plus legs: relaxed?"
    vocab = vocabulary()
    values = {**projector_backend._values(text), "pants.length": 0.2, "pants.cuff.type": "CuffBandSkirt"}
    failed = compile_values(values)
    assert not failed.ok
    assert "pants.length" in {p for item in error_feedback(failed.diagnostics) for p in item["params"]}

    outcome = repair(Session(projector_backend), Brief(text), values, vocab, max_model_rounds=2)
    assert outcome.ok
    assert outcome.model_rounds >= 1
    assert outcome.values["pants.length"] != 0.2 or outcome.values["pants.cuff.type"] is None
