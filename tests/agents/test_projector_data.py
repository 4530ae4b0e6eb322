"""The projector's training data: sampling, compiling, describing, quantising, scoring."""

from __future__ import annotations

import random

import numpy as np
import pytest

from d2gc.agents.data import describe, sampling
from d2gc.agents.projector import metrics, tokens
from d2gc.agents.vocabulary import nearest_label, vocabulary
from d2gc.inputs.params import PARAMS, Kind


@pytest.fixture(scope="module")
def bodies():
    return sampling.body_pool(0)


@pytest.fixture(scope="module")
def valid(bodies):
    return list(sampling.samples(0, range(30), bodies))


def test_designs_are_a_function_of_seed_and_index():
    assert sampling.design_values(0, 7) == sampling.design_values(0, 7)
    assert sampling.design_values(0, 7) != sampling.design_values(1, 7)
    values = sampling.design_values(3, 11)
    for param in PARAMS:
        value = values[param.path]
        if param.is_select or param.kind is Kind.BOOL:
            assert value in param.allowed
        else:
            assert param.low <= value <= param.high


def test_body_pool_is_reproducible_and_varied(bodies):
    again = sampling.body_pool(0)
    assert [dict(b.measurements) for b in bodies] == [dict(b.measurements) for b in again]
    assert len({round(b["height"], 2) for b in bodies}) > 10


def test_kept_designs_compile_and_know_what_they_read(valid, bodies):
    import d2gc
    from d2gc.inputs.design import Design

    assert 5 < len(valid) < 30  # some of the 30 fail to build, some build
    for found in valid[:5]:
        assert {"meta.upper", "meta.wb", "meta.bottom"} <= found.active
        document = Design(found.values, frozenset(found.values)).to_plain()
        assert d2gc.compile(document, bodies[found.body], repair=False).ok


def test_failing_designs_are_left_out(bodies):
    kept = {s.index for s in sampling.samples(0, range(30), bodies)}
    skipped = [i for i in range(30) if i not in kept]
    assert skipped
    assert sampling.compiles(sampling.design_values(0, skipped[0]), bodies[
        random.Random(f"projector-body:0:{skipped[0]}").randrange(len(bodies))]) is None


@pytest.mark.parametrize("param", PARAMS, ids=lambda p: p.path)
def test_tokens_round_trip_at_the_corners(param):
    corners = list(param.allowed) if param.is_select or param.kind is Kind.BOOL else [param.low, param.high, param.default]
    for value in corners:
        token = tokens.encode(param, value)
        assert 0 <= token < tokens.size(param) <= tokens.VOCAB
        back = tokens.decode(param, token)
        if param.kind is Kind.FLOAT:
            assert abs(back - value) <= (param.high - param.low) / tokens.FLOAT_LEVELS / 2 + 1e-9
        else:
            assert back == value


def _labeller(found, bodies):
    body = bodies[found.body]
    return lambda path: nearest_label(path, found.values[path], body)


def test_descriptions_name_the_garment_and_are_reproducible(valid, bodies):
    for found in valid:
        active = [p.path for p in PARAMS if p.path in found.active]
        one = describe.describe(found.values, active, _labeller(found, bodies), random.Random(1))
        two = describe.describe(found.values, active, _labeller(found, bodies), random.Random(1))
        assert one == two
        assert {"meta.upper", "meta.wb", "meta.bottom"} <= one.mentioned
        assert one.mentioned <= set(found.active) | {"left.enable_asym"}
        assert one.frame in describe.TRAIN_FRAMES
        words = one.text.lower()
        if found.values["meta.bottom"] == "Pants":
            assert any(w in words for w in ("trousers", "pants", "shorts", "slacks", "capris"))
        if found.values["meta.wb"] is not None:
            assert "waist" in words


def test_held_out_frames_are_not_training_frames(valid, bodies):
    assert not set(describe.HELD_OUT_FRAMES) & set(describe.TRAIN_FRAMES)
    found = valid[0]
    active = [p.path for p in PARAMS if p.path in found.active]
    text = describe.describe(found.values, active, _labeller(found, bodies), random.Random(2),
                             describe.HELD_OUT_FRAMES)
    assert text.frame in describe.HELD_OUT_FRAMES


def test_a_mentioned_number_is_said_through_its_label(valid, bodies):
    for found in valid:
        active = [p.path for p in PARAMS if p.path in found.active]
        label = _labeller(found, bodies)
        said = describe.describe(found.values, active, label, random.Random(5))
        for path in said.mentioned - {"meta.upper", "meta.wb", "meta.bottom"}:
            words = label(path).text.split(",")[0].lower().removeprefix("a ").removeprefix("an ")
            if path in describe.NOUNS and describe.NOUNS[path] in said.text:
                assert words.split()[0] in said.text.lower()


def test_perfect_predictions_score_one(valid, bodies):
    vocabularies = [vocabulary(b) for b in bodies]
    targets = np.array([tokens.encode_design(f.values) for f in valid])
    active = np.array([[p.path in f.active for p in PARAMS] for f in valid])
    body = np.array([f.body for f in valid])
    figures = metrics.evaluate(targets, targets, active, active, body, vocabularies)
    assert all(entry["rate"] == 1.0 for entry in figures["overall"].values())
    wrong = targets.copy()
    wrong[:, metrics.TYPE_INDEX[0]] = (wrong[:, metrics.TYPE_INDEX[0]] + 1) % 3
    assert metrics.evaluate(wrong, targets, active, active, body, vocabularies)["overall"]["type"]["rate"] == 0.0


def test_within_one_label_step_uses_the_labels_around_the_value():
    from d2gc.inputs.params import BY_PATH

    param = BY_PATH["sleeve.length"]  # labels 0.1 0.25 0.5 0.7 1.0 1.15
    marks = metrics.label_values(vocabulary(), param)
    assert metrics.label_step(marks, 0.6, param) == pytest.approx(0.2)
    assert metrics.label_step(marks, 0.05, param) == pytest.approx(0.15)
    assert metrics.label_step(marks, 1.15, param) == pytest.approx(0.15)
