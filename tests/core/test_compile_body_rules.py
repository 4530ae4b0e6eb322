"""The design rules run on the body a design is compiled on: `d2gc compile --body`, a body.yaml
beside the design and `d2gc validate --body` report the same rule findings."""

import json
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]
MEAN_BODY = REPO / "examples" / "mean-body.yaml"
RULE = "rule-sleeve-angle-below-shoulder"
# 25 deg is above the mean body's shoulder slope (21.68 deg) and below the steep body's (30 deg)
DESIGN = {"design": {"meta": {"upper": "Shirt"}, "sleeve": {"sleeveless": False, "sleeve_angle": 25}}}


def _steep_body(path: Path) -> Path:
    data = yaml.safe_load(MEAN_BODY.read_text(encoding="utf-8"))
    data["body"]["shoulder_incl"] = 30.0
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def _codes(report: str) -> set[str]:
    return {d["code"] for f in json.loads(report)["files"] for d in f["diagnostics"]}


def _design(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "shirt.yaml"
    path.write_text(yaml.safe_dump(DESIGN), encoding="utf-8")
    return path


def test_compile_runs_the_rules_on_the_body_given(cli, tmp_path):
    design, body = _design(tmp_path / "d"), _steep_body(tmp_path / "steep.yaml")
    validated = cli("validate", str(design), "--body", str(body), "--format", "json")
    compiled = cli("compile", str(design), "--body", str(body), "-o", str(tmp_path / "out"),
                   "--diagnostics", "json")
    assert RULE in _codes(validated.out)
    assert RULE in _codes(compiled.out), compiled.out
    on_mean = cli("compile", str(design), "-o", str(tmp_path / "out2"), "--diagnostics", "json")
    assert RULE not in _codes(on_mean.out)


def test_compile_runs_the_rules_on_the_body_beside_the_design(cli, tmp_path):
    design = _design(tmp_path / "case")
    _steep_body(design.parent / "body.yaml")
    compiled = cli("compile", str(design), "-o", str(tmp_path / "out"), "--diagnostics", "json")
    assert RULE in _codes(compiled.out), compiled.out
