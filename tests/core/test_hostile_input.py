"""Hostile input (issue 23): links and special files in scanned folders, outputs outside -o or over
inputs, alias bombs, deep programs, odd import paths, drape options and sizes. Each test is one
reproduction of the issue; the ones that used to hang run the command in a child process with a
time limit, so that a regression fails instead of stopping the suite."""

from __future__ import annotations

import hashlib
import json
import os
import resource
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from d2gc.diagnostics.render import format_text

SKIRT = "design:\n  meta: {bottom: Skirt2}\n  skirt: {length: 0.3}\n"
SECRET = "d2gc_test_secret_value_4711"


#: the address space a child command may take: the issue's 1 GB (a regression that reads /dev/zero
#: or expands an alias bomb fails here instead of exhausting the machine's memory)
CHILD_MEMORY = 1 << 30


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (CHILD_MEMORY, CHILD_MEMORY))


def _child(*argv: str, cwd: Path, env: dict | None = None, timeout: float = 60) -> subprocess.CompletedProcess:
    """``python -m d2gc ARGV`` in ``cwd`` within 1 GB, killed (and failed) past ``timeout`` seconds."""
    return subprocess.run([sys.executable, "-m", "d2gc", *argv], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env={**os.environ, **(env or {})}, preexec_fn=_limit_memory)


def _codes(report: str) -> list[str]:
    return [d["code"] for f in json.loads(report)["files"] for d in f["diagnostics"]]


def _hashes(root: Path) -> dict[str, str]:
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file() and not p.is_symlink()}


# --- 1, 9: links and special files are not read ------------------------------------------------

def test_a_link_to_the_environment_in_a_checked_folder_is_refused_and_never_shown(tmp_path):
    folder = tmp_path / "L"
    folder.mkdir()
    (folder / "x.d2g").symlink_to("/proc/self/environ")
    r = _child("check", "L", "--format", "json", cwd=tmp_path, env={"D2GC_TEST_SECRET": SECRET})
    assert SECRET not in r.stdout + r.stderr
    assert r.returncode == 1 and _codes(r.stdout) == ["file-link-refused"]


@pytest.mark.parametrize("command", [("validate",), ("lint", "--no-corners", "--format", "json"),
                                     ("compile", "-o", "out")])
def test_a_link_out_of_a_scanned_folder_is_refused_by_every_reader(tmp_path, command):
    secret = tmp_path / "secret.yaml"
    secret.write_text(f"token: {SECRET}\n")
    folder = tmp_path / "lib"
    folder.mkdir()
    (folder / "x.yaml").symlink_to(secret)
    (folder / "y.d2g").symlink_to(secret)
    r = _child(command[0], "lib", *command[1:], cwd=tmp_path)
    assert SECRET not in r.stdout + r.stderr
    assert "file-link-refused" in r.stdout + r.stderr and r.returncode in (1, 2)


def test_a_link_that_stays_inside_the_folder_is_read(tmp_path):
    folder = tmp_path / "lib"
    (folder / "sub").mkdir(parents=True)
    (folder / "sub" / "real.yaml").write_text(SKIRT)
    (folder / "alias.yaml").symlink_to(folder / "sub" / "real.yaml")
    r = _child("validate", "lib", "--format", "json", cwd=tmp_path)
    assert r.returncode == 0, r.stdout
    assert sorted(f["path"] for f in json.loads(r.stdout)["files"]) == ["lib/alias.yaml", "lib/sub/real.yaml"]


@pytest.mark.parametrize("command", [("lint", "F", "--no-corners"), ("check", "F"), ("check", "F/p.d2g"),
                                     ("validate", "F/p.yaml")])
def test_a_named_pipe_is_refused_not_waited_on(tmp_path, command):
    (tmp_path / "F").mkdir()
    os.mkfifo(tmp_path / "F" / "p.d2g")
    os.mkfifo(tmp_path / "F" / "p.yaml")
    r = _child(*command, cwd=tmp_path, timeout=30)
    assert r.returncode == 2 and "not a regular file" in r.stdout + r.stderr


@pytest.mark.parametrize("command", [("check",), ("validate",), ("compile", "--program")])
def test_a_device_is_refused_before_reading(tmp_path, command):
    args = ["compile", str(tmp_path / "d.yaml"), "--program", "/dev/zero", "-o", "out"] \
        if command[0] == "compile" else [command[0], "/dev/zero"]
    (tmp_path / "d.yaml").write_text(SKIRT)
    r = _child(*args, cwd=tmp_path, timeout=30)
    assert r.returncode == 2 and "file-unreadable" in r.stdout + r.stderr


