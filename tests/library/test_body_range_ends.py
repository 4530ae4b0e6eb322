"""Bodies at the ends of the documented measurement ranges build, or fail naming the measurements.

The small form of ``bench/body_range_sweep.py``: the (measurement, end, design) compiles that failed
with an evaluation error inside the library (division by zero, leg() of a too-wide dart, a list index)
or that the narrowed ranges now refuse, each compiled once."""

from __future__ import annotations

from pathlib import Path

import pytest

from d2gc.inputs.body import BY_NAME, MEAN_ALL, MEASUREMENTS, Body, read_body
from d2gc.inputs.design import read_design
from d2gc.inputs.source import load_path, load_text
from d2gc.pipeline import compile_design

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
BODY_FOLDERS = (ROOT / "d2gc" / "inputs" / "bodies", ROOT.parent / "shared" / "garmentcode" / "bodies")


def _body(measurement: str, value: float):
    return _body_of({measurement: value})


def _body_of(changes: dict[str, float]):
    values = dict(MEAN_ALL, **changes)
    doc, _ = load_text("body:\n" + "".join(f"  {k}: {v!r}\n" for k, v in values.items()), "end.yaml")
    return read_body(doc)


def _end(measurement: str, end: str) -> float:
    spec = BY_NAME[measurement]
    return float(spec.low if end == "min" else spec.high)


def _compile(measurement: str, end: str, design: str):
    body, problems = _body(measurement, _end(measurement, end))
    assert body is not None, [d.code for d in problems]
    doc, _ = load_path(str(EXAMPLES / f"{design}.yaml"))
    parsed, _ = read_design(doc)
    return compile_design(parsed, body, name=design)


# evaluation errors inside the library before (division by zero, leg() of a dart wider than its
# side, a list index past the darts): a body-not-buildable stop that names measurements. These
# bodies are built through the API (Body), which does not apply read_body's consistency rules,
# so the library's own guards are what stands between them and an internal error.
NOT_BUILDABLE = [
    ("bust", 200.0, "fitted-dress", "bust"),
    ("waist_over_bust_line", 75.0, "fitted-dress", "bust"),
    ("hips", 200.0, "pencil-skirt", "hips"),
    ("waist_back_width", 15.0, "pencil-skirt", "waist_back_width"),
]


def _stop(design: str, body: Body):
    doc, _ = load_path(str(EXAMPLES / f"{design}.yaml"))
    parsed, _ = read_design(doc)
    errors = [d for d in compile_design(parsed, body, name=design).diagnostics if d.is_error]
    assert not any(d.code == "eval-error" for d in errors), [d.message for d in errors]
    return next(d for d in errors if d.code == "body-not-buildable")


@pytest.mark.parametrize("measurement, value, design, named", NOT_BUILDABLE)
def test_too_far_proportions_name_the_measurements(measurement, value, design, named):
    stop = _stop(design, Body(dict(MEAN_ALL, **{measurement: value})))
    assert named in stop.ctx["measurements"] and stop.hint


@pytest.mark.parametrize("design", ["fitted-dress", "pencil-skirt", "pants", "jumpsuit"])
def test_darts_without_room_on_a_consistent_body_name_the_measurements(design):
    body, problems = _body_of({"waist": 52.0, "waist_back_width": 31.0, "bum_points": 30.0})
    assert body is not None, [d.message for d in problems]
    assert "waist_back_width" in _stop(design, body).ctx["measurements"]


def test_back_darts_wider_than_their_sides_name_the_measurements():
    """A large consistent bust: the back waist darts were not triangles (an anonymous geometry error)."""
    body, problems = _body_of({"bust": 190.0, "back_width": 90.0, "underbust": 150.0})
    assert body is not None, [d.message for d in problems]
    stop = _stop("fitted-dress", body)
    assert {"back_width", "waist_line"} <= set(stop.ctx["measurements"]) and stop.ctx["width"] > 2 * stop.ctx["side"]


def test_level_shoulder_neckline_is_a_straight_edge():
    """shoulder_incl 0 (through the API) divided by zero in the circle neckline."""
    doc, _ = load_path(str(EXAMPLES / "t-shirt.yaml"))
    parsed, _ = read_design(doc)
    result = compile_design(parsed, Body(dict(MEAN_ALL, shoulder_incl=0.0)), name="t-shirt")
    assert not any(d.code == "eval-error" for d in result.diagnostics)


# the ends that failed in the library before (each with a design it failed on), now inside the
# narrowed range: the compile builds
BUILDS_AT_NEW_END = [
    ("shoulder_incl", "min", "t-shirt"), ("shoulder_incl", "max", "t-shirt"),
    ("bum_points", "max", "pencil-skirt"), ("bust_line", "min", "fitted-dress"),
    ("leg_circ", "min", "pants"), ("neck_w", "max", "hoodie"), ("shoulder_w", "min", "t-shirt"),
    ("shoulder_w", "max", "fitted-dress"), ("vert_bust_line", "min", "fitted-dress"),
    ("vert_bust_line", "max", "fitted-dress"), ("waist_line", "min", "fitted-dress"),
]


@pytest.mark.parametrize("measurement, end, design", BUILDS_AT_NEW_END)
def test_narrowed_range_ends_build(measurement, end, design):
    result = _compile(measurement, end, design)
    assert result.ok, [(d.code, d.message) for d in result.diagnostics if d.is_error]


@pytest.mark.parametrize("measurement, value", [("shoulder_incl", 0.0), ("shoulder_w", 70.0), ("waist_line", 20.0)])
def test_former_range_ends_are_refused_naming_the_measurement(measurement, value):
    body, problems = _body(measurement, value)
    assert body is None
    refusal = next(d for d in problems if d.code == "body-implausible")
    assert measurement in refusal.message and measurement in refusal.hint


def _known_bodies() -> list[Path]:
    found = [p for folder in BODY_FOLDERS if folder.is_dir() for p in sorted(folder.glob("*.yaml"))]
    corpus = ROOT.parent / "shared" / "corpus"
    return found + (sorted(corpus.glob("*/*/body.yaml")) if corpus.is_dir() else [])


def test_ranges_contain_every_known_body():
    bodies = _known_bodies()
    assert bodies
    for path in bodies:
        doc, _ = load_path(str(path))
        values = doc.data.get("body", doc.data)
        for spec in MEASUREMENTS:
            if spec.name in values:
                assert spec.low <= values[spec.name] <= spec.high, (path, spec.name, values[spec.name])
