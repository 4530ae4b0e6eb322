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


def _allowance_problems(section: str):
    from d2gc.inputs.allowance_section import read_allowance

    doc, problems = load_text("design:\n  meta:\n    bottom: Pants\nallowance:\n" + section, "d.yaml")
    assert problems == []
    return read_allowance(doc)


@pytest.mark.parametrize("sign", ["", "-"])
@pytest.mark.parametrize("section", ["  seam: {}\n", "  hem: {}\n", "  edges:\n    pant_f_l/0: {}\n"])
def test_a_huge_allowance_is_refused_at_its_place(section, sign):
    allowance, found = _allowance_problems(section.format(sign + HUGE))
    assert [d.code for d in found] == ["allowance-invalid"]
    assert found[0].location.line == 5 + section.count("\n") - 1 and "a number of cm from 0 to" in found[0].message
    assert allowance is None or not allowance.edges


@pytest.mark.parametrize("edge", ["\u00b2", "9" * 5000])  # a superscript digit (not decimal), 5000 digits
def test_an_edge_named_by_digits_no_index_reads_is_a_label(edge):
    """Only decimal digits name an edge by its index, and not more of them than an index can
    have; any other name is a label (which the pattern's edges are then looked for by)."""
    import json

    import d2gc

    allowance, found = _allowance_problems(f"  edges:\n    pant_f_l/{edge}: 2\n" if len(edge) < 10 else "")
    if len(edge) < 10:
        assert found == [] and allowance.edges[0].edge == edge
    design = {"design": {"meta": {"bottom": "Pants"}}, "allowance": {"edges": {f"pant_f_l/{edge}": 2}}}
    result = d2gc.compile(json.dumps(design))
    assert result.ok and [d.code for d in result.diagnostics if d.code.startswith("allowance")] == \
        ["allowance-edge-unknown"]
