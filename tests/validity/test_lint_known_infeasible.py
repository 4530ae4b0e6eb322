"""A library's lint.yaml: declared infeasible corners are infos only while they fail as declared.

The tube library (tests/validity/fixtures/tube_library) is changed here so that its panel is a
bow tie (a self-intersecting outline) when skirt.length is below 0, i.e. at the corner
skirt.length = -0.2 of the default design.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from d2gc.tools.lint import LintOptions, lint_paths

TWISTED_SHEET = '''panel sheet(name: text, width: length, height: length, twisted: bool = false) {
  let a = (0 cm, 0 cm)
  let b = (0 cm, height)
  let c = (width, height)
  let d = (width, 0 cm)
  let p = if twisted then c else b
  let q = if twisted then (width / 4, height / 2) else c
  outline(line(a, p), line(p, q), line(q, d), line(d, a))
}

component Tube(long: bool = true) {
  let height = if long then design.skirt.length * body._leg_length + 30 cm else 20 cm
  let front = sheet("tube_front", design.skirt.ruffle * body.waist / 2, height, design.skirt.length < 0)
}
'''

ENTRY = '''known_infeasible:
  - param: skirt.length
    value: -0.2
    codes: [pattern-self-intersection]
    panels: [tube_front]
    garmentcode: the same bow tie
    reason: the sheet is twisted below length 0
'''


@pytest.fixture
def twisted_library(tube_library: Path) -> Path:
    (tube_library / "tube_parts.d2g").write_text(TWISTED_SHEET, encoding="utf-8")
    return tube_library


def _lint(folder: Path):
    return lint_paths([folder], LintOptions(component_corners=False))


def _codes(result) -> list[str]:
    return [d.code for d in result.diagnostics if d.severity.value != "info" or d.code.startswith("lint-corner-k")]


def test_undeclared_self_intersection_is_an_error(twisted_library):
    result = _lint(twisted_library)
    failures = [d for d in result.diagnostics if d.code == "lint-corner-fails"]
    assert len(failures) == 1 and not result.ok
    assert failures[0].ctx["param"] == "skirt.length" and list(failures[0].ctx["panels"]) == ["tube_front"]
    assert list(failures[0].ctx["codes"]) == ["pattern-self-intersection"]


def test_declared_corner_is_an_info_at_its_entry(twisted_library, cli):
    (twisted_library / "lint.yaml").write_text(ENTRY, encoding="utf-8")
    result = cli("lint", str(twisted_library), "--format", "json")
    assert result.code == 0, result.out
    report = json.loads(result.out)
    assert report["summary"]["errors"] == 0 and report["summary"]["warnings"] == 0
    assert report["summary"]["documents"] == 0  # lint.yaml is the configuration, not a design document
    known = [d for d in report["diagnostics"] if d["code"] == "lint-corner-known-infeasible"]
    assert len(known) == 1
    info = known[0]
    assert info["severity"] == "info"
    assert info["ctx"]["reason"] == "the sheet is twisted below length 0"
    assert info["ctx"]["value"] == -0.2 and info["ctx"]["panels"] == ["tube_front"]
    assert info["location"]["file"].endswith("lint.yaml") and info["location"]["line"] == 2
    assert info["ctx"]["at"].split(":")[0].endswith("tube_parts.d2g")


@pytest.mark.parametrize("change", [
    ("codes: [pattern-self-intersection]", "codes: [pattern-panel-area-zero]"),  # another code
    ("panels: [tube_front]", "panels: [tube_back]"),                             # another panel
    ("value: -0.2", "value: 0.95"),                                              # another corner
])
def test_a_failure_other_than_the_declared_one_stays_an_error(twisted_library, change):
    (twisted_library / "lint.yaml").write_text(ENTRY.replace(*change), encoding="utf-8")
    result = _lint(twisted_library)
    assert not result.ok
    assert "lint-corner-fails" in _codes(result)
    assert "lint-corner-known-infeasible" not in _codes(result)


def test_an_entry_whose_corner_builds_is_stale(tube_library):
    # the plain tube builds at every corner: the entry hides nothing and is reported
    (tube_library / "lint.yaml").write_text(ENTRY, encoding="utf-8")
    result = _lint(tube_library)
    stale = [d for d in result.diagnostics if d.code == "lint-known-infeasible-stale"]
    assert len(stale) == 1 and result.ok
    assert stale[0].severity.value == "warning" and stale[0].ctx["compiles"] == 1
    assert stale[0].location.file.endswith("lint.yaml")


@pytest.mark.parametrize("text, pointer", [
    ("known_infeasible: {}\n", "/known_infeasible"),
    ("other: 1\n", "/other"),
    (ENTRY.replace("param: skirt.length", "param: skirt.lenght"), "/known_infeasible/0/param"),
    (ENTRY.replace("value: -0.2", "value: 0.1"), "/known_infeasible/0/value"),
    (ENTRY.replace("[pattern-self-intersection]", "[no-such-code]"), "/known_infeasible/0/codes"),
    (ENTRY.replace("reason: the sheet is twisted below length 0", "reason: ''"), "/known_infeasible/0/reason"),
    (ENTRY.replace("panels: [tube_front]", "panels: tube_front"), "/known_infeasible/0/panels"),
    (ENTRY + "    why: typo\n", "/known_infeasible/0/why"),
])
def test_malformed_configuration_is_an_error_with_a_location(twisted_library, text, pointer):
    (twisted_library / "lint.yaml").write_text(text, encoding="utf-8")
    result = _lint(twisted_library)
    invalid = [d for d in result.diagnostics if d.code == "lint-config-invalid"]
    assert len(invalid) == 1 and invalid[0].ctx["pointer"] == pointer
    assert invalid[0].location.file.endswith("lint.yaml") and invalid[0].location.line >= 1
    # the entry is ignored, so the corner it meant to declare is an error again
    assert "lint-corner-fails" in _codes(result)


def test_unreadable_configuration_is_reported(twisted_library):
    (twisted_library / "lint.yaml").write_text("known_infeasible: [\n", encoding="utf-8")
    result = _lint(twisted_library)
    assert not result.ok
    assert any(d.location.file and d.location.file.endswith("lint.yaml") and d.is_error for d in result.diagnostics)
