"""A stand-in tokenizer for driving llguidance's matcher in tests without a model (tests/ is on
sys.path: conftest.py's folder)."""

from __future__ import annotations


class ByteTokenizer:
    """One token per byte plus an end token: enough to drive the matcher without a model."""

    eos_token_id = 256
    bos_token_id = None
    tokens = [bytes([i]) for i in range(256)] + [b"<eos>"]
    special_token_ids = [256]

    def __call__(self, text):
        return list(text.encode() if isinstance(text, str) else text)
