"""`d2gc drape`'s command function: argument handling and diagnostics (the drape itself is
exercised in test_sim_drape.py; one full CLI run is ``slow``)."""

from __future__ import annotations

import argparse
import io
import json
import subprocess
import sys
from pathlib import Path

import pytest

from d2gc.sim.bodymesh import default_body_path
from d2gc.cli.drape_command import _Progress, _read_body, configure, drape_command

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


def test_a_program_error_names_the_design_parameters_that_caused_it(tmp_path):
    design = Path(__file__).parents[1] / "validity" / "regressions" / "turtle-collar-deep-back-pair.yaml"
    code, _, err = _run(str(design), "-o", str(tmp_path / "out"))
    assert code == 1 and ".d2g:" in err  # the garment program fails before anything is simulated
    assert "= design: " in err and f"collar.bc_depth ({design}:11:15)" in err
    assert not (tmp_path / "out").exists()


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


def test_without_body_a_pattern_for_the_mean_body_drapes_on_the_packaged_mesh():
    mesh, fit, diags = _read_body(None)
    assert diags == [] and fit is None
    assert Path(mesh.source) == default_body_path() and mesh.vertices.shape == (23752, 3)


def test_body_measurements_with_errors_are_reported_before_fitting(tmp_path):
    spec = CORPUS / SKIRT_CASE / "specification.json"
    if not spec.exists():
        pytest.skip("corpus not available (needs ../shared)")
    body = tmp_path / "body.yaml"
    body.write_text("body:\n  waist: 70\n")  # no height: the one measurement that cannot be estimated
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
    # two frames are no drape: that comes first, the panel placed inside the body after it
    assert f"{bad}: error[drape-not-settled]" in err and "penetration" in err


def test_a_pattern_file_with_pattern_errors_is_refused_before_draping(tmp_path, skirt_pattern):
    # a pattern from another tool gets the compiler's pattern checks: a 3:1 seam is an error, and
    # nothing is simulated or written
    from d2gc.pattern.gcjson import dumps

    from drape_variants import gathered_three_to_one

    bad = tmp_path / "gathered.json"
    bad.write_text(dumps(gathered_three_to_one(skirt_pattern)))
    code, out, err = _run(str(bad), "-o", str(tmp_path / "o"))
    assert code == 1 and out == ""
    assert f"{bad}:" in err and "error[pattern-stitch-length-mismatch]" in err
    assert not (tmp_path / "o").exists()


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _help() -> str:
    p = argparse.ArgumentParser(prog="d2gc drape")
    configure(p)
    return p.format_help()


def test_help_shows_the_defaults_and_what_they_cost():
    text = " ".join(_help().split())
    assert "default: 1," in text and "slow on the CPU" in text  # --resolution
    assert "default: cpu" in text and "default: 2400" in text and "default: drape_out" in text


def test_the_output_folder_is_dash_dash_output_as_elsewhere_and_out_still_works():
    assert _args("x.json", "--output", "o1").output == "o1"
    assert _args("x.json", "--out", "o2").output == "o2"
    assert _args("x.json", "-o", "o3").output == "o3"
    assert "-o DIR, --output DIR" in _help()


def test_cuda_without_a_gpu_is_a_usage_error_with_a_clear_message(tmp_path):
    pytest.importorskip("warp", reason="needs warp-lang to look for a CUDA device")
    from d2gc.sim.device import device_unavailable

    if device_unavailable("cuda") is None:
        pytest.skip("this machine has a CUDA device")
    design = tmp_path / "design.yaml"
    design.write_text("design: {}\n")
    code, out, err = _run(str(design), "--device", "cuda", "-o", str(tmp_path / "o"))
    assert code == 2 and out == ""
    assert "--device cuda" in err and "no CUDA device" in err and "--device cpu" in err
    assert "internal error" not in err and not (tmp_path / "o").exists()


def test_a_measurements_body_without_the_fit_extra_names_the_fit_extra(tmp_path, monkeypatch):
    try:
        import anny  # noqa: F401
        import torch  # noqa: F401
        pytest.skip("the fit extra is installed")
    except ImportError:
        pass
    spec = CORPUS / SKIRT_CASE / "specification.json"
    if not spec.exists():
        pytest.skip("corpus not available (needs ../shared)")
    monkeypatch.setenv("D2GC_CACHE_DIR", str(tmp_path / "cache"))  # no fit cached from before
    body = tmp_path / "body.yaml"
    mean_female = (Path(__file__).resolve().parents[2] / "d2gc" / "inputs" / "bodies" / "mean_female.yaml")
    body.write_text(mean_female.read_text())
    code, _, err = _run(str(spec), "--body", str(body), "-o", str(tmp_path / "o"))
    assert code == 1 and "error[drape-body-fit-missing]" in err
    assert '.[fit]' in err and "warp-lang" not in err


def test_progress_names_the_setup_phases_and_counts_frames_against_settling():
    err = _Terminal()
    progress = _Progress(err, 0.015)
    progress.phase("meshing")
    progress(5, 2400, 0.25)
    progress(170, 2400, 0.012)
    progress.done()
    text = err.getvalue()
    assert "draping: meshing" in text
    assert "frame 170, 1.2 % of the cloth moving (at rest below 1.5 %)" in text
    assert "/2400" not in text and "2400" not in text


def test_a_run_stopped_by_the_frame_cap_says_so_first(tmp_path):
    pytest.importorskip("newton", reason="the drape needs newton")
    spec = CORPUS / SKIRT_CASE / "specification.json"
    if not spec.exists():
        pytest.skip("corpus not available (needs ../shared)")
    err = _Terminal()
    out = io.StringIO()
    code = drape_command(_args(str(spec), "--resolution", "4", "--frames", "20", "--no-pictures", "-o",
                               str(tmp_path)), out, err)
    assert code == 1
    assert "drape FAILED (not settled within the frame cap of 20 frames)" in out.getvalue()
    assert "error[drape-not-settled]" in err.getvalue()
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["failure_reasons"][0] == "not-settled"
    assert "draping: meshing" in err.getvalue() and "% of the cloth moving" in err.getvalue()


def test_a_cpu_run_prints_no_cuda_warning():
    # Warp's native library prints "Could not find or load the NVIDIA CUDA driver" when it
    # initialises on a machine without one, whatever the device; a CPU drape must not show it
    pytest.importorskip("warp", reason="needs warp-lang")
    script = ("import numpy as np\n"
              "from d2gc.sim.queries import BodyQueries\n"
              "BodyQueries(np.eye(3), np.array([[0, 1, 2]]))\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300,
                          check=False)
    assert done.returncode == 0, done.stderr
    assert "CUDA" not in done.stderr and "CUDA" not in done.stdout