def test_an_excerpt_is_never_read_again_from_the_working_directory(tmp_path, cli, monkeypatch):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "broken.d2g").write_text("fn f(x: ratio) -> ratio = x +\n")
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "elsewhere" / "broken.d2g").write_text(f"{SECRET}\n")  # same display name, another file
    monkeypatch.chdir(tmp_path / "elsewhere")
    r = cli("check", str(tmp_path / "lib" / "broken.d2g"))
    assert r.code == 1 and SECRET not in r.out and "fn f(x: ratio)" in r.out


# --- 2, 4, 10: outputs stay inside -o and never replace an input ---------------------------------

def _outside(root: Path, out: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*") if p.is_file() and out not in p.parents}


def test_a_pattern_named_dot_dot_is_written_inside_the_output_folder(tmp_path, cli, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "design.yaml").write_text(SKIRT)
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "...yaml").write_text(SKIRT)
    before = _outside(tmp_path, tmp_path / "out")
    assert cli("compile", "sub/../design.yaml", "-o", "out/deep").code == 0
    assert cli("compile", "lib", "-o", "out/lib").code == 0
    assert _outside(tmp_path, tmp_path / "out") == before
    assert {p.parent.name for p in (tmp_path / "out").rglob("*.json")} == {tmp_path.name, "design"}


def test_no_input_of_a_run_is_changed_and_nothing_is_written_outside_the_output(tmp_path, cli, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.yaml").write_text(SKIRT)
    (tmp_path / "d.yaml").write_text(SKIRT)
    (tmp_path / "out" / "a").mkdir(parents=True)
    (tmp_path / "out" / "a" / "a_specification.json").write_text(SKIRT)  # a design where an output goes
    (tmp_path / "out" / "d").mkdir()
    assert cli("body", "--example", "-o", "out/d/d_specification.json").code == 0
    library = Path(__file__).resolve().parents[2] / "d2gc" / "library"
    (tmp_path / "out" / "d" / "d_pattern.svg").write_text((library / "garment.d2g").read_text())
    (tmp_path / "lib").mkdir()
    for f in library.glob("*.d2g"):
        (tmp_path / "lib" / f.name).write_text(f.read_text())
    before = _hashes(tmp_path)
    runs = [("compile", "a.yaml", "out/a/a_specification.json", "-o", "out"),
            ("compile", "d.yaml", "--body", "out/d/d_specification.json", "-o", "out"),
            ("compile", "d.yaml", "--program", "out/d/d_pattern.svg", "-o", "out"),
            ("lint", "lib", "--no-corners", "-o", "lib/garment.d2g"),
            ("normalize", "a.yaml", "-o", "a.yaml")]
    for argv in runs:
        assert cli(*argv).code == 2, argv
    after = _hashes(tmp_path)
    assert {k: v for k, v in after.items() if k in before} == before
    assert {k for k in after if k not in before and not k.startswith("out/")} == set()


@pytest.mark.parametrize("kind", ["folder", "pipe", "device", "link"])
def test_an_output_file_that_is_not_a_regular_file_is_refused(tmp_path, kind):
    target = tmp_path / "target"
    if kind == "folder":
        target.mkdir()
    elif kind == "pipe":
        os.mkfifo(target)
    elif kind == "link":
        (tmp_path / "elsewhere.json").write_text("keep")
        target.symlink_to(tmp_path / "elsewhere.json")
    else:  # a null device of the test's own: a regression must not replace the machine's /dev/null
        try:
            os.mknod(target, stat.S_IFCHR | 0o666, os.makedev(1, 3))
        except PermissionError:
            pytest.skip("making a device node needs root")
    r = _child("schema", "design", "-o", str(target), cwd=tmp_path, timeout=30)
    assert r.returncode == 2 and "internal error" not in r.stderr
    if kind == "device":
        assert stat.S_ISCHR(os.lstat(target).st_mode)
    if kind == "link":
        assert (tmp_path / "elsewhere.json").read_text() == "keep" and target.is_symlink()


def test_compile_does_not_write_through_a_linked_subfolder(tmp_path, cli, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "skirt.yaml").write_text(SKIRT)
    (tmp_path / "victim").mkdir()
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "skirt").symlink_to(tmp_path / "victim")
    r = cli("compile", "skirt.yaml", "-o", "out", "--diagnostics", "json")
    assert r.code == 2 and "output-path-refused" in _codes(r.out)
    assert list((tmp_path / "victim").iterdir()) == []


