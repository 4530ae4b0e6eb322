"""``d2gc body --example`` / ``d2gc body FILE --complete``, and designs compiled on partial bodies."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
import yaml

from d2gc.cli.body_command import ESTIMATED_MARK
from d2gc.cli import run
from d2gc.inputs.body import MEAN_ALL, MEASUREMENTS, read_body
from d2gc.inputs.source import load_text

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"
NAMES = [m.name for m in MEASUREMENTS]
FOUR = "body: {height: 170, bust: 92, waist: 74, hips: 100}\n"
#: completed bodies the example designs must build on (issue 22: small, large, tall, short)
BODIES = {
    "small": {"height": 150, "bust": 78, "waist": 60, "hips": 84},
    "large": {"height": 172, "bust": 128, "waist": 112, "hips": 134},
    "tall": {"height": 205},
    "short": {"height": 135, "waist": 66},
}


def _read_back(text: str):
    doc, problems = load_text(text, "out.yaml")
    assert doc is not None and not problems
    return read_body(doc)


def _values_and_marks(text: str) -> tuple[dict, set]:
    data = yaml.safe_load(text)["body"]
    marked = {line.split(":")[0].strip() for line in text.splitlines()
              if not line.lstrip().startswith("#") and line.rstrip().endswith(ESTIMATED_MARK)}
    return data, marked


# --- --example ---------------------------------------------------------------------------------

def test_example_prints_the_default_body_described(cli):
    result = cli("body", "--example")
    assert result.code == 0 and result.err == ""
    body, problems = _read_back(result.out)
    assert problems == [] and dict(body.measurements) == dict(MEAN_ALL)
    lines = result.out.splitlines()
    assert lines[0].startswith("# ")
    for m in MEASUREMENTS:  # each measurement comes after a comment that describes it
        at = next(i for i, line in enumerate(lines) if line.startswith(f"  {m.name}:"))
        assert lines[at - 1].lstrip().startswith("#") and m.unit in " ".join(lines[at - 3:at])
    assert _values_and_marks(result.out)[1] == set()


def test_examples_body_yaml_is_what_the_command_prints(cli):
    assert (EXAMPLES / "mean-body.yaml").read_text(encoding="utf-8") == cli("body", "--example").out


def test_example_to_a_file(cli, tmp_path):
    out = tmp_path / "sub" / "body.yaml"
    result = cli("body", "--example", "-o", str(out))
    assert result.code == 0 and result.out == ""
    assert out.read_text(encoding="utf-8") == cli("body", "--example").out


# --- FILE --complete ---------------------------------------------------------------------------

def test_complete_prints_the_full_body_with_the_estimates_marked(cli, tmp_path):
    source = tmp_path / "partial.yaml"
    source.write_text(FOUR)
    result = cli("body", str(source), "--complete")
    assert result.code == 0
    values, marked = _values_and_marks(result.out)
    assert sorted(values) == sorted(NAMES)
    assert {k: values[k] for k in ("height", "bust", "waist", "hips")} == {"height": 170, "bust": 92, "waist": 74,
                                                                          "hips": 100}
    assert marked == set(NAMES) - {"height", "bust", "waist", "hips"}
    assert "info[body-estimated]" in result.err and str(source) in result.err
    body, problems = _read_back(result.out)  # the completed file is a full body: nothing left to estimate
    assert problems == [] and body.estimated == frozenset()
    again, _ = _read_back(FOUR)
    assert dict(body.measurements) == dict(again.measurements)


def test_complete_reads_a_design_files_body_and_standard_input(cli, tmp_path):
    design = tmp_path / "design.yaml"
    design.write_text("design:\n  meta: {upper: Shirt}\n" + FOUR)
    from_design = cli("body", str(design), "--complete")
    assert from_design.code == 0
    out, err = io.StringIO(), io.StringIO()
    code = run(["body", "-", "--complete"], out, err, io.BytesIO(FOUR.encode()))
    assert code == 0
    assert _values_and_marks(out.getvalue())[0] == _values_and_marks(from_design.out)[0]
    assert "<stdin>" in err.getvalue()


def test_complete_to_a_file_never_over_its_input(cli, tmp_path):
    source = tmp_path / "partial.yaml"
    source.write_text(FOUR)
    target = tmp_path / "full.yaml"
    result = cli("body", str(source), "--complete", "-o", str(target))
    assert result.code == 0 and result.out == ""
    assert _values_and_marks(target.read_text(encoding="utf-8"))[1]
    refused = cli("body", str(source), "--complete", "-o", str(source))
    assert refused.code == 2 and "refusing to overwrite" in refused.err
    assert source.read_text() == FOUR


def test_complete_a_full_body_marks_nothing(cli):
    result = cli("body", str(EXAMPLES / "mean-body.yaml"), "--complete")
    assert result.code == 0 and result.err == ""
    values, marked = _values_and_marks(result.out)
    assert marked == set() and values == dict(MEAN_ALL)


def test_complete_without_height_is_an_input_error(cli, tmp_path):
    source = tmp_path / "no_height.yaml"
    source.write_text("body: {bust: 92}\n")
    result = cli("body", str(source), "--complete")
    assert result.code == 1 and result.out == ""
    assert "error[body-missing-measurement]" in result.err and "height" in result.err
    as_json = cli("body", str(source), "--complete", "--diagnostics", "json")
    report = json.loads(as_json.err)
    assert as_json.code == 1 and as_json.out == ""
    [entry] = report["files"]
    assert [d["code"] for d in entry["diagnostics"]] == ["body-missing-measurement"]
    assert entry["diagnostics"][0]["hint"]


@pytest.mark.parametrize("argv, words", [
    ((), "--example --complete"),
    (("x.yaml",), "--example --complete"),
    (("--complete",), "needs FILE"),
    (("--example", "x.yaml"), "reads no file"),
    (("--example", "--complete"), "not allowed with"),
])
def test_usage_errors(cli, argv, words):
    result = cli("body", *argv)
    assert result.code == 2 and result.out == ""
    assert words in result.err


def test_a_missing_file_is_an_io_error(cli, tmp_path):
    result = cli("body", str(tmp_path / "absent.yaml"), "--complete")
    assert result.code == 2 and "file-not-found" in result.err


# --- designs on partial bodies -------------------------------------------------------------------

def test_compile_a_design_with_a_partial_body_section(cli, tmp_path):
    design = tmp_path / "skirt.yaml"
    design.write_text("design:\n  meta: {bottom: Skirt2, wb: StraightWB}\n  skirt: {length: 0.3}\n" + FOUR)
    result = cli("compile", str(design), "-o", str(tmp_path / "out"), "--diagnostics", "json")
    assert result.code == 0, result.out
    report = json.loads(result.out)
    [entry] = report["files"]
    [info] = [d for d in entry["diagnostics"] if d["code"] == "body-estimated"]
    assert info["severity"] == "info" and "waist_line" in info["ctx"]["estimated"]
    assert report["summary"]["errors"] == 0
    assert (tmp_path / "out" / "skirt" / "skirt_specification.json").is_file()


def test_compile_on_a_partial_body_differs_from_the_mean_body(cli, tmp_path):
    design = REPO / "examples" / "pencil-skirt.yaml"
    partial = tmp_path / "partial.yaml"
    partial.write_text("body: {height: 150, waist: 60, hips: 84}\n")
    mean = cli("compile", str(design), "-o", str(tmp_path / "mean"))
    small = cli("compile", str(design), "--body", str(partial), "-o", str(tmp_path / "small"))
    assert mean.code == 0 and small.code == 0
    assert "info[body-estimated]" in small.err  # --body's own finding is shown
    svg = "pencil-skirt/pencil-skirt_pattern.svg"
    assert (tmp_path / "mean" / svg).read_bytes() != (tmp_path / "small" / svg).read_bytes()


@pytest.mark.parametrize("label", BODIES)
def test_the_examples_compile_on_completed_bodies(cli, tmp_path, label):
    body = tmp_path / f"{label}.yaml"
    body.write_text("body:\n" + "".join(f"  {k}: {v}\n" for k, v in BODIES[label].items()))
    result = cli("compile", str(EXAMPLES), "--body", str(body), "-o", str(tmp_path / "out"), "--diagnostics", "json",
                 "--no-repair")
    report = json.loads(result.out)
    failing = {Path(f["path"]).stem: [d["code"] for d in f["diagnostics"] if d["severity"] != "info"]
               for f in report["files"]}
    assert result.code == 0 and not any(failing.values()), failing
    designs = sorted(p.stem for p in EXAMPLES.glob("*.yaml") if p.name != "mean-body.yaml")
    assert sorted(failing) == designs
    assert "info[body-estimated]" in result.err
