"""The file-system boundary (d2gc.files): what the safe reader and the safe writer refuse, and how."""

from __future__ import annotations

import os
import stat

import pytest

from d2gc.files import reading, writing
from d2gc.files.reading import FileRefused


def _refusal(call, *args, **kwargs) -> FileRefused:
    with pytest.raises(FileRefused) as caught:
        call(*args, **kwargs)
    return caught.value


# --- reading ----------------------------------------------------------------------------------

def test_the_size_is_checked_before_a_byte_is_read(tmp_path, monkeypatch):
    big = tmp_path / "big.yaml"
    with big.open("wb") as f:
        f.truncate(3_000_000)  # sparse: no disk used
    monkeypatch.setattr(reading.os, "read", lambda *a: pytest.fail("read a file over the limit"))
    refusal = _refusal(reading.read_file, big, 2_000_000)
    assert refusal.code == "file-too-large" and refusal.ctx == {"value": 3_000_000, "max": 2_000_000, "unit": "bytes"}


def test_a_file_that_grows_past_the_limit_while_read_is_refused(tmp_path, monkeypatch):
    f = tmp_path / "f.yaml"
    f.write_bytes(b"x" * 10)
    real_read = os.read
    monkeypatch.setattr(reading.os, "read", lambda fd, n: real_read(fd, n) or b"y" * n)  # endless
    assert _refusal(reading.read_file, f, 100).code == "file-too-large"


@pytest.mark.parametrize("path, code", [("/proc/self/status", "file-unreadable"), ("/dev/zero", "file-unreadable"),
                                        ("/nonexistent/x", "file-not-found"), ("a\x00b", "file-unreadable")])
def test_system_files_devices_and_impossible_names_are_refused(path, code):
    assert _refusal(reading.read_file, path, 1000).code == code


def test_what_was_read_is_recalled_and_nothing_else(tmp_path):
    f = tmp_path / "a.d2g"
    f.write_text("one")
    assert reading.read_file(f, 100) == b"one"
    f.write_text("two")  # changed after the read: the excerpt is of what was parsed
    assert reading.recall(f) == b"one" and reading.recall(tmp_path / "other.d2g") is None


def test_recall_keeps_within_its_budget(tmp_path, monkeypatch):
    monkeypatch.setattr(reading, "RECALL_BUDGET", 10)
    for name in "abc":
        (tmp_path / name).write_bytes(b"12345")
        reading.read_file(tmp_path / name, 100)
    assert reading.recall(tmp_path / "a") is None and reading.recall(tmp_path / "c") == b"12345"


def test_a_scan_keeps_links_inside_and_refuses_links_out_pipes_and_loops(tmp_path):
    root = tmp_path / "root"
    (root / "sub").mkdir(parents=True)
    (root / "sub" / "a.yaml").write_text("x")
    (root / "inside.yaml").symlink_to(root / "sub" / "a.yaml")
    (tmp_path / "secret.yaml").write_text("s")
    (root / "out.yaml").symlink_to(tmp_path / "secret.yaml")
    (root / "loop").symlink_to(root)  # a link to a folder: not followed, so no loop
    (root / "away").symlink_to(tmp_path)
    (root / "broken.yaml").symlink_to(root / "missing.yaml")
    os.mkfifo(root / "pipe.yaml")
    (root / ".yaml").write_text("no stem, no suffix")
    found = reading.scan_folder(root, (".yaml",))
    assert [p.relative_to(root).as_posix() for p in found.files] == ["inside.yaml", "sub/a.yaml"]
    assert {(os.path.basename(r.path), r.code) for r in found.refused} == {
        ("out.yaml", "file-link-refused"), ("broken.yaml", "file-not-found"), ("pipe.yaml", "file-unreadable")}


# --- writing ----------------------------------------------------------------------------------

@pytest.mark.parametrize("name, safe", [("..", "pattern"), ("...", "pattern"), ("a/b", "a_b"), ("a\\b", "a_b"),
                                        (".hidden", "hidden"), ("x\ny", "x_y"), ("é skirt", "é skirt"),
                                        ("con:", "con_"), ("", "pattern"), ("a" * 300, "a" * 200)])
