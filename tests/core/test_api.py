"""The public Python API (d2gc.compile, read_design, read_body, drape; Result, Pattern,
Diagnostic.to_dict): a test per call, and the one-liner of the README in a fresh process."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import d2gc
from d2gc.inputs.body import Body, default_body

REPO = Path(__file__).resolve().parents[2]
PANTS = REPO / "examples" / "pants.yaml"
MEAN_BODY = REPO / "examples" / "mean-body.yaml"
SHIRT = {"design": {"meta": {"upper": "Shirt"}, "sleeve": {"sleeveless": False, "sleeve_angle": 25}}}


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=REPO)


def test_the_readme_one_liner_works_in_a_fresh_process():
    done = _python("import d2gc; r = d2gc.compile({'design': {'meta': {'bottom': 'Pants'}}}); print(r.ok)")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "True"


def test_import_d2gc_loads_no_numerics_and_no_other_d2gc_module():
    done = _python("import sys, d2gc; print(sorted(m for m in sys.modules "
                   "if m.split('.')[0] in ('numpy', 'ezdxf', 'yaml', 'lark') or m.startswith('d2gc.')))")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_compile_gives_the_bytes_the_cli_writes(cli, tmp_path):
    assert cli("compile", str(PANTS), "-o", str(tmp_path), "--format", "json,svg,dxf").code == 0
    result = d2gc.compile(PANTS)
    assert result.ok and result.pattern.name == "pants"
    folder = tmp_path / "pants"
    assert result.pattern.to_json() == (folder / "pants_specification.json").read_bytes()
    assert result.pattern.to_svg() == (folder / "pants_pattern.svg").read_bytes()
    assert result.pattern.to_dxf() == (folder / "pants_pattern.dxf").read_bytes()


def test_compile_takes_a_path_a_text_or_a_mapping_alike():
    text = PANTS.read_text(encoding="utf-8")
    by_path = d2gc.compile(str(PANTS), name="garment")
    by_text = d2gc.compile(text)
    by_data = d2gc.compile(yaml.safe_load(text))
    assert by_path.ok and by_text.ok and by_data.ok
    assert by_path.pattern.to_json() == by_text.pattern.to_json() == by_data.pattern.to_json()


def test_compile_takes_the_design_read_design_gives():
    """A design read once compiles as its document does, the rules run on the body it is
    compiled on (this one names no body: the mean body, or the one given)."""
    design, problems = d2gc.read_design(PANTS)
    assert design is not None and not [d for d in problems if d.is_error]
    read_once = d2gc.compile(design)
    assert read_once.ok
    assert read_once.pattern.to_json() == d2gc.compile(PANTS.read_text(encoding="utf-8")).pattern.to_json()
    steep = yaml.safe_load(MEAN_BODY.read_text(encoding="utf-8"))
    steep["body"]["shoulder_incl"] = 30.0
    shirt, _ = d2gc.read_design(SHIRT)
    body, _ = d2gc.read_body(steep)
    rule = "rule-sleeve-angle-below-shoulder"
    assert rule not in {d.code for d in d2gc.compile(shirt).diagnostics}
    assert rule in {d.code for d in d2gc.compile(shirt, body=body).diagnostics}


NARROW = {"height": 160.0, "waist": 64.0, "hips": 90.0}


def _cli_json(cli, design: Path, out: Path, *options: str) -> bytes:
    assert cli("compile", str(design), "-o", str(out), "--format", "json", *options).code == 0
    return next(out.rglob("*_specification.json")).read_bytes()


def test_a_design_read_with_its_own_body_section_compiles_as_d2gc_compile_compiles_its_file(cli, tmp_path):
    """The body section of the file read_design read is the body compile uses, as for the file
    itself on the command line, where it also goes before a body given (``--body``, ``body=``)."""
    path = tmp_path / "narrow-pants.yaml"
    path.write_text(yaml.safe_dump({**yaml.safe_load(PANTS.read_text(encoding="utf-8")), "body": NARROW}),
                    encoding="utf-8")
    design, _ = d2gc.read_design(path)
    by_cli = _cli_json(cli, path, tmp_path / "out")
    read_once = d2gc.compile(design)
    assert read_once.ok and read_once.pattern.name == "narrow-pants"
    assert read_once.pattern.to_json() == by_cli == d2gc.compile(path).pattern.to_json()
    assert by_cli != d2gc.compile(PANTS).pattern.to_json()  # the mean body's pants differ
    assert d2gc.compile(design, body=default_body()).pattern.to_json() == by_cli
    longer = yaml.safe_load(path.read_text(encoding="utf-8"))
    longer["design"]["pants"]["length"] = 0.9  # a changed copy keeps the body it was read with
    assert d2gc.compile(design.with_values({"pants.length": 0.9})).pattern.to_json() == \
        d2gc.compile(longer).pattern.to_json()


def test_a_design_read_beside_a_body_file_compiles_as_d2gc_compile_compiles_its_file(cli, tmp_path):
    """GarmentCode's corpus layout: the body.yaml beside the design file, unless a body is given."""
    folder = tmp_path / "case"
    folder.mkdir()
    shutil.copy(PANTS, folder / "design.yaml")
    (folder / "body.yaml").write_text(yaml.safe_dump({"body": NARROW}), encoding="utf-8")
    design, _ = d2gc.read_design(folder / "design.yaml")
    read_once = d2gc.compile(design)
    assert read_once.ok and read_once.pattern.name == "case"
    assert read_once.pattern.to_json() == _cli_json(cli, folder / "design.yaml", tmp_path / "out")
    assert d2gc.compile(design, body=MEAN_BODY).pattern.to_json() == \
        _cli_json(cli, folder / "design.yaml", tmp_path / "given", "--body", str(MEAN_BODY)) == \
        d2gc.compile(PANTS).pattern.to_json()


