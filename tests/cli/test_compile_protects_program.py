"""``d2gc compile -o OUT`` never writes over a file of the garment program it runs: the
``--program`` file, a module imported from the program's folder, a module of a ``--library``
folder. Diagnostics name library files relative to their library, so the protection has to
use the real paths the program was read from."""

from __future__ import annotations

import io
import shutil
from pathlib import Path

import pytest

from d2gc.cli import run
from d2gc.cli.app import EXIT_USAGE
from d2gc.lang.modules import BUILTIN_LIBRARY, ENTRY_FILE

REPO = Path(__file__).resolve().parents[2]
DESIGN = REPO / "examples" / "skirt-with-waistband.yaml"
#: the pattern's name (the design file's stem) and the SVG output it gets, which the tests put
#: a program file at
NAME = "skirt"
SVG_OUTPUT = f"{NAME}_pattern.svg"
HELPER = "# a module of the program, at the place of an output\n"


def _program(folder: Path, file_name: str = ENTRY_FILE, imports: str | None = None) -> Path:
    """The built-in garment program copied to ``folder/file_name``, importing ``imports`` too."""
    folder.mkdir(parents=True, exist_ok=True)
    text = (BUILTIN_LIBRARY / ENTRY_FILE).read_text(encoding="utf-8")
    if imports is not None:
        text = f'import "{imports}" as helper\n' + text
    path = folder / file_name
    path.write_text(text, encoding="utf-8")
    return path


def _compile(tmp_path: Path, *options: str) -> tuple[int, str]:
    design = tmp_path / f"{NAME}.yaml"
    shutil.copyfile(DESIGN, design)
    out = io.StringIO()
    code = run(["compile", str(design), "-o", str(tmp_path / "out"), "--format", "json,svg", *options],
               out, io.StringIO())
    return code, out.getvalue()


def _refused(code: int, report: str, kept: Path, before: bytes) -> None:
    assert code == EXIT_USAGE
    assert f"error[output-overwrites-input]: refusing to overwrite input file {kept}" in report
    assert kept.read_bytes() == before
    assert not (kept.parent / f"{NAME}_specification.json").exists()  # refused before anything is written


def test_a_library_module_is_not_overwritten(tmp_path: Path) -> None:
    library = tmp_path / "out" / NAME  # the design's output subfolder is the --library folder
    library.mkdir(parents=True)
    helper = library / SVG_OUTPUT
    helper.write_text(HELPER, encoding="utf-8")
    program = _program(tmp_path / "program", imports=SVG_OUTPUT)
    code, report = _compile(tmp_path, "--program", str(program), "--library", str(library))
    _refused(code, report, helper, HELPER.encode())


def test_a_module_beside_the_program_is_not_overwritten(tmp_path: Path) -> None:
    folder = tmp_path / "out" / NAME
    folder.mkdir(parents=True)
    helper = folder / SVG_OUTPUT
    helper.write_text(HELPER, encoding="utf-8")
    program = _program(folder, imports=SVG_OUTPUT)
    code, report = _compile(tmp_path, "--program", str(program))
    _refused(code, report, helper, HELPER.encode())


def test_the_program_file_is_not_overwritten(tmp_path: Path) -> None:
    program = _program(tmp_path / "out" / NAME, file_name=SVG_OUTPUT)
    before = program.read_bytes()
    code, report = _compile(tmp_path, "--program", str(program))
    _refused(code, report, program, before)


@pytest.mark.parametrize("relative", [False, True])
def test_a_library_module_is_protected_from_another_folder(tmp_path: Path, monkeypatch, relative: bool) -> None:
    """The library is named from elsewhere than the current folder (or relative to it): its
    modules are still the files the program was read from."""
    library = tmp_path / "out" / NAME
    library.mkdir(parents=True)
    helper = library / SVG_OUTPUT
    helper.write_text(HELPER, encoding="utf-8")
    program = _program(tmp_path / "program", imports=SVG_OUTPUT)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    named = Path("..") / "out" / NAME if relative else library
    code, report = _compile(tmp_path, "--program", str(program), "--library", str(named))
    _refused(code, report, helper, HELPER.encode())
