import shutil
from pathlib import Path

import pytest


HERE = Path(__file__).resolve().parent
TUBE_LIBRARY = HERE / "fixtures" / "tube_library"


@pytest.fixture
def tube_library(tmp_path: Path) -> Path:
    """A copy of the small one-garment library (a tube skirt for meta.bottom Skirt2)."""
    folder = tmp_path / "tube_library"
    shutil.copytree(TUBE_LIBRARY, folder)
    return folder


@pytest.fixture
def broken_tube_library(tube_library: Path) -> Path:
    """The tube library with a height that is zero at skirt.length's minimum (-0.2)."""
    parts = tube_library / "tube_parts.d2g"
    text = parts.read_text(encoding="utf-8")
    broken = text.replace("design.skirt.length * body._leg_length + 10 cm",
                          "(design.skirt.length + 0.2) * body._leg_length")
    assert broken != text
    parts.write_text(broken, encoding="utf-8")
    return tube_library
