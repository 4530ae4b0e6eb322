"""CI gate: `d2gc lint` on the built-in garment library and on examples/ is clean.

Runs the same command a user or CI runs (through ``d2gc.cli.run``), in its default form: every
garment type the library builds on the default design, every design parameter it reads at each
of its corners once (coverage "each", a few hundred compiles, about 5-10 s here), every
component at its own corners, and every example design. Clean means no error and no warning.
The corners the library declares infeasible (d2gc/library/lint.yaml, as GarmentCode's own
output there self-intersects) come back as infos, exactly the declared ones; a new failure at
any corner, or a declared corner that starts to build, fails this test.
``-m slow`` also runs the full sweep (coverage "all": every corner on every garment type).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml

from d2gc.lang import modules as library

REPO = Path(__file__).resolve().parents[2]
LIBRARY = library.BUILTIN_LIBRARY
EXAMPLES = REPO / "examples"
CONFIG = LIBRARY / "lint.yaml"


def _lint(cli, *argv: str) -> dict:
    result = cli("lint", *argv, "--format", "json")
    assert "Traceback" not in result.err and "internal error" not in result.err, result.err
    report = json.loads(result.out)
    problems = [f"{d['severity']} [{d['code']}] {d['location'].get('file')}:{d['location'].get('line')}: "
                f"{d['message']}" for d in report["diagnostics"] if d["severity"] in ("error", "warning")]
    assert not problems, "\n".join(problems)
    assert result.code == 0
    return report


def _declared() -> set[tuple[str, float]]:
    entries = yaml.safe_load(CONFIG.read_text(encoding="utf-8"))["known_infeasible"]
    return {(e["param"], e["value"]) for e in entries}


def _known_infos(report: dict) -> list[dict]:
    return [d for d in report["diagnostics"] if d["code"] == "lint-corner-known-infeasible"]


def test_library_lint_is_clean(cli):
    report = _lint(cli, str(LIBRARY))
    summary = report["summary"]
    assert summary["errors"] == 0 and summary["warnings"] == 0
    assert summary["programs"] == len(list(LIBRARY.glob("*.d2g")))
    # every bottom, upper and waistband is built and swept (80 of the 80 non-empty garment types)
    assert len(summary["built_garment_types"]) == 80
    assert summary["compiles"] > 250
    known = _known_infos(report)
    # each declared corner was compiled and failed exactly as declared: nothing is stale
    assert {(d["ctx"]["param"], d["ctx"]["value"]) for d in known} == _declared()
    for d in known:
        assert d["ctx"]["reason"] and d["ctx"]["garmentcode"]
        assert d["ctx"]["codes"] == ["pattern-self-intersection"]
        assert d["location"]["file"].endswith("lint.yaml")
        assert re.fullmatch(r".+\.d2g:\d+:\d+", d["ctx"]["at"]), d["ctx"]["at"]  # where the program fails


def test_examples_lint_is_clean(cli):
    report = _lint(cli, str(EXAMPLES))
    examples = sorted(EXAMPLES.glob("*.yaml"))
    designs = [p for p in examples if p.name != "mean-body.yaml"]  # a body file, not a design
    assert designs and report["summary"]["documents"] == len(examples)
    assert report["summary"]["compiles"] == len(designs)


def test_panel_curve_corner_is_clamped_not_declared(cli):
    """The many-panel hem curve is avoided by construction (a clamp), so it is not in lint.yaml."""
    assert not any(param.startswith("flare-skirt.skirt-many-panels") for param, _ in _declared())


@pytest.mark.slow
def test_library_lint_is_clean_on_every_garment_type(cli):
    report = _lint(cli, str(LIBRARY), "--coverage", "all")
    assert {(d["ctx"]["param"], d["ctx"]["value"]) for d in _known_infos(report)} == _declared()
