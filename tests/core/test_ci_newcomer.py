"""The newcomer commands CI runs are read from README.md (.ci/readme_commands.py): the reading and its checks."""

import importlib.util
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / ".ci" / "readme_commands.py"


def _load_module():
    spec = importlib.util.spec_from_file_location("readme_commands", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up by name
    spec.loader.exec_module(module)
    return module


rc = _load_module()

NEWCOMER = """# tool

Some words.

```yaml
design: {}
```

```sh
pip install -e ".[test]" && d2gc compile examples/a.yaml -o out   # install, compile
python -m pytest -q                     # tests
```

## Designs

```sh
d2gc compile other.yaml
```
"""


def test_the_readme_shows_install_compile_and_test_near_its_top():
    commands = rc.newcomer_commands((REPO / "README.md").read_text(encoding="utf-8"))
    assert commands.test.split("#")[0].split() == ["python", "-m", "pytest", "-q"]
    assert any("pip install -e" in line for line in commands.setup)
    [invocation] = rc.compile_invocations(commands.setup)
    assert all((REPO / design).is_file() for design in invocation.designs)


def test_the_lines_come_back_exactly_as_written():
    commands = rc.newcomer_commands(NEWCOMER)
    assert commands.setup == ('pip install -e ".[test]" && d2gc compile examples/a.yaml -o out   # install, compile',)
    assert commands.test == "python -m pytest -q                     # tests"
    assert rc.compile_invocations(commands.setup) == [rc.CompileInvocation(("examples/a.yaml",), "out",
                                                                           ("json", "svg"))]


def test_compile_options_are_read_as_compile_reads_them():
    [invocation] = rc.compile_invocations(("d2gc compile a.yaml b/design.yaml --output build --format dxf,json",))
    assert invocation == rc.CompileInvocation(("a.yaml", "b/design.yaml"), "build", ("dxf", "json"))


@pytest.mark.parametrize("readme, complaint", [
    ("# tool\n\nno commands\n", "no closed ```sh block"),
    ("# tool\n\n## Install\n\n```sh\npip install d2gc\npython -m pytest\n```\n", "before the first section heading"),
    ("# tool\n\n```sh\npip install -e . && d2gc compile a.yaml\n```\n", "end with its one test command"),
    ("# tool\n\n```sh\npython -m pytest -q\npip install -e .\n```\n", "end with its one test command"),
    ("# tool\n\n```sh\nd2gc compile a.yaml\npython -m pytest -q\n```\n", "installs nothing"),
    ("# tool\n\n```sh\npip install -e .\npython -m pytest -q\n```\n", "compiles no example"),
    ("# tool\n\n```sh\npip install -e .\n", "no closed ```sh block"),
])
def test_a_readme_without_the_newcomer_block_is_refused(readme, complaint):
    with pytest.raises(rc.ReadmeError, match=complaint.replace("(", r"\(")):
        rc.newcomer_commands(readme)


def test_a_compile_that_wrote_its_files_passes_the_check(cli, tmp_path):
    design = REPO / "examples" / "skirt-with-waistband.yaml"
    assert cli("compile", str(design), "-o", str(tmp_path / "out"), "--format", "json,svg,dxf").code == 0
    invocation = rc.CompileInvocation((str(design),), "out", ("json", "svg", "dxf"))
    assert rc.output_problems(invocation, tmp_path) == []


def test_missing_or_broken_files_are_named(tmp_path):
    folder = tmp_path / "out" / "a"
    folder.mkdir(parents=True)
    (folder / "a_specification.json").write_text('{"pattern": {"panels": {}}}')
    (folder / "a_pattern.svg").write_text("<svg")
    problems = rc.output_problems(rc.CompileInvocation(("examples/a.yaml",), "out", ("json", "svg", "dxf")),
                                  tmp_path)
    assert [Path(p.split(":")[0]).name for p in problems] == ["a_specification.json", "a_pattern.svg",
                                                              "a_pattern.dxf"]
    assert "no panels" in problems[0] and "not XML" in problems[1] and "not written" in problems[2]


def test_the_command_line_fails_loudly_without_the_block(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("# tool\n\n## Usage\n")
    assert rc.main(["setup", str(readme)]) == 1
    assert "before the first section heading" in capsys.readouterr().err


def test_the_command_line_prints_the_setup_and_test_lines(tmp_path, capsys):
    readme = tmp_path / "README.md"
    readme.write_text(NEWCOMER)
    assert rc.main(["setup", str(readme)]) == 0 and rc.main(["test", str(readme)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out == list(rc.newcomer_commands(NEWCOMER).setup) + [rc.newcomer_commands(NEWCOMER).test]
