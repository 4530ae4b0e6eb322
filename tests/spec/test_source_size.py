"""A text handed to the loader is refused above MAX_BYTES bytes of UTF-8, counted as the bytes it
would have (characters of one to four bytes), not as characters; a text too short to reach the
limit is not encoded to tell. A text holding a lone surrogate (which a str can, and no UTF-8
file can) is refused as not text, at its place, instead of stopping the YAML reader."""

from __future__ import annotations

import pytest

from d2gc.inputs import source
from d2gc.inputs.source import MAX_BYTES, load_text


def _codes(text: str) -> list[str]:
    _, problems = load_text(text, "big.yaml")
    return [p.code for p in problems]


@pytest.mark.parametrize("char, width", [("é", 2), ("€", 3), ("𝄞", 4)])
def test_the_limit_counts_utf8_bytes(char, width):
    fits = "#" + char * ((MAX_BYTES - 1) // width) + "\n" * ((MAX_BYTES - 1) % width)
    assert len(fits.encode("utf-8", "surrogatepass")) == MAX_BYTES
    assert "file-too-large" not in _codes(fits)
    assert _codes(fits + "\n") == ["file-too-large"]


def test_a_short_text_is_not_encoded_to_measure_it(monkeypatch):
    seen = []

    class Watched(str):
        def encode(self, *args, **kwargs):
            seen.append(args)
            return str.encode(self, *args, **kwargs)

    doc, problems = load_text(Watched("design:\n  meta:\n    bottom: Pants\n"), "d.yaml")
    assert problems == [] and doc.data["design"]["meta"]["bottom"] == "Pants"
    assert ("utf-8", "surrogatepass") not in seen
    assert source.MAX_BYTES == MAX_BYTES


@pytest.mark.parametrize("text, line, column", [("#\ud800\n", 1, 2), ("design:\n  meta:\n    upper: x\udfff\n", 3, 13),
                                                ('{"design": {"meta": "\udc80"}}', 1, 22)])
def test_a_lone_surrogate_is_reported_where_it_is(text, line, column):
    doc, problems = load_text(text, "api.yaml")
    assert doc is None and [p.code for p in problems] == ["file-not-text"]
    where = problems[0].location
    assert (where.file, where.line, where.column) == ("api.yaml", line, column)
    assert problems[0].ctx["character"] == [0xD800 <= ord(c) <= 0xDFFF for c in text].index(True)


def test_text_with_other_characters_beyond_ascii_is_read():
    doc, problems = load_text("design:\n  meta:\n    bottom: Pants  # jupe à plis, 裙子\n", "d.yaml")
    assert problems == [] and doc.data["design"]["meta"]["bottom"] == "Pants"


def test_a_surrogate_text_too_large_is_refused_for_its_size_first():
    assert _codes("#" + "\ud800" * (MAX_BYTES // 3 + 1)) == ["file-too-large"]
