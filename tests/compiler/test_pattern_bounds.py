"""Numbers no file can hold: a NaN or a 1e300 cm coordinate is an error with a code, and such a
pattern is never written, --allow-invalid or not (bare NaN is not JSON; the layout overflows)."""

from __future__ import annotations

import io
import json
import math
from dataclasses import replace
from pathlib import Path

import pytest

from d2gc.inputs.body import default_body
from d2gc.inputs.design import read_design
from d2gc.inputs.source import load_path
from d2gc.pattern.emit import write_outputs
from d2gc.pattern.validate import MAX_COORDINATE_CM, validate_pattern
from d2gc.pipeline import compile_design
from d2gc.cli.app import run

ROOT = Path(__file__).resolve().parents[2]
HUGE_PROGRAM = """panel big(name: text) {
  outline(line((0 cm, 0 cm), (1e300 cm, 0 cm)), line((1e300 cm, 0 cm), (1e300 cm, 1e300 cm)),
          line((1e300 cm, 1e300 cm), (0 cm, 0 cm)))
}
component Garment() {
  let p = big("big")
  label(p, "body")
}
"""


@pytest.fixture(scope="module")
def pattern():
    doc, _ = load_path(str(ROOT / "examples" / "pencil-skirt.yaml"))
    design, _ = read_design(doc)
    result = compile_design(design, default_body(), name="skirt")
    assert result.ok
    return result.pattern


def _with_vertex(pattern, value: float):
    first = pattern.panels[0]
    vertices = (first.vertices[0],) + ((value, first.vertices[1][1]),) + first.vertices[2:]
    return replace(pattern, panels=(replace(first, vertices=vertices),) + pattern.panels[1:])


def test_a_coordinate_beyond_the_bound_is_an_error(pattern):
    codes = [d.code for d in validate_pattern(_with_vertex(pattern, 1e300))]
    assert "pattern-too-large" in codes
    assert "pattern-too-large" not in [d.code for d in validate_pattern(pattern)]


def test_translation_beyond_the_bound_is_an_error(pattern):
    first = replace(pattern.panels[0], translation=(0.0, 2 * MAX_COORDINATE_CM, 0.0))
    found = [d for d in validate_pattern(replace(pattern, panels=(first,) + pattern.panels[1:]))
             if d.code == "pattern-too-large"]
    assert found and found[0].ctx["max"] == MAX_COORDINATE_CM


@pytest.mark.parametrize("value", [math.nan, math.inf, 1e300])
def test_allow_invalid_never_writes_unwritable_numbers(pattern, tmp_path, value):
    result = write_outputs(_with_vertex(pattern, value), tmp_path / "out", ["json", "svg"], allow_invalid=True)
    assert result.written == () and not (tmp_path / "out").exists()
    refusal = next(d for d in result.diagnostics if d.code == "output-invalid-pattern")
    assert "--allow-invalid" in refusal.hint


def test_allow_invalid_still_writes_a_finite_invalid_pattern_as_json(pattern, tmp_path):
    first = pattern.panels[0]
    crossed = replace(first, vertices=first.vertices[1:2] + first.vertices[:1] + first.vertices[2:])
    result = write_outputs(replace(pattern, panels=(crossed,) + pattern.panels[1:]), tmp_path, ["json"],
                           allow_invalid=True)
    assert result.written
    data = json.loads(Path(result.written[0]).read_text(), parse_constant=lambda c: pytest.fail(f"bare {c}"))
    assert data["d2gc"]["valid"] is False


def test_compile_of_a_huge_panel_is_an_input_error(tmp_path):
    program = tmp_path / "huge.d2g"
    program.write_text(HUGE_PROGRAM)
    for extra in ((), ("--allow-invalid",)):
        out = tmp_path / f"out{len(extra)}"
        stdout, stderr = io.StringIO(), io.StringIO()
        code = run(["compile", str(ROOT / "examples" / "t-shirt.yaml"), "--program", str(program), "-o", str(out),
                    *extra], stdout, stderr)
        assert code == 1 and "pattern-too-large" in stdout.getvalue() + stderr.getvalue()
        assert not out.exists() or not any(out.rglob("*.json"))
