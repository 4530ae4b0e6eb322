"""The training loop's batching, padding and answer-only loss, on stand-in examples (no model)."""

import random

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from d2gc.agents.lora.tune import answer_loss, batches, collate  # noqa: E402


class Examples:
    """Token rows of given lengths; the last two tokens of each are its answer."""

    def __init__(self, lengths):
        self.rows = [(np.arange(1, n + 1, dtype=np.int32), np.arange(n) >= n - 2) for n in lengths]
        self.prefetched = []

    def __len__(self):
        return len(self.rows)

    def __getitem__(self, n):
        return self.rows[n]

    def prefetch(self, rows):
        self.prefetched += rows


def test_batches_keep_within_the_token_budget_and_cover_every_example_once_an_epoch():
    lengths = [random.Random(n).randrange(5, 60) for n in range(64)]
    examples = Examples(lengths)
    stream = batches(examples, 120, random.Random(0), draw=64)
    seen = []
    while len(seen) < 64:
        rows = next(stream)
        assert max(lengths[n] for n in rows) * len(rows) <= 120 or len(rows) == 1
        seen += rows
    assert sorted(seen) == list(range(64))
    assert sorted(examples.prefetched) == list(range(64))  # tokenised a draw at a time


def test_collate_pads_and_marks_only_the_answers():
    examples = Examples([4, 6])
    ids, mask, answer = collate(examples, [0, 1], pad=0, device="cpu")
    assert ids.tolist() == [[1, 2, 3, 4, 0, 0], [1, 2, 3, 4, 5, 6]]
    assert mask.tolist() == [[1, 1, 1, 1, 0, 0], [1] * 6]
    assert answer.tolist() == [[False, False, True, True, False, False], [False] * 4 + [True, True]]


class Network(torch.nn.Module):
    """Embeddings as hidden states: each position's logits say which token it is."""

    def __init__(self, vocab=8):
        super().__init__()
        self.embed = torch.nn.Embedding(vocab, vocab)
        self.lm_head = torch.nn.Identity()
        self.model = self

    def forward(self, input_ids, attention_mask):
        return type("Out", (), {"last_hidden_state": self.embed(input_ids)})()


def test_the_loss_is_taken_on_the_answer_tokens_alone():
    network = Network()
    ids = torch.tensor([[1, 2, 3, 4]])
    answer = torch.tensor([[False, False, False, True]])
    loss = answer_loss(network, ids, torch.ones_like(ids), answer)
    expected = torch.nn.functional.cross_entropy(network.embed(torch.tensor([3])), torch.tensor([4]))
    torch.testing.assert_close(loss, expected)  # token 4 predicted from position 3, nothing else
    loss.backward()
    touched = network.embed.weight.grad.abs().sum(1) > 0
    assert touched.tolist() == [False, False, False, True, False, False, False, False]
