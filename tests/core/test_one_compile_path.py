"""One compile path: one body resolution (d2gc.inputs.documents.resolve_body) and one orchestration
(d2gc.pipeline.compile_pattern / compile_document) behind compile, drape, lint, stats and the fuzzer."""

import shutil
import tempfile
from pathlib import Path

import yaml

from d2gc.inputs.body import default_body, read_body
from d2gc.inputs.documents import check_path, resolve_body
from d2gc.inputs.source import load_path
from d2gc.lang.modules import BUILTIN_LIBRARY
from d2gc.pipeline import ProgramText, compile_design, compile_pattern
from d2gc.inputs.design import default_design

REPO = Path(__file__).resolve().parents[2]
MEAN_BODY = REPO / "examples" / "mean-body.yaml"


def _body(path: Path, **changes) -> Path:
    data = yaml.safe_load(MEAN_BODY.read_text(encoding="utf-8"))
    data["body"].update(changes)
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def _design(path: Path, data: dict) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_body_resolution_order(tmp_path):
    design = _design(tmp_path / "case" / "design.yaml", {"design": {"meta": {"bottom": "Pants"}}})
    beside = _body(design.parent / "body.yaml", height=180.0)
    given, _ = read_body(load_path(str(_body(tmp_path / "given.yaml", height=160.0)))[0])
    own, _ = read_body(load_path(str(_body(tmp_path / "own.yaml", height=150.0)))[0])
    assert resolve_body(design, own, given)[0] is own
    assert resolve_body(design, None, given)[0] is given
    assert resolve_body(design, None, None)[0]["height"] == 180.0
    assert resolve_body(design, None, None, beside=False)[0].measurements == default_body().measurements
    assert resolve_body(None, None, None)[0].measurements == default_body().measurements
    beside.write_text("body: [broken\n", encoding="utf-8")
    body, problems = resolve_body(design, None, None)
    assert body is None and [d.code for d in problems if d.is_error] == ["yaml-syntax"]


def test_a_checked_design_knows_the_body_it_is_compiled_on(tmp_path):
    design = _design(tmp_path / "case" / "design.yaml", {"design": {"meta": {"bottom": "Pants"}}})
    _body(design.parent / "body.yaml", height=180.0)
    assert check_path(str(design), beside=True).compile_body["height"] == 180.0
    assert check_path(str(design)).compile_body.measurements == default_body().measurements


def test_stats_and_lint_refuse_a_design_whose_body_beside_it_is_broken(tmp_path):
    from d2gc.tools.lint import lint_paths
    from d2gc.tools.stats import collect

    design = _design(tmp_path / "lib" / "case" / "design.yaml", {"design": {"meta": {"bottom": "Pants"}}})
    (design.parent / "body.yaml").write_text("body: [broken\n", encoding="utf-8")
    stats = collect([str(design)])
    assert not stats.samples and stats.failures and "yaml-syntax" in {d.code for d in stats.failures[0][1]}
    lint = lint_paths([str(tmp_path / "lib")])
    assert "yaml-syntax" in {d.code for d in lint.diagnostics}
    assert "lint-design-fails" not in {d.code for d in lint.diagnostics}


def test_the_rules_stop_a_compile_before_the_program_runs():
    empty = default_design().with_values({"meta.upper": None, "meta.wb": None, "meta.bottom": None})
    result = compile_pattern(empty, default_body())
    assert result.pattern is None and not result.compiled
    assert [d.code for d in result.diagnostics if d.is_error] == ["design-empty"]
    built = compile_pattern(default_design().with_values({"meta.bottom": "Pants"}), default_body())
    assert built.compiled and built.ok


def test_the_rules_of_compile_pattern_are_those_of_the_checked_file():
    # a GarmentCode file gives every parameter: neither path tells it which ones its garment ignores
    corpus = REPO.parent / "shared" / "corpus" / "random" / "dev_1000"
    checked = check_path(str(corpus / "design.yaml"), default_body(), beside=False)
    assert checked.design.source_format == "garmentcode"
    result = compile_pattern(checked.design, default_body())
    codes = {d.code for d in result.diagnostics}
    assert "param-inactive" not in codes and "param-inactive" not in {d.code for d in checked.diagnostics}
    # a plain file is told, on both paths
    plain = default_design().with_values({"meta.upper": None, "shirt.length": 1.3, "meta.bottom": "Pants"})
    assert "param-inactive" in {d.code for d in compile_pattern(plain, default_body()).diagnostics}


def test_an_entry_program_given_as_text_compiles_as_its_file_does():
    entry = BUILTIN_LIBRARY / "garment.d2g"
    pants = default_design().with_values({"meta.bottom": "Pants"})
    as_file = compile_design(pants, default_body(), program=entry)
    as_text = compile_design(pants, default_body(), program=ProgramText(entry.read_text(encoding="utf-8")))
    assert as_file.ok and as_text.ok
    assert as_text.pattern == as_file.pattern


def test_lint_writes_no_temporary_files(tmp_path, monkeypatch):
    """The component corners compile generated entry programs from text, not from wrapper files."""
    from d2gc.tools.lint import LintOptions, lint_paths

    def no_files(*args, **kwargs):
        raise AssertionError("lint made a temporary file or folder")

    monkeypatch.setattr(tempfile, "mkdtemp", no_files)
    monkeypatch.setattr(tempfile, "mkstemp", no_files)
    library = tmp_path / "lib"
    shutil.copytree(BUILTIN_LIBRARY, library)
    result = lint_paths([str(library)], LintOptions(entry_corners=False))
    assert result.compiles > 0
    assert "lint-component-corner-fails" not in {d.code for d in result.diagnostics}
