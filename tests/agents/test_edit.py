"""Edit instructions change only the parameters they name."""

from __future__ import annotations

import pytest

from d2gc.agents.backends.base import Image, Request
from d2gc.agents.backends.scripted import ScriptedBackend
from d2gc.agents.edit import clauses, edit_design
from d2gc.agents.vocabulary import as_design, vocabulary

TOP_AND_SKIRT = as_design({"meta.upper": "Shirt", "sleeve.sleeveless": False, "sleeve.length": 0.25,
                           "meta.bottom": "PencilSkirt", "meta.wb": "StraightWB"})
PANTS = as_design({"meta.bottom": "Pants", "pants.length": 0.4, "meta.wb": "StraightWB"})
DRESS = as_design({"meta.upper": "FittedShirt", "meta.bottom": "SkirtCircle", "meta.wb": "FittedWB",
                   "flare-skirt.length": 0.45})

# (design, instruction, {parameter: value after the edit}): exactly these change, nothing else
CASES = [
    (TOP_AND_SKIRT, "make the sleeves longer and add a hood",
     {"sleeve.length": 0.5, "collar.component.style": "Hood2Panels"}),
    (TOP_AND_SKIRT, "make it sleeveless", {"sleeve.sleeveless": True}),
    (TOP_AND_SKIRT, "three-quarter sleeves", {"sleeve.length": 0.7}),
    (TOP_AND_SKIRT, "a deeper neckline", {"collar.fc_depth": 0.7}),
    (TOP_AND_SKIRT, "make the skirt knee-length", {"pencil-skirt.length": 0.45}),
    (PANTS, "make the pants shorter", {"pants.length": 0.2}),
    (PANTS, "wider legs and add cuffs", {"pants.width": 1.2, "pants.cuff.type": "CuffBand"}),
    (DRESS, "a fuller skirt", {"flare-skirt.suns": 1.0}),
    (DRESS, "make the skirt longer, with a turtleneck", {"flare-skirt.length": 0.65, "collar.component.style": "Turtle"}),
    (DRESS, "add a v-neck and remove the waistband", {"collar.f_collar": "VNeckHalf", "meta.wb": None}),
    (TOP_AND_SKIRT, "wider sleeves", {"sleeve.end_width": 1.4}),
]


@pytest.mark.parametrize("design, instruction, expected", CASES, ids=[c[1] for c in CASES])
def test_only_the_named_parameters_change(design, instruction, expected):
    result = edit_design(design, instruction)
    changed = {p: result.after[p] for p in design.values if result.after[p] != design[p]
               or type(result.after[p]) is not type(design[p])}
    assert changed == expected
    assert [c.path for c in result.changes] == [p for p in design.values if p in expected]
    assert result.diagnostics == []


def test_the_diff_names_each_change_with_its_label():
    result = edit_design(TOP_AND_SKIRT, "make the sleeves longer and add a hood")
    assert result.diff().splitlines() == ["collar.component.style: null -> Hood2Panels (hood)",
                                          "sleeve.length: 0.25 -> 0.5 (elbow)"]


def test_an_instruction_that_names_nothing_changes_nothing():
    result = edit_design(TOP_AND_SKIRT, "add pockets")
    assert result.changes == [] and result.after == TOP_AND_SKIRT
    assert [d.code for d in result.diagnostics] == ["agent-edit-nothing-named"]


def test_a_change_past_the_last_label_is_a_note_not_a_change():
    design = TOP_AND_SKIRT.with_values({"sleeve.length": 1.15})
    result = edit_design(design, "longer sleeves")
    assert result.changes == [] and "already at its last label" in result.notes[0]


def test_clauses_split_on_and_commas_and_then():
    assert clauses("Longer sleeves, a hood and  then a V-neck") == ["longer sleeves", "a hood", "a v-neck"]


def test_a_model_is_asked_only_about_the_parameters_the_instruction_names():
    asked: list[Request] = []

    def respond(request: Request):
        asked.append(request)
        return {p: ("long" if p == "sleeve.length" else "unsure") for p in request.schema["properties"]}

    result = edit_design(TOP_AND_SKIRT, "longer sleeves, like the picture", images=[Image(b"\x89PNG")],
                         backend=ScriptedBackend([], respond))
    properties = set(asked[0].schema["properties"])
    assert "sleeve.length" in properties and all(p.startswith("sleeve.") for p in properties)
    assert asked[0].messages[-1].images  # the picture went with the question
    assert [c.path for c in result.changes] == ["sleeve.length"]
    assert result.after["sleeve.length"] == vocabulary()["sleeve.length"].label("long").value
    assert result.transcript.exchanges()


def test_a_design_with_its_own_body_is_edited_on_that_body_and_keeps_its_sections():
    """Labels in cm are the design's own body's values; the edited document carries that
    body (its measured values) and the allowance section, whatever body is given beside."""
    import d2gc
    from d2gc.inputs.body import default_body

    design, _ = d2gc.read_design({"design": {"meta": {"bottom": "Pants", "wb": "StraightWB"}},
                                  "body": {"height": 160, "waist": 64, "hips": 90}, "allowance": {"seam": 1.5}})
    result = edit_design(design, "a wide waistband", body=default_body())
    assert result.after["waistband.width"] == vocabulary(design.body)["waistband.width"].label("wide").value
    assert result.after["waistband.width"] != vocabulary()["waistband.width"].label("wide").value
    document = result.document()
    assert document["body"] == {"height": 160.0, "hips": 90.0, "waist": 64.0}
    assert document["allowance"] == {"seam": 1.5}
    assert document["design"]["waistband"]["width"] == result.after["waistband.width"]
    assert set(edit_design(PANTS, "a wide waistband").document()) == {"design"}
