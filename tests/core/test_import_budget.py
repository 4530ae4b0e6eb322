"""What a command loads: only what it uses (a cold `d2gc` pays for every import)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "skirt-with-waistband.yaml"
HEAVY = ("numpy", "scipy", "shapely", "ezdxf", "svgwrite", "warp", "newton", "moderngl", "torch", "lark")


def _loaded_after(code: str) -> set[str]:
    script = f"import sys, io\n{code}\nimport json; print(json.dumps(sorted(sys.modules)))"
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300, check=True)
    return {name.split(".")[0] for name in json.loads(done.stdout.splitlines()[-1])}


def test_the_version_and_the_help_load_nothing_heavy():
    loaded = _loaded_after("from d2gc.cli import run\n"
                           "run(['--version'], io.StringIO(), io.StringIO())\n"
                           "run(['drape', '--help'], io.StringIO(), io.StringIO())")
    assert not loaded & set(HEAVY), sorted(loaded & set(HEAVY))


def test_the_version_and_the_top_level_help_load_only_the_command_registry():
    script = ("import io, json, sys\nfrom d2gc.cli import run\n"
              "run(['--version'], io.StringIO(), io.StringIO())\nrun(['--help'], io.StringIO(), io.StringIO())\n"
              "print(json.dumps(sorted(sys.modules)))")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300, check=True)
    loaded = json.loads(done.stdout.splitlines()[-1])
    assert {m for m in loaded if m.startswith("d2gc")} == {"d2gc", "d2gc.cli", "d2gc.cli.app", "d2gc.cli.commands"}
    assert "yaml" not in loaded


def test_a_json_only_compile_loads_no_drawing_library_and_no_simulator(tmp_path):
    loaded = _loaded_after("from d2gc.cli import run\n"
                           f"assert run(['compile', {str(EXAMPLE)!r}, '-o', {str(tmp_path)!r}, '--format', 'json'],"
                           " io.StringIO(), io.StringIO()) == 0")
    assert not loaded & {"ezdxf", "svgwrite", "warp", "newton", "moderngl", "torch"}
    assert (tmp_path / EXAMPLE.stem / f"{EXAMPLE.stem}_specification.json").is_file()


def test_the_drape_package_exports_load_on_first_use():
    loaded = _loaded_after("import d2gc.sim")
    assert "scipy" not in loaded and "shapely" not in loaded
    assert _loaded_after("from d2gc.sim import SimOptions\nassert SimOptions().max_frames == 2400") >= {"scipy"}
