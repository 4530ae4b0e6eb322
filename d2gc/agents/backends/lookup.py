"""The lookup backend: answers the questionnaire by finding the labels' words in the description.

No model: for each question of the answer schema, the label whose name or words (the short
phrases of its text: "hoodie", "t-shirt", "knee") occur in the garment description (the
request's ``description``; the prompt's words are not read) wins, the
longest phrase first; a phrase right after "no", "not" or "without" (and an article) does not count. Where the
question is about a part ("sleeve", "skirt"), a phrase counts only where the nearest word for a part
is a word for that part ("long" in "a hoodie with long sleeves" is the sleeves'), when the
description names the part at all; the garment switches (``meta.*``) count a phrase only near
their part. A question no phrase answers gets ``unsure``.

It is the offline baseline the benchmark (``bench/agents_eval.py``) measures models against, and
a backend that runs anywhere, instantly; it reads no pictures.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Any, Mapping

from d2gc.agents.backends.base import Reply, Request, Usage
from d2gc.inputs.labels import LABELS, UNSURE

NEAR_WORDS = 4  # how many words apart a label's phrase and its part's word may be
MAX_PHRASE_WORDS = 3
NEGATIONS = ("no", "not", "without", "non")
ARTICLES = ("a", "an", "the", "any")
# the words for the part a parameter group describes
PART_WORDS: Mapping[str, str] = {
    "meta.upper": r"top|shirt|t-shirt|tee|blouse|tunic|sweatshirt|hoodie|bodice|dress|jacket|sweater|tank|camisole",
    "meta.wb": r"waist\w*", "meta.bottom": r"skirt|dress|pants|trousers|jeans|shorts|legs?|joggers|culottes",
    "sleeve": r"sleeves?|sleeved|arms?|cuffs?", "left": r"sleeves?|sleeved|arms?|shoulders?",
    "collar": r"neck\w*|collar|hood\w*|lapel|turtleneck",
    "shirt": r"top|shirt|t-shirt|tee|blouse|tunic|sweatshirt|hoodie|bodice|dress",
    "waistband": r"waist\w*", "skirt": r"skirt|dress|hem", "flare-skirt": r"skirt|dress|hem",
    "pencil-skirt": r"skirt|dress|hem", "levels-skirt": r"skirt|dress|tiers?", "godet-skirt": r"skirt|dress|godets?",
    "pants": r"pants|trousers|jeans|shorts|legs?|joggers|culottes|cuffs?",
}
GENERIC = {"none", "regular", "usual", "medium", "neutral", "middle", "half", "even"}


def _phrases(name: str, text: str) -> list[str]:
    found = [] if name in GENERIC else [name.replace("-", " ")]
    for piece in re.split(r"[,()]|\bor\b|:", text.lower()):
        words = [w for w in piece.split() if w not in ("a", "an", "the", "about", "cm") and not w[0].isdigit()]
        if 0 < len(words) <= MAX_PHRASE_WORDS and " ".join(words) not in GENERIC:
            found.append(" ".join(words))
    return list(dict.fromkeys(found))


def _words(text: str) -> list[str]:
    return re.findall(r"[a-z0-9]+", text.lower().replace("-", " "))


def _occurrences(phrase: list[str], words: list[str]) -> list[int]:
    n = len(phrase)
    return [i for i in range(len(words) - n + 1) if words[i:i + n] == phrase and not _negated(words, i)]


def _negated(words: list[str], i: int) -> bool:
    """"no hood", "without a hood", "not the sleeves"."""
    before = [w for w in words[max(0, i - 2):i] if w not in ARTICLES]
    return bool(before) and before[-1] in NEGATIONS


@dataclass(frozen=True)
class Match:
    length: int
    order: int
    name: str


def best_label(path: str, allowed: list[str], description: str) -> str:
    """The label of ``path`` (among ``allowed``) whose phrase the description holds, or unsure."""
    words = _words(description)
    part = PART_WORDS.get(path) or PART_WORDS.get(path.split(".")[0])
    owner = _part_owner(words)
    strict = path in PART_WORDS
    mine = part is not None and any(re.fullmatch(part, w) for w in words)
    best: Match | None = None
    for order, spec in enumerate(LABELS[path].labels):
        if spec.name not in allowed:
            continue
        for phrase in _phrases(spec.name, spec.text):
            at = _occurrences(_words(phrase), words)
            if mine or strict:
                at = [i for i in at if owner[i] is not None and re.fullmatch(part, words[owner[i]])]
            if at:
                match = Match(len(phrase), -order, spec.name)
                best = match if best is None or (match.length, match.order) > (best.length, best.order) else best
    return best.name if best else UNSURE


def _part_owner(words: list[str]) -> list[int | None]:
    """For each word, the word for a part it describes: the nearest one at or after it (an
    adjective comes before its noun: "long sleeves") within NEAR_WORDS, else the nearest before."""
    parts = [i for i, w in enumerate(words) if any(re.fullmatch(p, w) for p in PART_WORDS.values())]
    owner: list[int | None] = []
    for i in range(len(words)):
        near = [j for j in parts if abs(i - j) <= NEAR_WORDS]
        owner.append(min(near, key=lambda j: (j < i, abs(i - j))) if near else None)
    return owner


@dataclass
class LookupBackend:
    name: str = "lookup"
    accepts_images: bool = False

    def complete(self, request: Request) -> Reply:
        description = request.description or ""
        properties: Mapping[str, Any] = (request.schema or {}).get("properties", {})
        answers = {path: best_label(path, list(spec.get("enum", [])), description) if path in LABELS else UNSURE
                   for path, spec in properties.items()}
        return Reply(json.dumps(answers, ensure_ascii=False), answers, Usage(), "lookup")


def lookup_backend(options: Mapping[str, Any]) -> LookupBackend:
    """No options: the lookup reads the description and the schema of each request."""
    return LookupBackend()
