"""An integer too long for a float (YAML reads any run of digits as one) is a value out of range,
refused with a diagnostic at its place like any other: never an OverflowError, never exit code 3."""

from __future__ import annotations

import subprocess
import sys

import pytest

from d2gc.inputs.body import read_body
from d2gc.inputs.design import read_design
from d2gc.inputs.source import load_text

HUGE = "9" * 400


def _design_codes(group: str, name: str, written: str) -> list[str]:
    doc, problems = load_text(f"design:\n  {group}:\n    {name}: {written}\n", "d.yaml")
    assert problems == []
    design, found = read_design(doc)
    assert design is not None
    return [d.code for d in found]


@pytest.mark.parametrize("path, code", [("waistband.waist", "out-of-range"), ("collar.fc_angle", "out-of-range"),
                                        ("meta.bottom", "option-not-allowed"), ("shirt.strapless", "wrong-type"),
                                        ("godet-skirt.num_inserts", "option-not-allowed")])  # numbers to choose from
@pytest.mark.parametrize("sign", ["", "-"])
def test_a_huge_design_value_is_refused_at_its_place(path, code, sign):
    assert _design_codes(*path.split("."), sign + HUGE) == [code]


@pytest.mark.parametrize("sign", ["", "-"])
def test_a_huge_measurement_is_implausible(sign):
    doc, _ = load_text(f"body:\n  height: 170\n  waist: {sign}{HUGE}\n", "b.yaml")
    body, found = read_body(doc)
    assert body is None and [d.code for d in found] == ["body-implausible"]
    assert found[0].location.line == 3 and "plausible waist is" in found[0].hint


def test_the_cli_reports_it_as_an_input_error(tmp_path):
    design = tmp_path / "design.yaml"
    design.write_text(f"design:\n  meta:\n    bottom: Pants\n  waistband:\n    waist: {HUGE}\n")
    done = subprocess.run([sys.executable, "-m", "d2gc", "validate", str(design)], capture_output=True, text=True)
    assert done.returncode == 1 and "error[out-of-range]" in done.stdout + done.stderr
    assert "internal error" not in done.stderr
