"""write_outputs: atomic writes, refusal of invalid patterns and of overwriting inputs, the invalid marker."""

from __future__ import annotations

import json
import os
from dataclasses import replace

from d2gc.pattern import emit
from d2gc.pattern.emit import EMITTERS, write_outputs
from d2gc.pattern.gcjson import dumps, read_pattern
from d2gc.pattern.ir import Edge
from pattern_io_support import CORPUS, load, need_shared, next_float_up, two_squares


def _broken():
    pattern = two_squares()
    back = pattern.panels[1]
    return replace(pattern, panels=(pattern.panels[0], replace(back, edges=back.edges[:3] + (Edge(1, 2),))))


def test_writes_every_format(tmp_path):
    result = write_outputs(two_squares(), tmp_path / "out", ["json", "svg", "dxf"])
    assert result.ok and result.diagnostics == []
    assert sorted(p.name for p in result.written) == ["two_pattern.dxf", "two_pattern.svg", "two_specification.json"]
    for path in result.written:
        assert path.read_bytes() == EMITTERS[path.suffix[1:]].emit(two_squares()).data
    assert sorted(os.listdir(tmp_path / "out")) == sorted(p.name for p in result.written)  # no temp files left


def test_invalid_pattern_is_refused_and_nothing_is_written(tmp_path):
    result = write_outputs(_broken(), tmp_path, ["json", "svg"])
    assert not result.ok and result.written == ()
    assert "output-invalid-pattern" in [d.code for d in result.diagnostics]
    assert "pattern-loop-broken" in [d.code for d in result.diagnostics]
    assert list(tmp_path.iterdir()) == []


def test_allow_invalid_writes_with_a_marker(tmp_path):
    result = write_outputs(_broken(), tmp_path, ["json", "dxf"], allow_invalid=True)
    assert len(result.written) == 2 and not result.ok  # the validation errors are still reported
    spec = json.loads((tmp_path / "two_specification.json").read_text())
    assert spec["d2gc"]["valid"] is False and "pattern-loop-broken" in spec["d2gc"]["errors"]
    assert list(spec)[:4] == ["pattern", "parameters", "parameter_order", "properties"]
    _, diagnostics = read_pattern(json.dumps(spec), "two_specification.json")
    assert "pattern-marked-invalid" in [d.code for d in diagnostics]


def test_never_overwrites_an_input(tmp_path):
    source = tmp_path / "two_specification.json"
    source.write_text(dumps(two_squares()))
    pattern, _ = read_pattern(source.read_text(), str(source))
    before = source.read_bytes()
    result = write_outputs(pattern, tmp_path, ["json"])  # provenance names the file
    assert [d.code for d in result.diagnostics] == ["output-overwrites-input"] and result.written == ()
    result = write_outputs(two_squares(), tmp_path, ["json"], inputs=[source])  # explicit inputs too
    assert [d.code for d in result.diagnostics] == ["output-overwrites-input"]
    assert source.read_bytes() == before


def test_unknown_format_and_unwritable_folder(tmp_path):
    result = write_outputs(two_squares(), tmp_path, ["json", "png"])
    assert [d.code for d in result.diagnostics] == ["output-format-unknown"] and result.diagnostics[0].ctx["value"] == "png"
    blocker = tmp_path / "file"
    blocker.write_text("x")
    result = write_outputs(two_squares(), blocker / "sub", ["json"])
    assert [d.code for d in result.diagnostics] == ["output-write-failed"] and result.written == ()


def test_failed_write_leaves_old_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "two_specification.json"
    target.write_text("old")

    def refuse(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(emit.os, "replace", refuse)
    result = write_outputs(two_squares(), tmp_path, ["json"])
    assert [d.code for d in result.diagnostics] == ["output-write-failed"]
    assert target.read_text() == "old" and sorted(os.listdir(tmp_path)) == ["two_specification.json"]


def test_existing_output_is_replaced_atomically(tmp_path):
    target = tmp_path / "two_pattern.svg"
    target.write_text("stale")
    result = write_outputs(two_squares(), tmp_path, ["svg"])
    assert result.ok and target.read_bytes() == EMITTERS["svg"].emit(two_squares()).data


def test_the_verdict_and_bytes_do_not_see_last_bit_differences(tmp_path):
    """A self-intersecting pattern (GarmentCode's dev_1085) and the same one float higher, as
    another machine's libm or BLAS may build it: word-for-word the same diagnostics (the
    crossing reported moved by centimetres before) and the same bytes."""
    need_shared()
    pattern = load(CORPUS / "random" / "dev_1085" / "specification.json")
    first = write_outputs(pattern, tmp_path / "a", ["json", "svg", "dxf"], allow_invalid=True)
    second = write_outputs(next_float_up(pattern), tmp_path / "b", ["json", "svg", "dxf"], allow_invalid=True)
    assert "pattern-self-intersection" in {d.code for d in first.diagnostics}
    assert [d.message for d in second.diagnostics] == [d.message for d in first.diagnostics]
    assert len(first.written) == 3
    for a, b in zip(first.written, second.written):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_write_outputs_looks_at_each_target_and_the_folder_once(tmp_path, monkeypatch):
    within = tmp_path / "out"
    write_outputs(two_squares(), within / "two", ["json", "svg"], within=within)  # the files exist now
    looked, resolved = [], []
    real_lstat, real_realpath = os.lstat, os.path.realpath
    monkeypatch.setattr(os, "lstat", lambda p, *a, **k: looked.append(os.fspath(p)) or real_lstat(p, *a, **k))
    monkeypatch.setattr(os.path, "realpath", lambda p, *a, **k: resolved.append(os.fspath(p)) or
                        real_realpath(p, *a, **k))
    result = write_outputs(two_squares(), within / "two", ["json", "svg"], within=within)
    assert result.ok and len(result.written) == 2
    assert resolved == [str(within)]
    for target in result.written:
        assert looked.count(str(target)) == 1
    assert looked.count(str(within / "two")) == 2  # the folder on the way, once for each file
