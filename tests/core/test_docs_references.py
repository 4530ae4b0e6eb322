"""Every `§` reference names a section of d2gc's construction notes (docs/construction/).

A reference is ``FILE.md §N`` (several sections may follow one file name on a line: ``bottoms.md §1.3(b),
§11.3``); FILE is a note in docs/construction/ and N one of its numbered headings. Inside the notes a
reference without a file name on its line points into the note itself. docs/construction/README.md
explains the form.
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
NOTES = REPO / "docs" / "construction"
SCANNED = ("d2gc", "tests", "bench", "docs")
TEXT_SUFFIXES = {".py", ".d2g", ".md", ".lark", ".yaml", ".yml", ".txt", ".toml", ".json", ".sh"}

SECTION = re.compile(r"§\s*(\d+(?:\.\d+)*)")
NOTE_NAME = re.compile(r"([A-Za-z_][\w-]*)\.md\b")
HEADING = re.compile(r"^#{1,6}\s+(\d+(?:\.\d+)*)\.?\s", re.MULTILINE)


@lru_cache(maxsize=None)
def headings(note: str) -> frozenset[str]:
    """The section numbers of docs/construction/<note>.md (empty when there is no such note)."""
    path = NOTES / f"{note}.md"
    if note == "README" or not path.is_file():
        return frozenset()
    return frozenset(HEADING.findall(path.read_text(encoding="utf-8")))


def _scanned_files():
    """The text files that may cite the notes (this test's own examples left out)."""
    for top in SCANNED:
        for path in sorted((REPO / top).rglob("*")):
            if path.is_file() and path.suffix in TEXT_SUFFIXES and "__pycache__" not in path.parts \
                    and path != Path(__file__).resolve():
                yield path


def references(path: Path):
    """(line number, note, section) of every `§` reference in a file; note None when unnamed."""
    own = path.stem if path.parent == NOTES else None
    for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
        for match in SECTION.finditer(line):
            names = NOTE_NAME.findall(line[:match.start()])
            yield number, (names[-1] if names else own), match.group(1)


def unresolved(path: Path, root: Path = REPO) -> list[str]:
    """The references of a file that name no note, or a section the note does not have."""
    where = path.relative_to(root)
    bad = []
    for number, note, section in references(path):
        if note is None:
            bad.append(f"{where}:{number}: §{section} names no note (write e.g. 'upper.md §{section}')")
        elif section not in headings(note):
            bad.append(f"{where}:{number}: {note}.md §{section} is not a heading of docs/construction/{note}.md")
    return bad


def test_every_section_reference_resolves_to_a_heading_of_the_notes():
    found = [ref for path in _scanned_files() for ref in references(path)]
    assert len(found) > 100, "the scan found almost no references: has the reference form changed?"
    bad = [line for path in _scanned_files() for line in unresolved(path)]
    assert not bad, "\n".join(bad)


def test_the_notes_the_code_cites_are_in_the_repository():
    for note in ("upper", "sleeves", "bottoms"):
        assert len(headings(note)) > 20, note
    assert (NOTES / "README.md").is_file()


@pytest.mark.parametrize("text,expected", [
    ("# see upper.md §7.4 and §2.6\n", []),
    ("# see upper.md §99\n", ["upper.md §99 is not a heading"]),
    ("# a bare §2.8\n", ["§2.8 names no note"]),
    ("# elsewhere.md §1\n", ["elsewhere.md §1 is not a heading"]),
    ("# bottoms.md §1.3(b), §11.3; sleeves.md §5 step 4\n", []),
])
def test_a_reference_is_checked_against_the_note_it_names(tmp_path, text, expected):
    path = tmp_path / "module.py"
    path.write_text(text)
    found = unresolved(path, root=tmp_path)
    assert len(found) == len(expected) and all(e in f for e, f in zip(expected, found)), found
