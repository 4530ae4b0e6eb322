"""The LoRA model's training pairs: the flow's own requests, answered as the described design
implies (no model needed)."""

import json
import random

import numpy as np
import pytest

from d2gc.agents.backends.base import Reply
from d2gc.agents.data import describe as describing
from d2gc.agents.data import sampling
from d2gc.agents.flow import Brief, Session, run_flow
from d2gc.agents.lora import flow_data
from d2gc.agents.lora.base_model import BaseModelError, join_gguf, split_gguf
from d2gc.agents.vocabulary import nearest_label, switches, vocabulary
from d2gc.inputs.labels import UNSURE


@pytest.fixture(scope="module")
def described():
    """A few valid designs, each with its body's vocabulary and a description."""
    bodies = sampling.body_pool(0)
    out = []
    for found in sampling.samples(0, range(12), bodies):
        body = bodies[found.body]
        vocab = vocabulary(body)
        rng = random.Random(f"test:{found.index}")

        def label(path, values=found.values, body=body):
            return nearest_label(path, values[path], body)

        text = describing.describe(found.values, sorted(found.active), label, rng, describing.HELD_OUT_FRAMES)
        out.append((found, vocab, text))
        if len(out) == 4:
            break
    assert out, "no valid design among the first ones"
    return out


def test_the_reply_is_compact_json_in_the_questions_order_and_the_spans_are_its_answers():
    answers = {"meta.upper": "fitted-bodice", "sleeve.length": "unsure", "skirt.length": "knee"}
    paths = ["sleeve.length", "meta.upper", "skirt.length"]
    text = flow_data.reply_text(answers, paths)
    assert json.loads(text) == answers and list(json.loads(text)) == paths
    assert " " not in text  # the constrained decoder writes no whitespace
    assert [text[start:end] for start, end in flow_data.answer_spans(answers, paths)] == \
        ['unsure"', 'fitted-bodice"', 'knee"']


def test_each_example_is_one_request_of_the_flow_with_valid_answers(described):
    for found, vocab, text in described:
        examples = flow_data.flow_examples(text.text, found.values, text.mentioned, vocab, found.index, found.body)
        assert examples[0].paths == switches()  # stage 1 asks the switches
        assert [e.step for e in examples] == [f"stage{n + 1}" for n in range(len(examples))]
        asked = [p for e in examples for p in e.paths]
        assert len(asked) == len(set(asked))  # no question is asked twice
        for example in examples:
            assert set(example.answers) == set(example.paths)
            for path, answer in example.answers.items():
                assert answer == UNSURE or answer in vocab[path].names
                if path not in text.mentioned:
                    assert answer == UNSURE
            assert example.design == found.index and example.body == found.body


def test_the_garment_answers_are_the_designs_labels(described):
    for found, vocab, text in described:
        first = flow_data.flow_examples(text.text, found.values, text.mentioned, vocab)[0]
        for path in ("meta.upper", "meta.wb", "meta.bottom"):
            assert vocab[path].label(first.answers[path]).value == found.values[path]


def test_the_examples_prompts_are_what_the_flow_sends_for_those_answers(described):
    """Replaying the examples' answers through the flow asks exactly the examples' requests."""
    found, vocab, text = described[0]
    examples = flow_data.flow_examples(text.text, found.values, text.mentioned, vocab)

    class Replay:
        name, accepts_images = "replay", False

        def __init__(self):
            self.requests = []

        def complete(self, request):
            self.requests.append(request)
            answers = examples[len(self.requests) - 1].answers
            return Reply(json.dumps(answers), answers)

    replay = Replay()
    run_flow(Session(replay), Brief(text.text), vocab)
    assert [r.messages for r in replay.requests] == [e.messages for e in examples]
    assert [tuple(r.schema["required"]) for r in replay.requests] == [e.paths for e in examples]
    assert text.text.split()[0] in examples[0].messages[1].content


def test_a_number_takes_the_nearest_label_and_a_select_its_own():
    vocab = vocabulary()
    entry = vocab["skirt.length"]
    first, second = entry.labels[0], entry.labels[1]
    between = float(first.value) + 0.3 * (float(second.value) - float(first.value))
    assert flow_data.label_of(entry, between) == first.name
    assert flow_data.label_of(vocab["meta.bottom"], "PencilSkirt") == nearest_label("meta.bottom", "PencilSkirt").name
    assert flow_data.label_of(vocab["meta.bottom"], None) == nearest_label("meta.bottom", None).name


def test_the_pairs_of_a_design_file_give_examples_of_their_designs():
    from d2gc.agents.projector import dataset
    from d2gc.inputs.params import PARAMS

    bodies = sampling.body_pool(0)
    found = list(sampling.samples(0, range(1, 30), bodies))[:3]
    designs = {"seed": 0, "start": 0, "tried": 30, "index": np.array([f.index for f in found]),
               "body": np.array([f.body for f in found]),
               "active": np.array([[p.path in f.active for p in PARAMS] for f in found])}
    pairs = dataset.build(designs, "train", per_design=2)
    examples = flow_data.examples_from_pairs(pairs, 0)
    assert {e.design for e in examples} == {f.index for f in found}
    assert all(e.messages[1].content.startswith("Garment description:") for e in examples)
    assert 0 < flow_data.answered_fraction(examples) < 1


def test_a_split_gguf_joins_back_and_a_wrong_part_is_refused(tmp_path):
    source = tmp_path / "model.gguf"
    source.write_bytes(bytes(range(256)) * 41)
    parts = split_gguf(source, 3, tmp_path / "parts")
    assert len(parts) == 3 and all(p.stat().st_size > 0 for p in parts)
    joined = join_gguf(parts, tmp_path)
    assert joined.read_bytes() == source.read_bytes()
    with pytest.raises(BaseModelError, match="manifest"):
        join_gguf([parts[1], parts[0], parts[2]], tmp_path)
    parts[2].write_bytes(parts[2].read_bytes()[:-1])
    with pytest.raises(BaseModelError, match="truncated"):
        join_gguf(parts, tmp_path)
    with pytest.raises(BaseModelError, match="not found"):
        join_gguf([tmp_path / "absent.part0"], tmp_path)


def test_local_lora_without_an_adapter_is_a_diagnostic(tmp_path, monkeypatch):
    from d2gc.agents.backends import get_backend
    from d2gc.agents.backends.base import BackendError

    with pytest.raises(BackendError) as caught:
        get_backend("local-lora", {"adapter": str(tmp_path)})
    assert caught.value.code == "agent-backend-unavailable"
    assert "adapter_model.safetensors" in caught.value.message and "lora.tune" in caught.value.hint
    monkeypatch.setenv("D2GC_LORA_ADAPTER", str(tmp_path / "elsewhere"))
    with pytest.raises(BackendError) as caught:
        get_backend("local-lora", {})
    assert str(tmp_path / "elsewhere") in caught.value.message  # the environment names the folder