def test_a_design_read_from_a_file_without_a_suffix_is_named_after_it(tmp_path):
    """The name compile gives a design read from a file is the one it gives the file itself,
    whatever the file's suffix."""
    path = tmp_path / "pants-v2"
    shutil.copy(PANTS, path)
    design, _ = d2gc.read_design(path)
    assert d2gc.compile(path).pattern.name == "pants-v2"
    assert d2gc.compile(design).pattern.name == "pants-v2"


SKIRT = REPO / "examples" / "pencil-skirt.yaml"
ALLOWANCE = "\nallowance:\n  seam: 1.5\n  hem: 4\n  edges:\n    skirt_front/2: 2.5\n"


def test_a_design_read_with_its_own_allowance_section_prints_as_d2gc_compile_prints_its_file(cli, tmp_path):
    """The allowance section of the file read_design read gives the print outputs their
    allowances, as ``d2gc compile FILE`` does: the marked SVG, the PDF, the DXF-AAMA and the cut list."""
    path = tmp_path / "skirt.yaml"
    path.write_text(SKIRT.read_text(encoding="utf-8") + ALLOWANCE, encoding="utf-8")
    out = tmp_path / "out"
    done = cli("compile", str(path), "-o", str(out), "--format", "svg,pdf,aama,cutlist", "--markings")
    assert done.code == 0, done.out + done.err
    design, _ = d2gc.read_design(path)
    assert (design.allowance.seam, design.allowance.hem) == (1.5, 4.0)
    for read in (design, design.with_values({"pencil-skirt.length": design["pencil-skirt.length"]})):
        pattern = d2gc.compile(read).pattern
        assert pattern.to_svg(markings=True) == (out / "skirt" / "skirt_pattern.svg").read_bytes()
        assert pattern.to_aama() == (out / "skirt" / "skirt_aama.dxf").read_bytes()
        assert pattern.to_pdf() == (out / "skirt" / "skirt_pattern.pdf").read_bytes()
        assert pattern.cut_list() == json.loads((out / "skirt" / "skirt_cutlist.json").read_bytes())
    plain = d2gc.compile(SKIRT).pattern  # the section changes what is printed
    assert plain.to_svg(markings=True) != d2gc.compile(design).pattern.to_svg(markings=True)


def test_bad_input_is_diagnostics_not_an_exception():
    result = d2gc.compile("design:\n  meta: {bottom: Trousers}\n")
    assert not result.ok
    assert "option-not-allowed" in {d.code for d in result.errors}
    broken = d2gc.compile("design: [unclosed\n")
    assert broken.pattern is None and broken.errors and broken.errors[0].code == "yaml-syntax"
    missing = d2gc.compile(REPO / "no-such-design.yaml")
    assert [d.code for d in missing.errors] == ["file-not-found"]
    empty = d2gc.compile({"design": {"meta": {"upper": None, "bottom": None, "wb": None}}})
    assert empty.pattern is None and "design-empty" in {d.code for d in empty.errors}


def test_compile_runs_the_rules_on_the_body_given():
    steep = yaml.safe_load(MEAN_BODY.read_text(encoding="utf-8"))
    steep["body"]["shoulder_incl"] = 30.0
    rule = "rule-sleeve-angle-below-shoulder"
    assert rule not in {d.code for d in d2gc.compile(SHIRT).diagnostics}
    assert rule in {d.code for d in d2gc.compile(SHIRT, body=steep).diagnostics}
    body, _ = d2gc.read_body(steep)
    assert rule in {d.code for d in d2gc.compile(SHIRT, body=body).diagnostics}