def test_a_new_output_is_0644_whatever_the_umask_and_a_replaced_one_loses_execute_bits(tmp_path, cli):
    previous = os.umask(0)
    try:
        assert cli("schema", "design", "-o", str(tmp_path / "new.json")).code == 0
        old = tmp_path / "old.json"
        old.write_text("old")
        old.chmod(0o4755)
        assert cli("schema", "design", "-o", str(old)).code == 0
    finally:
        os.umask(previous)
    assert stat.S_IMODE((tmp_path / "new.json").stat().st_mode) == 0o644
    assert stat.S_IMODE(old.stat().st_mode) == 0o644


# --- 3: YAML aliases that contain themselves -------------------------------------------------------

@pytest.mark.parametrize("text", ["design: &a [*a, *a]\n", "design: &a {x: *a, y: *a}\n",
                                  "unused: &a [*a, *a]\ndesign:\n  meta: {bottom: Skirt2}\n"])
def test_an_alias_inside_its_own_anchor_is_refused_at_once(tmp_path, text):
    (tmp_path / "bomb.yaml").write_text(text)
    r = _child("validate", "bomb.yaml", "--format", "json", cwd=tmp_path, timeout=30)
    assert r.returncode == 1 and _codes(r.stdout) == ["input-too-many-nodes"]


# --- 6: the parser and the checker at depth; import paths -----------------------------------------

def _nested(kind: str, n: int) -> str:
    if kind == "sum":
        return "fn f(x: ratio) -> ratio = " + " + ".join(["x"] * n) + "\n"
    e = "1" if kind == "if" else "x"
    for i in range(n):
        e = f"if x > {i} then {e} else 0" if kind == "if" else f"g({e})"
    return "fn g(x: ratio) -> ratio = x\nfn f(x: ratio) -> ratio = " + e + "\n"


@pytest.mark.parametrize("kind, n", [("sum", 500), ("if", 300), ("call", 300)])
def test_moderately_deep_programs_are_checked(tmp_path, cli, kind, n):
    (tmp_path / "deep.d2g").write_text(_nested(kind, n))
    r = cli("check", str(tmp_path / "deep.d2g"))
    assert r.code == 0 and "internal error" not in r.err, r.out + r.err


def test_a_program_nested_past_the_limit_is_a_diagnostic(tmp_path, cli):
    (tmp_path / "deep.d2g").write_text(_nested("sum", 5000))
    r = cli("check", str(tmp_path / "deep.d2g"), "--format", "json")
    assert r.code == 1 and _codes(r.out) == ["program-too-deep"]


@pytest.mark.parametrize("path", ["a\x00b.d2g", "a" * 300 + ".d2g", "d/" * 600 + "x.d2g", "a\nb.d2g"])
def test_an_import_path_no_file_can_have_is_a_diagnostic(tmp_path, cli, path):
    escaped = path.replace("\n", "\\n")
    (tmp_path / "p.d2g").write_text(f'import "{escaped}" as a\n')
    r = cli("check", str(tmp_path / "p.d2g"), "--format", "json")
    assert r.code == 1 and _codes(r.out) == ["import-path-invalid"]


# --- 8: diagnostics of one file are rendered without splitting it each time -----------------------

class _CountingText(str):
    splits = 0

    def splitlines(self, keepends=False):
        type(self).splits += 1
        return super().splitlines(keepends)


def test_many_diagnostics_of_one_source_split_it_once():
    from d2gc.diagnostics import Location, make

    source = _CountingText("".join(f"k{i}: 1\n" for i in range(200)))
    diags = [make("duplicate-key", "twice", Location("d.yaml", i + 1, 1, i + 1, 3)) for i in range(200)]
    rendered = [format_text(d, source) for d in diags]
    assert _CountingText.splits == 1 and "k199: 1" in rendered[-1]


def test_control_characters_of_a_source_line_are_not_printed():
    from d2gc.diagnostics import Location, make

    shown = format_text(make("yaml-syntax", "bad", Location("d.yaml", 1, 3, 1, 4)), "a: \x1b[2Jb\u202e\tc\r\n")
    assert "\x1b" not in shown and "\r" not in shown and "\u202e" not in shown
    assert "1 | a: \ufffd[2Jb\ufffd\tc\n" in shown + "\n"


# --- 7: drape options, mesh size, the layer pass, names in the OBJ --------------------------------

@pytest.mark.parametrize("option", [("--resolution", "0"), ("--resolution", "nan"), ("--resolution", "inf"),
                                    ("--resolution", "-1"), ("--frames", "-5"), ("--frames", "0")])
