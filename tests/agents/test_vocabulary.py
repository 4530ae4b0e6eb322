"""The vocabulary: labels for every parameter, every label inside d2gc's range and buildable."""

from __future__ import annotations

import pytest

import d2gc
from d2gc.agents.vocabulary import (KINDS, Label, active_parameters, as_design, nearest_label, switches,
                                    value_of, vocabulary)
from d2gc.inputs.body import MEAN_ALL, MEASUREMENTS, Body
from d2gc.inputs.labels import LABEL_NAME, LABELS, UNBUILDABLE, UNSURE
from d2gc.inputs.params import BY_PATH, PARAMS, Kind

CM = {m.name for m in MEASUREMENTS if m.unit == "cm"}


def scaled_body(factor: float) -> Body:
    """The mean body with every length scaled (angles kept): a small or a large person."""
    return Body({k: v * factor if k in CM else v for k, v in MEAN_ALL.items()}, f"scaled-{factor}")


BODIES = [None, scaled_body(0.6), scaled_body(1.3)]


def in_range(path: str, value) -> bool:
    param = BY_PATH[path]
    if param.is_select or param.kind is Kind.BOOL:
        return any(value == option and type(value) is type(option) for option in param.allowed)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    if param.kind is Kind.INT and not isinstance(value, int):
        return False
    return param.low <= value <= param.high


def test_every_parameter_has_a_question_and_labels():
    assert list(LABELS) == [p.path for p in PARAMS]
    for path, vocab in vocabulary().items():
        assert vocab.question.endswith("?"), path
        assert len(vocab.labels) >= 2, path
        assert vocab.kind in KINDS
        names = vocab.names
        assert len(set(names)) == len(names), path
        assert UNSURE not in names
        assert all(LABEL_NAME.match(n) for n in names), names


@pytest.mark.parametrize("body", BODIES, ids=["mean", "small", "large"])
def test_every_label_value_is_inside_the_range(body):
    bad = [(path, label.name, label.value) for path, vocab in vocabulary(body).items()
           for label in vocab.labels if not in_range(path, label.value)]
    assert bad == []


def test_selects_and_bools_have_a_label_for_every_buildable_option():
    for path, vocab in vocabulary().items():
        param = BY_PATH[path]
        if param.is_select or param.kind is Kind.BOOL:
            values = [label.value for label in vocab.labels]
            options = [o for o in param.allowed if o not in UNBUILDABLE.get(path, ())]
            assert all(any(o == v and type(o) is type(v) for v in values) for o in options), path
    assert "SIGGRAPH_logo" not in [label.value for label in vocabulary()["pencil-skirt.style_side_cut"].labels]


def test_labels_in_cm_are_converted_through_the_body():
    mean, large = vocabulary()["waistband.width"], vocabulary(scaled_body(1.3))["waistband.width"]
    assert mean.label("regular").value == pytest.approx(5 / MEAN_ALL["hips_line"], abs=1e-3)
    assert large.label("regular").value < mean.label("regular").value
    # a length in cm already: no conversion
    assert vocabulary()["collar.component.depth"].label("medium").value == 5


def test_left_half_labels_stay_inside_the_left_ranges():
    # the left collar width starts at 0: the right half's negative "close" label is left out
    assert "close" in vocabulary()["collar.width"].names
    assert "close" not in vocabulary()["left.collar.width"].names
    assert vocabulary()["left.sleeve.length"].question.startswith("Left half")


def test_the_values_the_published_prompt_got_wrong_are_in_range():
    # the published prompt offered collar.fc_depth 0.15, pants.length 0.15, asymm.front_length 1.0
    for path in ("collar.fc_depth", "pants.length", "flare-skirt.asymm.front_length"):
        assert all(in_range(path, label.value) for label in vocabulary()[path].labels)


def test_value_of_and_nearest_label():
    assert value_of("sleeve.length", "three-quarter") == 0.7
    assert value_of("meta.upper", "none") is None
    assert value_of("sleeve.length", UNSURE) == BY_PATH["sleeve.length"].default
    assert nearest_label("sleeve.length", 0.66).name == "three-quarter"
    assert nearest_label("sleeve.sleeveless", False).name == "sleeves"
    assert nearest_label("godet-skirt.num_inserts", 8) == Label("eight", 8, "8 godets")
    with pytest.raises(KeyError):
        value_of("sleeve.length", "enormous")


def test_switches_come_first_and_are_kind_switch():
    vocab = vocabulary()
    assert switches()[:3] == ("meta.upper", "meta.wb", "meta.bottom")
    assert all(vocab[p].kind == "switch" for p in switches())