def test_a_body_with_errors_stops_the_compile():
    result = d2gc.compile(SHIRT, body={"body": {"height": "tall"}})
    assert result.pattern is None and result.errors


def test_library_is_a_folder_searched_before_the_built_in_one(tmp_path):
    from d2gc.lang.modules import BUILTIN_LIBRARY

    own = tmp_path / "lib"
    own.mkdir()
    (own / "pants.d2g").write_text("component Pants( {\n", encoding="utf-8")  # replaces the built-in one
    broken = d2gc.compile(PANTS, library=own)
    assert broken.pattern is None
    assert any(d.location.file and d.location.file.endswith("pants.d2g") and "library/" not in d.location.file
               for d in broken.errors), [d.to_dict() for d in broken.errors]
    copy = tmp_path / "copy"
    shutil.copytree(BUILTIN_LIBRARY, copy)
    same = d2gc.compile(PANTS, library=[copy], program=copy / "garment.d2g")
    assert same.ok and same.pattern.to_json() == d2gc.compile(PANTS).pattern.to_json()
    with pytest.raises(TypeError):
        d2gc.compile(PANTS, library={"pants.d2g": "component Pants() {}"})


def test_an_invalid_pattern_says_so_in_its_json():
    pattern = d2gc.compile(PANTS).pattern
    flagged = d2gc.Pattern(pattern.ir, ("panel-self-intersects",))
    data = json.loads(flagged.to_json())
    assert data["d2gc"] == {"valid": False, "errors": ["panel-self-intersects"]}
    assert "d2gc" not in json.loads(pattern.to_json())


def test_read_design_takes_a_path_a_text_or_a_mapping():
    for source in (PANTS, str(PANTS), PANTS.read_text(encoding="utf-8"), yaml.safe_load(PANTS.read_text())):
        design, diagnostics = d2gc.read_design(source)
        assert design is not None and design["meta.bottom"] == "Pants"
        assert not any(d.is_error for d in diagnostics)
    design, diagnostics = d2gc.read_design(MEAN_BODY)
    assert design is None and [d.code for d in diagnostics if d.is_error] == ["document-kind-unknown"]


def test_read_body_estimates_what_is_missing_and_refuses_a_design():
    body, diagnostics = d2gc.read_body({"body": {"height": 170.0}})
    assert isinstance(body, Body) and body["height"] == 170.0
    assert body["waist"] > 0 and diagnostics and not any(d.is_error for d in diagnostics)
    mean, _ = d2gc.read_body(MEAN_BODY)
    assert mean.measurements == default_body().measurements
    none, problems = d2gc.read_body(PANTS)
    assert none is None and "document-kind-unknown" in {d.code for d in problems}


def test_diagnostics_and_results_are_plain_data():
    result = d2gc.compile("design:\n  meta: {bottom: Trousers}\n")
    data = result.to_dict()
    assert data["ok"] is False
    assert json.loads(json.dumps(data)) == data
    first = result.errors[0]
    assert first.to_dict() == first.to_json()
    assert {"code", "severity", "message", "location"} <= set(first.to_dict())


def test_drape_without_the_sim_extra_says_which_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "d2gc.sim", None)
    with pytest.raises(ImportError, match=r"sim extra"):
        d2gc.drape(d2gc.compile(PANTS))


def test_drape_refuses_a_result_without_a_pattern():
    pytest.importorskip("newton", reason="the drape needs newton")
    with pytest.raises(ValueError, match="no pattern"):
        d2gc.drape(d2gc.compile({"design": {"meta": {"upper": None, "bottom": None, "wb": None}}}))


def test_drape_runs_a_compiled_pattern_on_the_mean_body():
    pytest.importorskip("newton", reason="the drape needs newton")
    result = d2gc.drape(d2gc.compile({"design": {"meta": {"bottom": "PencilSkirt"}}}), resolution_cm=4, frames=2)
    assert result.garment is not None and result.report().get("frames") == 2
    assert not result.success  # two frames are no drape: the result says so instead of raising


def test_a_program_is_accepted_as_text():
    text = 'import "pants.d2g" as pants\ncomponent Garment() {\n  let trousers = pants.Pants()\n}\n'
    result = d2gc.compile(PANTS, program=text)
    assert result.ok, [d.to_dict() for d in result.errors]
    assert len(result.pattern.ir.panels) > 0
    broken = d2gc.compile(PANTS, program="component Garment( {\n")
    assert broken.pattern is None and {d.location.file for d in broken.errors} == {"<program>"}