def test_drape_options_out_of_range_are_usage_errors(tmp_path, cli, option):
    (tmp_path / "x.yaml").write_text("x: 1\n")  # read only if the options pass
    r = cli("drape", str(tmp_path / "x.yaml"), *option, "-o", str(tmp_path / "out"))
    assert r.code == 2 and option[0] in r.err and not (tmp_path / "out").exists()


_BUDGET_SCRIPT = """
import math, resource, sys
resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))  # the issue's 1 GB
from d2gc.pattern.ir import Edge, Panel, Pattern
from d2gc.sim.drape import mesh_for_drape
def polygon(name, points):
    return Panel(name, tuple(points), tuple(Edge(i, (i + 1) % len(points)) for i in range(len(points))),
                 (0.0, 100.0, 20.0), (0.0, 0.0, 0.0))
big = polygon("big", [(0.0, 0.0), (10000.0, 0.0), (10000.0, 10000.0), (0.0, 10000.0)])
n = 20000
round_ = polygon("round", [(3200 * math.cos(2 * math.pi * k / n), 3200 * math.sin(2 * math.pi * k / n))
                           for k in range(n)])
for panel, resolution in ((big, 1.0), (round_, 1.0), (polygon("small", [(0, 0), (50, 0), (50, 50), (0, 50)]), 0.01)):
    meshed = mesh_for_drape(Pattern("p", (panel,), ()), resolution)
    print(meshed.reason, [d.code for d in meshed.failures])
"""