def test_active_parameters_follow_the_garment():
    skirt = set(active_parameters({"meta.bottom": "PencilSkirt"}))
    assert "pencil-skirt.length" in skirt and "sleeve.length" not in skirt and "pants.length" not in skirt
    top = set(active_parameters({"design": {"meta": {"upper": "Shirt"}, "sleeve": {"sleeveless": False}}}))
    assert {"sleeve.length", "shirt.length", "left.enable_asym"} <= top
    assert "sleeve.cuff.cuff_len" not in top  # no cuff chosen
    assert "left.sleeve.length" not in top  # symmetric
    assert "sleeve.cuff.cuff_len" in active_parameters(
        {"meta.upper": "Shirt", "sleeve.sleeveless": False, "sleeve.cuff.type": "CuffBand"})
    assert as_design({"meta.upper": "Shirt"})["meta.upper"] == "Shirt"


# --- every label builds ---------------------------------------------------------------------------

# garments that, between them, read every parameter
TEMPLATES = [
    {"meta.upper": "Shirt", "sleeve.sleeveless": False, "sleeve.cuff.type": "CuffBandSkirt",
     "sleeve.standing_shoulder": True, "sleeve.sleeve_angle": 40, "collar.component.style": "Hood2Panels"},
    {"meta.upper": "FittedShirt", "collar.f_collar": "Bezier2NeckHalf", "collar.b_collar": "Bezier2NeckHalf",
     "collar.component.style": "SimpleLapel"},
    {"meta.upper": "Shirt", "collar.f_collar": "TrapezoidNeckHalf", "collar.b_collar": "CircleArcNeckHalf",
     "collar.component.style": "Turtle", "sleeve.armhole_shape": "ArmholeAngle"},
    {"meta.bottom": "Pants", "meta.wb": "StraightWB"},
    {"meta.bottom": "Pants", "meta.wb": "FittedWB", "pants.cuff.type": "CuffBandSkirt"},
    {"meta.bottom": "SkirtCircle", "flare-skirt.cut.add": True},
    {"meta.bottom": "AsymmSkirtCircle"},
    {"meta.bottom": "GodetSkirt", "godet-skirt.base": "Skirt2"},
    {"meta.bottom": "SkirtManyPanels"},
    {"meta.bottom": "PencilSkirt"},
    {"meta.bottom": "SkirtLevels"},
    {"meta.upper": "Shirt", "left.enable_asym": True, "left.sleeve.sleeveless": False,
     "left.sleeve.cuff.type": "CuffBandSkirt", "left.sleeve.standing_shoulder": True, "left.sleeve.sleeve_angle": 40,
     "left.collar.f_collar": "Bezier2NeckHalf", "left.collar.b_collar": "Bezier2NeckHalf"},
    {"meta.upper": "Shirt", "left.enable_asym": True, "left.sleeve.armhole_shape": "ArmholeAngle",
     "left.collar.f_collar": "TrapezoidNeckHalf", "left.collar.b_collar": "CircleArcNeckHalf"},
]


# the garment switches are tried on a two-piece outfit, so that switching one part off leaves a garment
META_TEMPLATE = {"meta.upper": "Shirt", "meta.wb": "StraightWB", "meta.bottom": "PencilSkirt"}


def template_for(path: str) -> dict:
    if path.startswith("meta."):
        return META_TEMPLATE
    for template in TEMPLATES:
        if path in active_parameters(template):
            return template
    raise AssertionError(f"no template reads {path}")


def test_the_templates_read_every_parameter():
    assert all(template_for(p.path) is not None for p in PARAMS)


def label_cases(corners_only: bool):
    """(path, label, value) of every label; with ``corners_only``, a number's lowest and highest
    labels (its label range's corners) and every option of a select or bool."""
    cases = []
    for path, vocab in vocabulary().items():
        labels = list(vocab.labels)
        if corners_only and vocab.kind == "number":
            labels = sorted(labels, key=lambda label: label.value)
            labels = [labels[0], labels[-1]]
        cases += [(path, label.name, label.value) for label in labels]
    return cases


def failing_labels(cases) -> list:
    failures = []
    for path, name, value in cases:
        result = d2gc.compile(_nested({**template_for(path), path: value}), repair=False)
        if not result.ok:
            failures.append((path, name, value, sorted({d.code for d in result.errors})))
    return failures


def test_the_corner_labels_compile_in_a_garment_that_reads_them():
    assert failing_labels(label_cases(corners_only=True)) == []


@pytest.mark.slow
def test_every_label_compiles_in_a_garment_that_reads_it():
    assert failing_labels(label_cases(corners_only=False)) == []


def _nested(flat: dict) -> dict:
    out: dict = {}
    for path, value in flat.items():
        *groups, leaf = path.split(".")
        node = out
        for group in groups:
            node = node.setdefault(group, {})
        node[leaf] = value
    return {"design": out}
