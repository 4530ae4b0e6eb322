"""The commands a newcomer types, read from README.md, and the check that the compile among them wrote its files.

CI runs these lines exactly as the README shows them (``.ci/newcomer``), so README and CI cannot drift apart.
The newcomer block is the first fenced ``sh`` block before the README's first ``##`` heading; its last line runs
the tests, the lines before it install d2gc and compile an example.

    python .ci/readme_commands.py setup README.md              # the lines before the test command, one a line
    python .ci/readme_commands.py test README.md               # the test command
    python .ci/readme_commands.py check-outputs README.md DIR  # the compile's files exist under DIR and parse

Standard library only: it runs before anything is installed. Exit 1 with a message on stderr when the README has
no such block or the compile's files are missing or broken.
"""

from __future__ import annotations

import argparse
import json
import re
import shlex
import sys
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

FENCE = re.compile(r"^```\s*(\S*)\s*$")
SHELL_FENCES = ("sh", "bash", "shell")
COMMAND_SEPARATORS = ("&&", "||", ";")
# compile's defaults (d2gc/cli/compile_command.py) and the emitter's file names (d2gc/pattern/emit/__init__.py).
DEFAULT_OUTPUT, DEFAULT_FORMATS = "out", ("json", "svg")
OUTPUT_FILES = {"json": "{name}_specification.json", "svg": "{name}_pattern.svg", "dxf": "{name}_pattern.dxf"}


class ReadmeError(Exception):
    """README.md lacks the newcomer block, or the block is not install-then-test."""


@dataclass(frozen=True)
class NewcomerCommands:
    setup: tuple[str, ...]
    test: str


def newcomer_block(readme: str) -> list[str]:
    """The command lines of the first shell block above the first ``##`` heading (comment-only lines dropped)."""
    lines, block, fence_open = readme.splitlines(), None, False
    for number, line in enumerate(lines, 1):
        fence = FENCE.match(line)
        if fence and not fence_open:
            fence_open, block = True, ([] if fence.group(1) in SHELL_FENCES else None)
        elif fence:
            if block is not None:
                return [c for c in block if c.strip() and not c.lstrip().startswith("#")]
            fence_open = False
        elif fence_open and block is not None:
            block.append(line)
        elif not fence_open and line.startswith("## "):
            raise ReadmeError(f"no ```sh block before the first section heading (line {number}: {line.strip()!r}); "
                              "README.md must show the newcomer's install and test commands near its top")
    raise ReadmeError("no closed ```sh block in README.md; it must show the newcomer's install and test commands")


def _runs_pytest(command: str) -> bool:
    return "pytest" in _words(command)


def _words(command: str) -> list[str]:
    return shlex.split(command, comments=True)


def newcomer_commands(readme: str) -> NewcomerCommands:
    block = newcomer_block(readme)
    if len(block) < 2 or not _runs_pytest(block[-1]) or any(_runs_pytest(c) for c in block[:-1]):
        raise ReadmeError("the README's newcomer block must end with its one test command (python -m pytest) "
                          f"after the install: found {block!r}")
    setup = tuple(block[:-1])
    words = [w for c in setup for w in _words(c)]
    if not any(a == "pip" and b == "install" for a, b in zip(words, words[1:])):
        raise ReadmeError(f"the README's newcomer block installs nothing (no `pip install` before the tests): {block!r}")
    if not compile_invocations(setup):
        raise ReadmeError(f"the README's newcomer block compiles no example (no `d2gc compile`): {block!r}")
    return NewcomerCommands(setup, block[-1])


def _simple_commands(command: str) -> list[list[str]]:
    commands, current = [], []
    for word in _words(command):
        if word in COMMAND_SEPARATORS:
            commands.append(current)
            current = []
        else:
            current.append(word)
    return [c for c in commands + [current] if c]


@dataclass(frozen=True)
class CompileInvocation:
    designs: tuple[str, ...]
    output: str
    formats: tuple[str, ...]


def _compile_arguments() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("designs", nargs="*")
    parser.add_argument("-o", "--output", default=DEFAULT_OUTPUT)
    parser.add_argument("--format", default=",".join(DEFAULT_FORMATS))
    return parser


def compile_invocations(setup: tuple[str, ...]) -> list[CompileInvocation]:
    found = []
    for command in setup:
        for words in _simple_commands(command):
            if words[:2] == ["d2gc", "compile"]:
                args, _ = _compile_arguments().parse_known_args(words[2:])
                formats = tuple(f.strip() for f in args.format.split(",") if f.strip())
                found.append(CompileInvocation(tuple(args.designs), args.output, formats))
    return found


def _pattern_name(design: Path) -> str:
    """compile's subfolder and file name for one design (a generic ``design.yaml`` takes its folder's name)."""
    return design.parent.name if design.stem == "design" and design.parent.name else design.stem


def _problems_in_json(path: Path) -> list[str]:
    try:
        panels = json.loads(path.read_text(encoding="utf-8"))["pattern"]["panels"]
    except (ValueError, KeyError, TypeError) as e:
        return [f"{path}: not a specification JSON with pattern.panels ({e})"]
    return [] if panels else [f"{path}: the pattern has no panels"]


def _problems_in_svg(path: Path) -> list[str]:
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as e:
        return [f"{path}: not XML ({e})"]
    if not root.tag.endswith("svg") or not any(True for _ in root.iter("{http://www.w3.org/2000/svg}path")):
        return [f"{path}: not an SVG drawing with paths"]
    return []


def _problems_in_dxf(path: Path) -> list[str]:
    words = path.read_text(encoding="utf-8", errors="replace").split()
    return [] if words[:2] == ["0", "SECTION"] and words[-2:] == ["0", "EOF"] else [f"{path}: not a complete DXF"]


FILE_CHECKS = {"json": _problems_in_json, "svg": _problems_in_svg, "dxf": _problems_in_dxf}


def output_problems(invocation: CompileInvocation, cwd: Path) -> list[str]:
    """What is missing or broken among the files one compile should have written (empty: all there)."""
    problems = []
    for design in invocation.designs:
        name = _pattern_name(Path(design))
        folder = cwd / invocation.output / name
        for fmt in invocation.formats:
            path = folder / OUTPUT_FILES[fmt].format(name=name)
            if not path.is_file() or path.stat().st_size == 0:
                problems.append(f"{path}: not written by `d2gc compile {design} -o {invocation.output}`")
            else:
                problems.extend(FILE_CHECKS[fmt](path))
    return problems


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("what", choices=("setup", "test", "check-outputs"))
    parser.add_argument("readme", type=Path)
    parser.add_argument("cwd", type=Path, nargs="?", default=Path("."),
                        help="check-outputs: the folder the commands ran in")
    args = parser.parse_args(argv)
    try:
        commands = newcomer_commands(args.readme.read_text(encoding="utf-8"))
    except (OSError, ReadmeError) as e:
        print(f"readme_commands: {args.readme}: {e}", file=sys.stderr)
        return 1
    if args.what == "setup":
        print("\n".join(commands.setup))
    elif args.what == "test":
        print(commands.test)
    else:
        problems = [p for inv in compile_invocations(commands.setup) for p in output_problems(inv, args.cwd)]
        for p in problems:
            print(f"readme_commands: {p}", file=sys.stderr)
        if problems:
            return 1
        print("the README's compile wrote: " + ", ".join(
            f"{inv.output}/{_pattern_name(Path(d))}/ ({','.join(inv.formats)})"
            for inv in compile_invocations(commands.setup) for d in inv.designs))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