def test_names_are_made_plain_file_names(name, safe):
    assert writing.safe_name(name) == safe


def test_a_target_outside_the_folder_or_with_a_path_in_its_name_is_refused(tmp_path):
    out = tmp_path / "out"
    assert _refusal(writing.write_file, out / ".." / "x.json", b"{}", folder=out).code == "output-path-refused"
    assert _refusal(writing.write_file, out / "a\nb.json", b"{}", folder=out).code == "output-path-refused"
    assert not (tmp_path / "x.json").exists()


def test_a_write_is_atomic_and_leaves_no_temporary_file(tmp_path, monkeypatch):
    target = tmp_path / "out" / "x.json"
    writing.write_file(target, b"old", folder=tmp_path / "out")

    def fail(*args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(writing.os, "fsync", fail)
    assert _refusal(writing.write_file, target, b"new", folder=tmp_path / "out").code == "output-write-failed"
    assert target.read_bytes() == b"old" and sorted(p.name for p in target.parent.iterdir()) == ["x.json"]


def test_a_write_the_system_takes_in_parts_still_writes_every_byte(tmp_path, monkeypatch):
    real_write = os.write
    monkeypatch.setattr(writing.os, "write", lambda fd, data: real_write(fd, bytes(data[:7])))
    data = bytes(range(256)) * 40
    target = writing.write_file(tmp_path / "out" / "x.json", data, folder=tmp_path / "out")
    assert target.read_bytes() == data and sorted(p.name for p in target.parent.iterdir()) == ["x.json"]


def test_a_folder_made_for_an_output_is_checked_again_once_made(tmp_path, monkeypatch):
    checked = []
    real_check = writing.check_target
    monkeypatch.setattr(writing, "check_target", lambda *a, **k: checked.append(a[0]) or real_check(*a, **k))
    writing.write_file(tmp_path / "new" / "deeper" / "x.json", b"{}", folder=tmp_path)
    assert len(checked) == 2  # before the folders existed and after: a link may have raced their making
    writing.write_file(tmp_path / "new" / "deeper" / "y.json", b"{}", folder=tmp_path)
    assert len(checked) == 3  # an existing folder: nothing made, nothing to check twice


def test_an_input_is_recognised_through_another_name(tmp_path):
    data = tmp_path / "d.yaml"
    data.write_text("design: {}")
    (tmp_path / "alias.yaml").hardlink_to(data)
    refusal = _refusal(writing.write_file, tmp_path / "alias.yaml", b"x", folder=tmp_path, inputs=[data])
    assert refusal.code == "output-overwrites-input" and data.read_text() == "design: {}"


def test_modes(tmp_path):
    previous = os.umask(0o077)
    try:
        writing.write_file(tmp_path / "private.json", b"{}", folder=tmp_path)
    finally:
        os.umask(previous)
    assert stat.S_IMODE((tmp_path / "private.json").stat().st_mode) == 0o600  # the umask still narrows


def test_a_batchs_inputs_are_stated_once_not_once_per_output(tmp_path, monkeypatch):
    inputs = []
    for k in range(200):
        inputs.append(tmp_path / f"d{k}.yaml")
        inputs[-1].write_text("design: {}")
    run = writing.Protected(inputs)
    calls = []
    real_stat = os.stat
    monkeypatch.setattr(writing.os, "stat", lambda p, *a, **k: calls.append(p) or real_stat(p, *a, **k))
    outputs = []
    for k in range(200):
        outputs.append(tmp_path / "out" / f"p{k}.json")
        writing.write_file(outputs[-1], b"{}", folder=tmp_path / "out", inputs=run.plus([inputs[k]]))
    for k, output in enumerate(outputs):  # a second run into the same folder: every target exists
        writing.write_file(output, b"{}", folder=tmp_path / "out", inputs=run.plus([inputs[k]]))
    assert len(calls) <= 2 * len(inputs) + 8 * len(outputs)  # comparing every pair would be 80,000 stats
    assert run.match(tmp_path / "d7.yaml") == str(tmp_path / "d7.yaml")


def test_a_link_in_the_output_folder_is_judged_by_where_it_leads(tmp_path):
    out, away = tmp_path / "out", tmp_path / "away.json"
    out.mkdir()
    away.write_text("keep")
    given = out / "design.yaml"  # an input inside the folder: the link to it is refused as that input
    given.write_text("design: {}")
    (out / "outside.json").symlink_to(away)
    (out / "inner.json").symlink_to(out / "real.json")
    (out / "real.json").write_text("real")
    (out / "given.json").symlink_to(given)
    outside = _refusal(writing.write_file, out / "outside.json", b"x", folder=out)
    assert outside.code == "output-path-refused" and "lies outside the output folder" in outside.message
    inner = _refusal(writing.write_file, out / "inner.json", b"x", folder=out)
    assert inner.code == "output-path-refused" and "is a link" in inner.message
    assert _refusal(writing.write_file, out / "given.json", b"x", folder=out, inputs=[given]).code == \
        "output-overwrites-input"
    assert away.read_text() == "keep" and (out / "real.json").read_text() == "real"
    assert given.read_text() == "design: {}"


def test_a_target_named_dot_dot_is_resolved_not_taken_as_a_name(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    refusal = _refusal(writing.write_file, os.path.join(str(out), ".."), b"x", folder=out, named_by_user=True)
    assert refusal.code == "output-path-refused"


def test_an_output_folder_that_is_a_file_is_a_write_failure(tmp_path):
    (tmp_path / "out").write_text("a file")
    refusal = _refusal(writing.write_file, tmp_path / "out" / "x.json", b"{}", folder=tmp_path)
    assert refusal.code == "output-write-failed" and "File exists" in refusal.message
    assert (tmp_path / "out").read_text() == "a file"


def _layout(tmp_path):
    """An output folder with a subfolder of each kind: a plain one, a link to a folder inside, a
    link to a folder outside, a file where a folder would be, and a link to an input."""
    out, away = tmp_path / "out", tmp_path / "away"
    (out / "plain" / "deeper").mkdir(parents=True)
    (out / "real").mkdir()
    away.mkdir()
    (out / "inner").symlink_to(out / "real")
    (out / "outer").symlink_to(away)
    (out / "file").write_text("a file")
    (out / "plain" / "kept.json").write_text("old")
    given = tmp_path / "design.yaml"
    given.write_text("design: {}")
    (out / "plain" / "given.json").symlink_to(given)
    (out / "plain" / "twin.json").hardlink_to(given)
    return out, given


@pytest.mark.parametrize("where, expected", [
    ("plain/new.json", None),
    ("plain/deeper/new.json", None),
    ("missing/deeper/new.json", None),
    ("plain/kept.json", "file"),
    ("file/new.json", None),  # not a folder: the write fails, the check has nothing to refuse
    ("inner/new.json", ("output-path-refused", "is a link; outputs are not written through linked folders")),
    ("inner/deeper/new.json", ("output-path-refused", "is a link; outputs are not written through linked folders")),
    ("outer/new.json", ("output-path-refused", "lies outside the output folder")),
    ("plain/given.json", ("output-path-refused", "lies outside the output folder")),  # a link to the input
    ("plain/twin.json", ("output-overwrites-input", "refusing to overwrite the input file")),
    ("plain/../../escape.json", ("output-path-refused", "lies outside the output folder")),
])
def test_a_target_below_the_output_folder_is_judged_by_every_folder_on_the_way(tmp_path, where, expected):
    out, given = _layout(tmp_path)
    target = out / where
    for real_folder in (None, os.path.realpath(out)):  # resolved here, or once by a caller for many files
        for looked in ((), (writing.look_at(target),) if "file/" not in where else ()):
            kwargs = {"real_folder": real_folder, **({"looked": looked[0]} if looked else {})}
            if isinstance(expected, tuple):
                refusal = _refusal(writing.check_target, target, out, [given], **kwargs)
                assert (refusal.code, expected[1] in refusal.message) == (expected[0], True), refusal.message
            else:
                found = writing.check_target(target, out, [given], **kwargs)
                assert (found is not None and stat.S_ISREG(found.st_mode)) if expected else found is None

