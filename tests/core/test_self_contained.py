"""The installed package needs nothing outside itself: no path into ../shared (GarmentCode's reference
material beside the repository), and every data file it reads is declared as package data."""

from __future__ import annotations

import fnmatch
import re
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PACKAGE = REPO / "d2gc"
# ../shared, /work/shared, or "shared" as a path component in a Python path expression
SHARED_PATH = re.compile(r"""(?:\.\./|/work/)shared\b|["']shared["']""")


def _package_files():
    return [p for p in sorted(PACKAGE.rglob("*")) if p.is_file() and "__pycache__" not in p.parts]


def shared_mentions(text: str) -> list[str]:
    return [line.strip() for line in text.splitlines() if SHARED_PATH.search(line)]


def test_nothing_in_the_package_points_into_shared():
    found = {str(p.relative_to(REPO)): hits for p in _package_files() if p.suffix != ".xz"
             for hits in [shared_mentions(p.read_text(encoding="utf-8", errors="replace"))] if hits}
    assert not found, found


def test_the_pattern_catches_the_ways_of_writing_the_path():
    assert shared_mentions('DEFAULT = ROOT / ".." / "shared" / "bodies"')
    assert shared_mentions("see ../shared/garmentcode/bodies/mean_all.obj")
    assert shared_mentions("/work/shared/reference/construction/upper.md")
    assert not shared_mentions("the shared vertex of two edges; a shared parity measure")


def test_every_data_file_of_the_package_is_declared_package_data():
    config = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
    globs = config["tool"]["setuptools"]["package-data"]["*"]
    data = [p for p in _package_files() if p.suffix != ".py"]
    undeclared = [str(p.relative_to(REPO)) for p in data if not any(fnmatch.fnmatch(p.name, g) for g in globs)]
    assert data and not undeclared, undeclared
    assert (PACKAGE / "sim" / "bodies" / "mean_all.obj.xz").is_file()
    assert (PACKAGE / "sim" / "bodies" / "LICENSE").read_text().startswith("MIT License")