def test_a_mesh_over_the_vertex_budget_is_refused_before_meshing(tmp_path):
    r = subprocess.run([sys.executable, "-c", _BUDGET_SCRIPT], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.splitlines() == ["meshing ['drape-mesh-too-large']"] * 3


def test_the_layer_pass_compares_only_panels_that_lie_close(monkeypatch):
    from d2gc.pattern.ir import Edge, Panel, Pattern
    from d2gc.sim import layers
    from d2gc.sim.mesh import mesh_pattern

    square = ((0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0))
    panels = tuple(Panel(f"p{k}", square, tuple(Edge(i, (i + 1) % 4) for i in range(4)),
                         (10.0 * (k % 40), 10.0 * (k // 40), 20.0), (0.0, 0.0, 0.0)) for k in range(400))
    garment = mesh_pattern(Pattern("many", panels, ()), 4.0)
    calls = []
    depth = layers._depth
    monkeypatch.setattr(layers, "_depth", lambda *a: calls.append(1) or depth(*a))
    assert layers.overlapping_pairs(garment) == []
    assert len(calls) <= 4 * len(panels)  # every pair of 400 coplanar panels would be 159,600 calls


def test_a_panel_name_with_a_line_break_stays_one_obj_group():
    import numpy as np

    from d2gc.pattern.ir import Edge, Panel, Pattern
    from d2gc.sim.export import obj_text
    from d2gc.sim.mesh import mesh_pattern

    square = ((0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0))
    panel = Panel("front\nf 1/1 1/1 1/1 evil", square, tuple(Edge(i, (i + 1) % 4) for i in range(4)),
                  (0.0, 100.0, 20.0), (0.0, 0.0, 0.0))
    garment = mesh_pattern(Pattern("p", (panel,), ()), 5.0)
    lines = obj_text(garment, np.asarray(garment.positions()) / 100).splitlines()
    groups = [line for line in lines if line.startswith("g ")]
    assert groups == ["g front_f_1/1_1/1_1/1_evil"]
    assert all(line.split()[0] in ("#", "v", "vt", "g", "f") for line in lines)
    faces = [line for line in lines if line.startswith("f ")]
    assert len(faces) == len(garment.triangles())


def test_a_document_with_too_many_values_is_refused_before_it_is_composed(monkeypatch):
    import yaml

    from d2gc.inputs import source

    def compose(*args, **kwargs):
        raise AssertionError("composed a document that the event count refuses")

    monkeypatch.setattr(yaml, "compose", compose)
    doc, problems = source.load_text("design: [" + ",".join(["1"] * 250_000) + "]\n", "big.yaml")
    assert doc is None and [d.code for d in problems] == ["input-too-many-nodes"]
    assert problems[0].location.line == 1 and problems[0].location.column > 2 * source.MAX_NODES


@pytest.mark.parametrize("name", ['say "hi".d2g', "back\\slash.d2g", 'x" as target\nfn evil() -> ratio = 1 #.d2g'])
def test_a_library_file_name_is_quoted_in_lints_generated_program(name):
    from d2gc.lang.parse import parse_program
    from d2gc.tools.lint import corner_program

    program, problems = parse_program(corner_program(name, "Band", "width", 1.0).text, "corner.d2g")
    assert problems == [] and [i.path for i in program.imports()] == [name]
    assert [d.name for d in program.definitions()] == ["Garment"]


# --- 11: text the output encoding cannot carry -------------------------------------------------------

@pytest.mark.parametrize("fmt", ["text", "json"])
def test_a_lone_surrogate_in_a_document_is_printed_escaped(tmp_path, fmt):
    (tmp_path / "s.json").write_text('{"design": {"\\ud800": {"x": 1}}}')
    r = _child("validate", "s.json", "--format", fmt, cwd=tmp_path, env={"PYTHONIOENCODING": "utf-8"})
    assert r.returncode == 1 and "internal error" not in r.stderr
    if fmt == "json":
        assert json.loads(r.stdout)["summary"]["errors"] >= 1


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_a_file_name_that_is_not_utf8_is_printed_escaped(tmp_path, fmt):
    name = os.fsdecode(b"bad\xff.yaml")
    (tmp_path / name).write_text(SKIRT)
    r = subprocess.run([sys.executable, "-m", "d2gc", "validate", name, "--format", fmt], cwd=tmp_path,
                       capture_output=True, timeout=60, env={**os.environ, "PYTHONIOENCODING": "utf-8"})
    assert r.returncode == 0 and b"internal error" not in r.stderr
    out = r.stdout.decode("utf-8")  # valid UTF-8 whatever the name
    if fmt == "json":
        assert json.loads(out)["files"][0]["path"] == "bad\udcff.yaml"


# --- 9: the drape's body mesh ---------------------------------------------------------------------

def test_a_body_mesh_that_is_a_pipe_is_refused_not_waited_on(tmp_path):
    (tmp_path / "d.yaml").write_text(SKIRT)
    os.mkfifo(tmp_path / "body.obj")
    r = _child("drape", "d.yaml", "--body", "body.obj", "--no-pictures", "-o", "out", cwd=tmp_path, timeout=60)
    assert r.returncode == 1 and "drape-body-unreadable" in r.stderr and "not a regular file" in r.stderr


def test_a_compressed_body_mesh_is_decompressed_within_a_bound(tmp_path, monkeypatch):
    import gzip

    from d2gc.sim import bodymesh

    (tmp_path / "body.obj.gz").write_bytes(gzip.compress(b"v 0 0 0\n" * 10_000))
    monkeypatch.setattr(bodymesh, "MAX_MESH_BYTES", 1_000)
    with pytest.raises(bodymesh.BodyMeshError, match="decompresses to more than 1000 bytes"):
        bodymesh.read_body_mesh(tmp_path / "body.obj.gz")


def test_the_drape_never_writes_over_its_input(tmp_path, cli):
    (tmp_path / "s.yaml").write_text(SKIRT)
    assert cli("compile", str(tmp_path / "s.yaml"), "--format", "json", "-o", str(tmp_path / "c")).code == 0
    pattern = tmp_path / "dr" / "report.json"  # the pattern lies where the drape's report goes
    pattern.parent.mkdir()
    pattern.write_bytes((tmp_path / "c" / "s" / "s_specification.json").read_bytes())
    before = pattern.read_bytes()
    # in a child within 1 GB: without the vertex budget a mesh at 0.01 cm takes gigabytes
    r = _child("drape", str(pattern), "--resolution", "0.01", "--no-pictures", "-o", "dr", cwd=tmp_path)
    assert r.returncode == 2 and "refusing to overwrite the input file" in r.stderr
    assert pattern.read_bytes() == before


@pytest.mark.parametrize("name, text", [
    ("huge.json", '{"design": {"meta": {"bottom": "Pants"}, "pants": {"length": ' + "9" * 5000 + "}}}"),
    ("huge.yaml", "design:\n  meta: {bottom: Pants}\n  pants: {length: " + "9" * 5000 + "}\n"),
])
def test_a_number_longer_than_python_converts_is_a_diagnostic_at_its_place(tmp_path, name, text):
    (tmp_path / name).write_text(text)
    done = _child("compile", name, "-o", "out", "--diagnostics", "json", cwd=tmp_path)
    assert done.returncode == 1, done.stderr
    report = json.loads(done.stdout)
    (diagnostic,) = report["files"][0]["diagnostics"]
    assert diagnostic["code"] == "yaml-syntax"
    assert "5000 digits" in diagnostic["message"]
    assert diagnostic["location"]["line"] == text[:text.index("9999")].count("\n") + 1
    assert diagnostic["location"]["column"] is not None
