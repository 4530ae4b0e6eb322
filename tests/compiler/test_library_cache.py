"""The parsed and checked library kept on disk (d2gc.lang.library_cache): a hit is the same
program, byte for byte in the output; an edited file, a damaged or foreign cache file and a
cache turned off all fall back to parsing, never to a failure or another output."""

from __future__ import annotations

import json
import os
import pickle
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from d2gc import pipeline
from d2gc.inputs.body import default_body
from d2gc.inputs.design import read_design
from d2gc.inputs.source import load_path
from d2gc.lang import library_cache
from d2gc.lang import modules as library
from d2gc.pattern import gcjson

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
EXAMPLE = EXAMPLES / "pencil-skirt.yaml"


@pytest.fixture
def fresh_process(monkeypatch, tmp_path):
    """This process's own caches emptied (as a new process starts), the disk cache in tmp_path."""
    monkeypatch.setattr(library, "_LOADED", {})
    monkeypatch.setattr(library, "_PARSED", {})
    monkeypatch.setattr(pipeline, "_CHECKED", {})
    monkeypatch.setenv("D2GC_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.delenv("D2GC_CACHE", raising=False)

    def restart() -> None:
        library._LOADED.clear()
        library._PARSED.clear()
        pipeline._CHECKED.clear()

    return restart


def _entry_and_roots(library_dir: Path | None = None):
    entry = library.BUILTIN_LIBRARY / library.ENTRY_FILE
    return entry, library.library_roots([library_dir] if library_dir else [])


def _compiled_json(library_dir: Path | None = None) -> str:
    """A skirt on a straight waistband (bands.d2g), compiled."""
    doc, _ = load_path(str(EXAMPLES / "skirt-with-waistband.yaml"))
    design, _ = read_design(doc)
    result = pipeline.compile_design(design, default_body(), library_dirs=[library_dir] if library_dir else ())
    assert result.ok, [d.code for d in result.diagnostics if d.is_error]
    return gcjson.dumps(result.pattern)


def _cache_files(tmp_path: Path) -> list[Path]:
    return sorted((tmp_path / "cache" / "library").glob("*.pickle"))


def _parsed_calls(monkeypatch) -> list[str]:
    calls: list[str] = []
    original = library._parse_new
    monkeypatch.setattr(library, "_parse_new", lambda path, display: calls.append(display) or original(path, display))
    return calls


def test_a_hit_is_the_same_program_and_the_same_bytes(fresh_process, tmp_path, monkeypatch):
    parsed = _parsed_calls(monkeypatch)
    first = _compiled_json()
    assert parsed and len(_cache_files(tmp_path)) == 1
    fresh_loaded = library.load(*_entry_and_roots())
    fresh_process()
    parsed.clear()
    stored = library_cache.read(*_entry_and_roots())
    assert stored is not None
    loaded, problems = stored
    assert sorted(loaded.modules) == sorted(fresh_loaded.modules)
    assert all(loaded.modules[name].program == fresh_loaded.modules[name].program for name in loaded.modules)
    assert _compiled_json() == first
    assert parsed == []  # the compile used the stored load: not one file parsed


def _user_library(tmp_path: Path) -> Path:
    """A --library folder replacing bands.d2g with a copy (so it is imported from there)."""
    folder = tmp_path / "mine"
    folder.mkdir()
    shutil.copy(library.BUILTIN_LIBRARY / "bands.d2g", folder / "bands.d2g")
    return folder


def test_a_changed_library_file_is_parsed_again_even_with_the_same_size_and_time(fresh_process, tmp_path,
                                                                                  monkeypatch):
    mine = _user_library(tmp_path)
    before = _compiled_json(mine)
    assert library_cache.read(*_entry_and_roots(mine)) is not None
    bands = mine / "bands.d2g"
    stat = bands.stat()
    text = bands.read_text(encoding="utf-8")
    assert "20 cm" in text
    bands.write_text(text.replace("20 cm", "21 cm", 1), encoding="utf-8")  # the same length
    os.utime(bands, ns=(stat.st_atime_ns, stat.st_mtime_ns))  # and the same modification time
    fresh_process()
    assert library_cache.read(*_entry_and_roots(mine)) is None
    parsed = _parsed_calls(monkeypatch)
    assert _compiled_json(mine) != before  # the band placed 1 cm further out
    assert "bands.d2g" in parsed
    assert library_cache.read(*_entry_and_roots(mine)) is not None  # written again for the new content
    bands.write_text(text, encoding="utf-8")
    fresh_process()
    assert _compiled_json(mine) == before


def test_a_library_file_added_where_an_import_looked_first_is_seen(fresh_process, tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    _compiled_json(mine)
    assert library_cache.read(*_entry_and_roots(mine)) is not None
    shutil.copy(library.BUILTIN_LIBRARY / "bands.d2g", mine / "bands.d2g")  # now found before the built-in one
    fresh_process()
    assert library_cache.read(*_entry_and_roots(mine)) is None
    loaded, _ = pipeline.load_checked(*_entry_and_roots(mine))
    assert "bands.d2g" in loaded.modules  # the user's file, by its display name in its root


@pytest.mark.parametrize("damage", ["truncated", "flipped byte", "not a cache file", "empty"])
def test_a_damaged_cache_file_is_ignored_and_rewritten(fresh_process, tmp_path, damage):
    first = _compiled_json()
    (path,) = _cache_files(tmp_path)
    raw = path.read_bytes()
    damaged = {"truncated": raw[: len(raw) // 2],
               "flipped byte": raw[:-10] + bytes([raw[-10] ^ 0xFF]) + raw[-9:],
               "not a cache file": b"hello",
               "empty": b""}[damage]
    path.write_bytes(damaged)
    fresh_process()
    assert library_cache.read(*_entry_and_roots()) is None
    assert _compiled_json() == first
    assert path.read_bytes() == raw  # the same entry written again
    fresh_process()
    assert library_cache.read(*_entry_and_roots()) is not None


class _Refused:
    """What a foreign cache file might hold: an object whose unpickling would run a command."""

    def __reduce__(self):
        return (os.system, ("echo should-never-run > /dev/null",))


def test_a_foreign_cache_file_with_a_valid_checksum_is_refused(fresh_process, tmp_path, monkeypatch):
    _compiled_json()
    (path,) = _cache_files(tmp_path)
    payload = pickle.dumps({"entry": "x", "loaded": _Refused()})
    path.write_bytes(library_cache.MAGIC + __import__("hashlib").sha256(payload).digest() + payload)
    ran = []
    monkeypatch.setattr(os, "system", lambda command: ran.append(command) or 0)
    fresh_process()
    assert library_cache.read(*_entry_and_roots()) is None
    assert ran == []


def test_the_cache_turned_off_writes_nothing_and_compiles_the_same(fresh_process, tmp_path, monkeypatch):
    first = _compiled_json()
    shutil.rmtree(tmp_path / "cache")
    monkeypatch.setenv("D2GC_CACHE", "0")
    fresh_process()
    assert library_cache.cache_folder() is None
    assert _compiled_json() == first
    assert not (tmp_path / "cache").exists()


def test_an_unusable_cache_folder_is_skipped(fresh_process, tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("D2GC_CACHE_DIR", str(blocker))
    first = _compiled_json()
    fresh_process()
    assert _compiled_json() == first
    assert blocker.read_text() == "not a folder"


def test_the_default_folder_is_the_users_cache_never_the_package(monkeypatch, tmp_path):
    monkeypatch.delenv("D2GC_CACHE_DIR", raising=False)
    monkeypatch.delenv("D2GC_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert library_cache.cache_folder() == tmp_path / "d2gc" / "library"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    folder = library_cache.cache_folder()
    assert folder == tmp_path / "home" / ".cache" / "d2gc" / "library"
    assert not folder.is_relative_to(Path(library_cache.__file__).resolve().parents[1])


def test_a_cold_compile_with_a_warm_cache_parses_nothing_and_writes_the_same_bytes(tmp_path):
    """Whole processes, as a user runs them: the second finds the cache, loads neither the parser
    (lark) nor the checker, and writes the same files."""
    env = {**os.environ, "D2GC_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("D2GC_CACHE", None)
    script = ("import io, json, sys\nfrom d2gc.cli import run\n"
              "code = run(sys.argv[1:], io.StringIO(), io.StringIO())\n"
              "print(json.dumps([code, sorted(sys.modules)]))")
    outputs = []
    for run_no in (1, 2):
        out = tmp_path / f"out{run_no}"
        done = subprocess.run([sys.executable, "-c", script, "compile", str(EXAMPLE), "-o", str(out),
                               "--format", "json"], capture_output=True, text=True, env=env, timeout=300, check=True)
        code, modules = json.loads(done.stdout.splitlines()[-1])
        assert code == 0
        outputs.append((modules, {p.name: p.read_bytes() for p in out.rglob("*") if p.is_file()}))
    assert "lark" in outputs[0][0] and "d2gc.lang.check" in outputs[0][0]
    assert "lark" not in outputs[1][0] and "d2gc.lang.check" not in outputs[1][0]  # no parser, no checker
    assert outputs[0][1] == outputs[1][1] and outputs[0][1]


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="file ownership is a POSIX notion")
def test_a_cache_folder_others_may_write_is_neither_read_nor_written(fresh_process, tmp_path, monkeypatch):
    first = _compiled_json()
    folder = tmp_path / "cache" / "library"
    (path,) = _cache_files(tmp_path)
    folder.chmod(0o777)
    fresh_process()
    parsed = _parsed_calls(monkeypatch)
    assert library_cache.read(*_entry_and_roots()) is None
    before = path.stat().st_mtime_ns
    assert _compiled_json() == first
    assert parsed and path.stat().st_mtime_ns == before  # parsed again, nothing written there
    folder.chmod(0o700)
    path.chmod(0o666)
    assert library_cache.read(*_entry_and_roots()) is None


def test_a_hit_shows_the_same_program_excerpts_in_its_diagnostics(tmp_path):
    """Excerpts come from the bytes read in the run: a hit reads (and hashes) every file it
    stands for, so an error in a program shows its line as after a parse."""
    program = tmp_path / "garment.d2g"
    program.write_text('# fails on purpose\ncomponent Garment() {\n  fail("boom")\n}\n', encoding="utf-8")
    env = {**os.environ, "D2GC_CACHE_DIR": str(tmp_path / "cache")}
    env.pop("D2GC_CACHE", None)
    reports = []
    for run_no in (1, 2):
        done = subprocess.run([sys.executable, "-m", "d2gc", "compile", str(EXAMPLE), "--program", str(program),
                               "-o", str(tmp_path / "out"), "--format", "json"],
                              capture_output=True, text=True, env=env, timeout=300, check=False)
        assert done.returncode == 1
        reports.append(done.stdout)
    assert '3 |   fail("boom")' in reports[0]
    assert reports[0] == reports[1]
    assert len(list((tmp_path / "cache" / "library").glob("*.pickle"))) == 1
