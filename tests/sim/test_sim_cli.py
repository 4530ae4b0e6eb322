"""`d2gc drape`'s command function: argument handling and diagnostics (the drape itself is
exercised in test_sim_drape.py; one full CLI run is ``slow``)."""

from __future__ import annotations

import argparse
import io
import json

import pytest

from d2gc.sim.cli import configure, drape_command

from simcase import CORPUS, SKIRT_CASE


def _args(*argv):
    p = argparse.ArgumentParser()
    configure(p)
    return p.parse_args(list(argv))


def _run(*argv):
    out, err = io.StringIO(), io.StringIO()
    code = drape_command(_args(*argv), out, err)
    return code, out.getvalue(), err.getvalue()


def test_missing_input_is_a_usage_error(tmp_path):
    code, _, err = _run(str(tmp_path / "nope.json"))
    assert code == 2 and "no such file" in err


def test_an_empty_design_is_refused_before_draping(tmp_path):
    design = tmp_path / "design.yaml"
    design.write_text("design: {}\n")
    code, _, err = _run(str(design))
    assert code == 1 and "error[design-empty]" in err


def test_an_unusable_body_is_a_diagnostic(tmp_path):
    spec = CORPUS / SKIRT_CASE / "specification.json"
    if not spec.exists():
        pytest.skip("corpus not available (needs ../shared)")
    body = tmp_path / "body.stl"
    body.write_text("solid x\n")
    code, _, err = _run(str(spec), "--body", str(body))
    assert code == 1 and "drape-body-unreadable" in err


@pytest.mark.slow
def test_full_cli_drape_writes_everything(tmp_path):
    pytest.importorskip("newton", reason="the drape needs newton")
    spec = CORPUS / SKIRT_CASE / "specification.json"
    if not spec.exists():
        pytest.skip("corpus not available (needs ../shared)")
    code, out, _ = _run(str(spec), "--resolution", "4", "-o", str(tmp_path))
    assert code == 0 and "drape ok" in out
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["success"] and (tmp_path / "front_strain.png").exists()


def test_body_measurements_with_errors_are_reported_before_fitting(tmp_path):
    spec = CORPUS / SKIRT_CASE / "specification.json"
    if not spec.exists():
        pytest.skip("corpus not available (needs ../shared)")
    body = tmp_path / "body.yaml"
    body.write_text("body:\n  height: 170\n")
    code, _, err = _run(str(spec), "--body", str(body))
    assert code == 1 and "body-missing-measurement" in err


def test_drape_findings_point_at_the_input_file(tmp_path):
    # the skirt front placed through the hips: the check's diagnostic (about the garment as a
    # whole, no panel location of its own) names the file it came from
    pytest.importorskip("newton", reason="the drape needs newton")
    spec = CORPUS / SKIRT_CASE / "specification.json"
    if not spec.exists():
        pytest.skip("corpus not available (needs ../shared)")
    data = json.loads(spec.read_text())
    data["pattern"]["panels"]["skirt_front"]["translation"][2] = 0.0
    bad = tmp_path / "inside.json"
    bad.write_text(json.dumps(data))
    code, _, err = _run(str(bad), "--resolution", "4", "--frames", "2", "--no-pictures", "-o", str(tmp_path / "o"))
    assert code == 1
    assert f"{bad}: error[drape-penetration]" in err


def test_a_pattern_file_with_pattern_errors_is_refused_before_draping(tmp_path, skirt_pattern):
    # a pattern from another tool gets the compiler's pattern checks: a 3:1 seam is an error, and
    # nothing is simulated or written
    from d2gc.compiler.gcjson import dumps

    from drape_variants import gathered_three_to_one

    bad = tmp_path / "gathered.json"
    bad.write_text(dumps(gathered_three_to_one(skirt_pattern)))
    code, out, err = _run(str(bad), "-o", str(tmp_path / "o"))
    assert code == 1 and out == ""
    assert f"{bad}:" in err and "error[pattern-stitch-length-mismatch]" in err
    assert not (tmp_path / "o").exists()
