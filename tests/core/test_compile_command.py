"""`d2gc compile` end to end: outputs, goldens, determinism, schema validity, exit codes."""

import json
import os
from pathlib import Path

import jsonschema

REPO = Path(__file__).resolve().parents[2]
GOLDEN = REPO / "tests" / "golden" / "compile"
EXAMPLE = REPO / "examples" / "skirt-with-waistband.yaml"
SUFFIXES = ("_specification.json", "_pattern.svg", "_pattern.dxf", "_design.yaml")


def _compile(cli, out: Path, *designs: str):
    return cli("compile", *designs, "-o", str(out), "--format", "json,svg,dxf")


def test_compile_example_matches_goldens(cli, tmp_path):
    r = _compile(cli, tmp_path, str(EXAMPLE))
    assert r.code == 0, r.out + r.err
    folder = tmp_path / EXAMPLE.stem
    for suffix in SUFFIXES:
        produced = (folder / f"{EXAMPLE.stem}{suffix}").read_bytes()
        golden = GOLDEN / f"{EXAMPLE.stem}{suffix}"
        if os.environ.get("D2GC_UPDATE_GOLDEN"):
            golden.parent.mkdir(parents=True, exist_ok=True)
            golden.write_bytes(produced)
        assert produced == golden.read_bytes(), f"{golden.name} differs (D2GC_UPDATE_GOLDEN=1 to accept)"


def test_compile_twice_gives_identical_bytes(cli, tmp_path):
    _compile(cli, tmp_path / "a", str(EXAMPLE))
    _compile(cli, tmp_path / "b", str(EXAMPLE))
    for suffix in SUFFIXES:
        name = f"{EXAMPLE.stem}/{EXAMPLE.stem}{suffix}"
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_compiled_json_validates_against_garmentcode_schema(cli, tmp_path, shared):
    _compile(cli, tmp_path, str(EXAMPLE))
    schema = json.loads((shared / "reference" / "garmentcode_specification.schema.json").read_text())
    spec = json.loads((tmp_path / EXAMPLE.stem / f"{EXAMPLE.stem}_specification.json").read_text())
    jsonschema.validate(spec, schema)
    assert {"skirt_front", "skirt_back", "wb_front", "wb_back"} == set(spec["pattern"]["panels"])


def test_broken_design_exits_1_and_writes_nothing(cli, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("design:\n  meta: {bottom: Skirt2}\n  skirt: {length: 7}\n")
    r = cli("compile", str(bad), "-o", str(tmp_path / "out"))
    assert r.code == 1 and "out-of-range" in r.out
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").rglob("*.json"))


def test_empty_design_is_an_error_for_compile(cli, tmp_path):
    empty = tmp_path / "empty.yaml"
    empty.write_text("design: {}\n")
    r = cli("compile", str(empty), "-o", str(tmp_path / "out"), "--diagnostics", "json")
    assert r.code == 1
    codes = [d["code"] for d in json.loads(r.out)["files"][0]["diagnostics"] if d["severity"] == "error"]
    assert codes == ["design-empty"]


def test_missing_design_is_an_io_error(cli, tmp_path):
    assert cli("compile", str(tmp_path / "nope.yaml"), "-o", str(tmp_path)).code == 2


def test_unknown_output_format_is_a_usage_error(cli, tmp_path):
    assert cli("compile", str(EXAMPLE), "--format", "png", "-o", str(tmp_path)).code == 2


def test_several_designs_each_get_a_subfolder(cli, tmp_path):
    other = tmp_path / "short.yaml"
    other.write_text("design:\n  meta: {bottom: Skirt2, wb: StraightWB}\n  skirt: {length: 0.1}\n")
    r = cli("compile", str(EXAMPLE), str(other), "-o", str(tmp_path / "out"))
    assert r.code == 0, r.out
    assert (tmp_path / "out" / "short" / "short_specification.json").is_file()
    assert (tmp_path / "out" / EXAMPLE.stem / f"{EXAMPLE.stem}_specification.json").is_file()


def test_check_library_programs(cli):
    r = cli("check", str(REPO / "tests" / "cases" / "programs"), "--format", "json")
    assert r.code == 1
    assert json.loads(r.out)["summary"]["errors"] > 0
