"""The lookup backend: the labels' words found in the description, near the part they describe."""

from __future__ import annotations

import pytest

from d2gc.agents.backends import get_backend
from d2gc.agents.backends.base import Message, Request
from d2gc.agents.backends.lookup import best_label
from d2gc.agents.designer import design_from_brief
from d2gc.agents.flow import Brief
from d2gc.agents.vocabulary import vocabulary
from d2gc.inputs.body import MEAN_ALL, MEASUREMENTS, Body


def names(path: str) -> list[str]:
    return list(vocabulary()[path].names)


@pytest.mark.parametrize("path, text, label", [
    ("meta.upper", "a hoodie with long sleeves", "shirt"),
    ("meta.bottom", "wide-leg pants", "pants"),
    ("sleeve.length", "a hoodie with long sleeves", "long"),
    ("shirt.length", "a hoodie with long sleeves", "unsure"),  # "long" is the sleeves', not the hoodie's
    ("sleeve.length", "a knee-length shirt dress with short sleeves", "short"),
    ("collar.component.style", "a top without a hood", "unsure"),  # negated
    ("meta.upper", "a fitted waistband", "unsure"),  # "fitted" describes the waistband, not a top
    ("pencil-skirt.length", "a knee-length pencil skirt", "knee"),
])
def test_the_label_whose_words_describe_the_part_wins(path, text, label):
    assert best_label(path, names(path), text) == label


def test_a_label_not_offered_is_never_answered():
    assert best_label("sleeve.length", ["short"], "long sleeves") == "unsure"


def test_the_design_is_read_on_the_body_it_is_made_for():
    tall = Body({k: v * 1.3 if k in {m.name for m in MEASUREMENTS if m.unit == "cm"} else v
                 for k, v in MEAN_ALL.items()}, "tall")
    brief = Brief("a pencil skirt with a wide straight waistband")
    mean_run = design_from_brief(get_backend("lookup"), brief)
    tall_run = design_from_brief(get_backend("lookup"), brief, body=tall)
    assert mean_run.ok and tall_run.ok
    mean_width = mean_run.document["design"]["waistband"]["width"]
    assert tall_run.document["design"]["waistband"]["width"] < mean_width  # 8 cm on a longer hip line
    assert mean_width == vocabulary()["waistband.width"].label("wide").value


def _asking(words: str, description: str | None) -> Request:
    from d2gc.agents.questions import answer_schema

    paths = ["meta.bottom", "pencil-skirt.length"]
    return Request((Message("user", words),), answer_schema(paths, vocabulary()), "stage1", description=description)


def test_the_description_is_read_from_the_request_not_from_the_prompts_layout():
    lookup = get_backend("lookup")
    # a prompt laid out otherwise (no "Garment description:" line): the description still counts
    asked = lookup.complete(_asking("Tell me about: a knee-length pencil skirt", "a knee-length pencil skirt"))
    assert asked.value == {"meta.bottom": "pencil-skirt", "pencil-skirt.length": "knee"}
    # words elsewhere in the prompt (the questions' option texts) are never taken for the description
    told = lookup.complete(_asking("Garment description:\na knee-length pencil skirt\n\nQuestions: ...", ""))
    assert told.value == {"meta.bottom": "unsure", "pencil-skirt.length": "unsure"}
