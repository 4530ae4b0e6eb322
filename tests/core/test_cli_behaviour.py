"""What a new user of the command line runs into (issue 22): exit codes of write failures, outputs
that must not replace each other or an input, file modes, usage messages, ``python -m d2gc``,
``-`` for standard input, and what the pattern JSON and the JSON report record."""

import io
import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from d2gc import __version__
from d2gc.cli import run

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"
SKIRT = "design:\n  meta: {bottom: Skirt2}\n  skirt: {length: 0.3}\n"
PANTS = "design:\n  meta: {bottom: Pants, wb: StraightWB}\n"


def _stdin_cli(text: str, *argv: str):
    out, err = io.StringIO(), io.StringIO()
    code = run(list(argv), out, err, io.BytesIO(text.encode("utf-8")))
    return code, out.getvalue(), err.getvalue()


@pytest.fixture
def umask_022():
    previous = os.umask(0o022)
    yield
    os.umask(previous)


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


# --- exit code of a write failure (README: 2 usage or I/O error) ----------------------------

def test_an_unwritable_output_folder_exits_2(cli, tmp_path):
    design = tmp_path / "skirt.yaml"
    design.write_text(SKIRT)
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    r = cli("compile", str(design), "-o", str(blocker / "out"))
    assert r.code == 2 and "output-write-failed" in r.out


@pytest.mark.parametrize("argv", [("schema", "design"), ("lint", str(EXAMPLES), "--no-corners")])
def test_an_unwritable_output_file_exits_2_not_internal_error(cli, tmp_path, argv):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    r = cli(*argv, "-o", str(blocker / "report.json"))
    assert r.code == 2, r.err
    assert "internal error" not in r.err and f"cannot write {blocker / 'report.json'}" in r.err


# --- outputs never replace each other or an input -------------------------------------------

