"""Coverage-guided fuzzing (atheris / libFuzzer) of d2gc's parsers, for a bounded time.

    pip install atheris
    python bench/fuzz_parsers.py --seconds 60 [--artifacts DIR]

Targets (the first byte of an input picks one, the rest is the text, decoded as UTF-8 with
replacement): the safe YAML loader and the JSON loader (``d2gc.inputs.source.load_text``),
those followed by ``read_design`` and ``read_body``, and the garment language parser
(``d2gc.lang.parse.parse_program``). None of them may raise: bad input is a diagnostic. The
only exception the API documents is ``DiagnosticError`` (d2gc.diagnostics), so that one is
tolerated; anything else is a finding, which libFuzzer writes to ``--artifacts`` as
``crash-*`` (replay it with ``python bench/fuzz_parsers.py --replay FILE``). An input that
runs longer than ``--input-timeout`` seconds is a finding too (``timeout-*``).

Seeds: the example designs, the bad-input cases under tests/cases/inputs and the built-in
garment programs, each prefixed with the byte of the target that reads it.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

TARGETS = ("yaml", "json", "design", "body", "program")
SEED_SOURCES = {
    "design": [REPO / "examples"],
    "yaml": [REPO / "tests" / "cases" / "inputs"],
    "json": [REPO / "tests" / "cases" / "inputs"],
    "body": [REPO / "tests" / "cases" / "inputs"],
    "program": [REPO / "d2gc" / "library", REPO / "tests" / "cases" / "programs"],
}
SEED_SUFFIXES = {"yaml": (".yaml", ".yml"), "json": (".json",), "design": (".yaml", ".yml", ".json"),
                 "body": (".yaml", ".yml", ".json"), "program": (".d2g",)}
MAX_SEED_BYTES = 64_000


def _import_targets():
    from d2gc.diagnostics import DiagnosticError
    from d2gc.inputs.body import read_body
    from d2gc.inputs.design import read_design
    from d2gc.lang.parse import parse_program
    from d2gc.inputs.source import load_text
    return DiagnosticError, load_text, read_design, read_body, parse_program


_API = None


def one_input(data: bytes) -> None:
    """Run one input through its target; raises only for a finding."""
    DiagnosticError, load_text, read_design, read_body, parse_program = _API or _import_targets()
    if not data:
        return
    target = TARGETS[data[0] % len(TARGETS)]
    text = data[1:].decode("utf-8", errors="replace")
    try:
        if target == "program":
            program, problems = parse_program(text, "<fuzz>.d2g")
            assert program is not None or any(d.is_error for d in problems), "no program and no error"
            return
        doc, problems = load_text(text, "<fuzz>.json" if target == "json" else "<fuzz>.yaml")
        assert doc is not None or any(d.is_error for d in problems), "no document and no error"
        if doc is None:
            return
        if target in ("design", "yaml"):
            read_design(doc)
        if target in ("body", "yaml"):
            read_body(doc)
    except DiagnosticError:
        pass  # the documented exception for expected failures


def seeds() -> list[bytes]:
    out = []
    for index, target in enumerate(TARGETS):
        for folder in SEED_SOURCES[target]:
            if not folder.is_dir():
                continue
            for path in sorted(folder.rglob("*")):
                if path.is_file() and path.suffix.lower() in SEED_SUFFIXES[target]:
                    raw = path.read_bytes()
                    if len(raw) <= MAX_SEED_BYTES:
                        out.append(bytes([index]) + raw)
    return out


def _write_seeds(folder: Path) -> None:
    for n, seed in enumerate(seeds()):
        (folder / f"seed-{n:04d}").write_bytes(seed)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=int, default=60, help="total fuzzing time (default 60)")
    parser.add_argument("--input-timeout", type=int, default=5, help="seconds one input may take (default 5)")
    parser.add_argument("--artifacts", default=".", help="folder for crash-*/timeout-* files (default: here)")
    parser.add_argument("--replay", metavar="FILE", help="run one saved input and show what it raises")
    args = parser.parse_args(argv)
    if args.replay:
        one_input(Path(args.replay).read_bytes())
        print(f"{args.replay}: no finding")
        return 0
    try:
        import atheris
    except ImportError:
        print("atheris is not installed (pip install atheris): nothing fuzzed", file=sys.stderr)
        return 2
    global _API
    with atheris.instrument_imports(include=["d2gc", "yaml", "lark"]):
        _API = _import_targets()
    artifacts = Path(args.artifacts)
    artifacts.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="d2gc-fuzz-corpus-") as corpus:
        _write_seeds(Path(corpus))
        libfuzzer_args = [sys.argv[0], corpus, f"-max_total_time={args.seconds}",
                          f"-timeout={args.input_timeout}", "-rss_limit_mb=4096", "-print_final_stats=1",
                          f"-artifact_prefix={artifacts.resolve()}/"]
        atheris.Setup(libfuzzer_args, one_input)
        atheris.Fuzz()  # exits the process: 0 when the time is up with no finding
    return 0


if __name__ == "__main__":
    sys.exit(main())