def test_designs_with_the_same_name_keep_both_outputs(cli, tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    (tmp_path / "a" / "x.yaml").write_text(SKIRT)
    (tmp_path / "b" / "x.yaml").write_text(PANTS)
    out = tmp_path / "out"
    r = cli("compile", str(tmp_path / "a" / "x.yaml"), str(tmp_path / "b" / "x.yaml"), "-o", str(out))
    assert r.code == 0, r.out
    first = yaml.safe_load((out / "x" / "x_design.yaml").read_text())
    second = yaml.safe_load((out / "x-2" / "x-2_design.yaml").read_text())
    assert (out / "x" / "x_specification.json").is_file() and (out / "x-2" / "x-2_specification.json").is_file()
    assert first["design"]["meta"]["bottom"] == "Skirt2"
    assert second["design"]["meta"]["bottom"] == "Pants"
    assert f"wrote {out / 'x-2' / 'x-2_specification.json'}" in r.out
    # the same command line gives the same folders
    again = cli("compile", str(tmp_path / "a" / "x.yaml"), str(tmp_path / "b" / "x.yaml"), "-o", str(out))
    assert again.code == 0 and sorted(p.name for p in out.iterdir()) == ["x", "x-2"]


def test_a_design_named_twice_is_compiled_once(cli, tmp_path):
    design = tmp_path / "x.yaml"
    design.write_text(SKIRT)
    r = cli("compile", str(design), str(tmp_path / "." / "x.yaml"), "-o", str(tmp_path / "out"),
            "--diagnostics", "json")
    assert r.code == 0 and len(json.loads(r.out)["files"]) == 1
    assert [p.name for p in (tmp_path / "out").iterdir()] == ["x"]


def test_no_output_is_written_over_another_input_of_the_run(cli, tmp_path):
    out = tmp_path / "out"
    victim = out / "p" / "p_specification.json"  # a design that sits where p.yaml's output goes
    victim.parent.mkdir(parents=True)
    victim.write_text(json.dumps({"design": {"meta": {"bottom": "Pants"}}}))
    before = victim.read_bytes()
    (tmp_path / "p.yaml").write_text(SKIRT)
    r = cli("compile", str(tmp_path / "p.yaml"), str(victim), "-o", str(out), "--diagnostics", "json")
    assert victim.read_bytes() == before
    codes = [d["code"] for f in json.loads(r.out)["files"] for d in f["diagnostics"]]
    assert "output-overwrites-input" in codes and r.code == 2


# --- file modes --------------------------------------------------------------------------

def test_every_written_file_gets_the_usual_mode(cli, tmp_path, umask_022):
    design = tmp_path / "skirt.yaml"
    design.write_text(SKIRT)
    assert cli("schema", "design", "-o", str(tmp_path / "schema.json")).code == 0
    assert cli("normalize", str(design), "-o", str(tmp_path / "full.yaml")).code == 0
    assert cli("lint", str(EXAMPLES), "--no-corners", "-o", str(tmp_path / "lint.txt")).code == 0
    assert cli("compile", str(design), "-o", str(tmp_path / "out")).code == 0
    written = [tmp_path / "schema.json", tmp_path / "full.yaml", tmp_path / "lint.txt",
               *sorted((tmp_path / "out" / "skirt").iterdir())]
    assert {p.name: _mode(p) for p in written} == {p.name: 0o644 for p in written}
    assert not [p for p in tmp_path.rglob(".*") if p.is_file()]  # no temporary file left behind


def test_a_rewritten_file_keeps_its_mode(cli, tmp_path, umask_022):
    target = tmp_path / "schema.json"
    target.write_text("old")
    target.chmod(0o640)
    assert cli("schema", "body", "-o", str(target)).code == 0
    assert _mode(target) == 0o640 and json.loads(target.read_text())["type"] == "object"


# --- normalize --sparse, usage errors, python -m --------------------------------------------

def test_sparse_garmentcode_format_is_refused(cli, tmp_path):
    design = tmp_path / "d.yaml"
    design.write_text(SKIRT)
    r = cli("normalize", "--to", "garmentcode", "--sparse", str(design))
    assert r.code == 2 and r.out == "" and "--sparse" in r.err and "plain" in r.err


@pytest.mark.parametrize("argv", [("compile", "--nope", "x.yaml"), ("compile",), ("normalize", "a", "b"),
                                  ("validate", "--format", "xml", "x.yaml")])
def test_a_subcommand_usage_error_shows_the_subcommand_usage(cli, argv):
    r = cli(*argv)
    assert r.code == 2
    assert r.err.startswith(f"usage: d2gc {argv[0]} "), r.err


def test_python_dash_m_runs_the_command_line():
    done = subprocess.run([sys.executable, "-m", "d2gc", "--version"], capture_output=True, text=True,
                          cwd=REPO, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == f"d2gc {__version__}"


# --- standard input ----------------------------------------------------------------------

def test_validate_reads_standard_input(tmp_path):
    code, out, _ = _stdin_cli("design:\n  skirt: {lenght: 1}\n", "validate", "-", "--format", "json")
    assert code == 1
    (entry,) = json.loads(out)["files"]
    assert entry["path"] == "<stdin>" and "unknown-key" in [d["code"] for d in entry["diagnostics"]]
    assert _stdin_cli(SKIRT, "validate", "-")[0] == 0


def test_normalize_reads_standard_input():
    code, out, _ = _stdin_cli(SKIRT, "normalize", "-", "--sparse")
    assert code == 0 and yaml.safe_load(out) == {"design": {"meta": {"bottom": "Skirt2"}, "skirt": {"length": 0.3}}}


def test_compile_reads_standard_input(tmp_path):
    code, out, err = _stdin_cli(SKIRT, "compile", "-", "-o", str(tmp_path), "--diagnostics", "json")
    assert code == 0, out + err
    (entry,) = json.loads(out)["files"]
    assert entry["path"] == "<stdin>"
    assert entry["written"] == [str(tmp_path / "stdin" / "stdin_specification.json"),
                                str(tmp_path / "stdin" / "stdin_pattern.svg"),
                                str(tmp_path / "stdin" / "stdin_design.yaml")]


def test_standard_input_can_be_named_once():
    code, _, err = _stdin_cli(SKIRT, "validate", "-", "-")
    assert code == 2 and "only once" in err


# --- what the outputs record ------------------------------------------------------------

def test_the_pattern_records_version_design_and_body_beside_it(cli, tmp_path):
    design = tmp_path / "skirt.yaml"
    design.write_text(SKIRT)
    assert cli("compile", str(design), "-o", str(tmp_path / "out")).code == 0
    folder = tmp_path / "out" / "skirt"
    spec = json.loads((folder / "skirt_specification.json").read_text())
    assert set(spec) == {"pattern", "parameters", "parameter_order", "properties"}  # GarmentCode's keys only
    text = (folder / "skirt_design.yaml").read_text()
    assert text.startswith(f"# d2gc {__version__}:")
    record = yaml.safe_load(text)
    assert record["design"]["skirt"]["length"] == 0.3 and record["design"]["meta"]["upper"] is None
    assert len(record["body"]) == 26 and record["body"]["height"] > 100
    assert str(tmp_path) not in text  # no absolute path: the same design gives the same bytes anywhere
    # the record is itself a design: compiling it rebuilds the same pattern
    assert cli("compile", str(folder / "skirt_design.yaml"), "-o", str(tmp_path / "again")).code == 0
    replayed = json.loads((tmp_path / "again" / "skirt_design" / "skirt_design_specification.json").read_text())
    assert replayed["pattern"] == spec["pattern"]


def test_the_json_report_lists_the_written_files(cli, tmp_path):
    design = tmp_path / "skirt.yaml"
    design.write_text(SKIRT)
    r = cli("compile", str(design), "-o", str(tmp_path / "out"), "--format", "json,svg,dxf", "--diagnostics", "json")
    (entry,) = json.loads(r.out)["files"]
    folder = tmp_path / "out" / "skirt"
    assert entry["written"] == [str(folder / f"skirt{s}") for s in
                                ("_specification.json", "_pattern.svg", "_pattern.dxf", "_design.yaml")]
    assert all(Path(p).is_file() for p in entry["written"])
    text = cli("compile", str(design), "-o", str(tmp_path / "out"), "--format", "json,svg,dxf")
    assert all(f"wrote {p}" in text.out for p in entry["written"])


# --- a reader that goes away ---------------------------------------------------------------

class _ClosedPipe(io.StringIO):
    def write(self, text):
        raise BrokenPipeError(32, "Broken pipe")


def test_a_closed_pipe_stops_quietly_not_as_an_internal_error():
    err = io.StringIO()
    assert run(["explain", "--list"], _ClosedPipe(), err) == 141
    assert "internal error" not in err.getvalue()


def test_piping_into_head_is_not_an_internal_error():
    proc = subprocess.run(f"{sys.executable} -m d2gc explain --list | head -n 1", shell=True,
                          capture_output=True, text=True, timeout=120)
    assert proc.stdout.strip() and "internal error" not in proc.stderr and "Traceback" not in proc.stderr
