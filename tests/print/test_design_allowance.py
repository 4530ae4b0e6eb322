"""A design's own `allowance:` section: read and checked with the document, carried to the print
outputs, the command-line allowances over it, and an edge it names checked against the pattern."""

from __future__ import annotations

import argparse
import json

import pytest
from shapely.geometry import LineString

from d2gc.cli.compile_command import print_options
from d2gc.inputs.documents import check_path
from d2gc.pattern.emit import EMITTERS
from d2gc.pattern.emit.printing import cut_plan, design_edge_allowances
from d2gc.pattern.pieces.plan import HEM
from print_check import aama_readback
from print_support import REPO

SKIRT = (REPO / "examples" / "pencil-skirt.yaml").read_text()
SECTION = """
allowance:
  seam: 1.5
  hem: 4
  edges:
    skirt_front/2: 2.5
    wb_front/lower_interface: 0.5
"""


def _design(tmp_path, section: str = SECTION):
    path = tmp_path / "skirt.yaml"
    path.write_text(SKIRT + section)
    return path


def _args(**given) -> argparse.Namespace:
    return argparse.Namespace(seam_allowance=given.get("seam"), hem_allowance=given.get("hem"), paper="a4",
                              markings=False)


def test_the_section_is_read_with_the_design(tmp_path):
    checked = check_path(str(_design(tmp_path)))
    assert checked.ok, checked.diagnostics
    allowance = checked.allowance
    assert (allowance.seam, allowance.hem) == (1.5, 4.0)
    assert [(e.panel, e.edge, e.cm) for e in allowance.edges] == [("skirt_front", 2, 2.5),
                                                                  ("wb_front", "lower_interface", 0.5)]


def test_the_cut_list_gives_the_design_s_allowances(cli, tmp_path):
    done = cli("compile", str(_design(tmp_path)), "-o", str(tmp_path / "out"), "--format", "cutlist")
    assert done.code == 0, done.out + done.err
    cutlist = json.loads((tmp_path / "out" / "skirt" / "skirt_cutlist.json").read_text())
    assert (cutlist["seam_allowance_cm"], cutlist["hem_allowance_cm"]) == (1.5, 4.0)
    rows = {row["panel"]: row for row in cutlist["pieces"]}
    assert rows["skirt_front"]["seam_allowance_cm"] == [1.5, 2.5]
    assert rows["skirt_front"]["hem_allowance_cm"] == [4.0]
    assert rows["wb_front"]["seam_allowance_cm"] == [0.5, 1.5]


def test_the_overridden_edge_is_cut_its_allowance_out(tmp_path):
    import d2gc

    checked = check_path(str(_design(tmp_path)), beside=True)
    pattern = d2gc.compile(_design(tmp_path)).pattern.ir
    edges, unknown = design_edge_allowances(pattern, checked)
    assert unknown == [] and ("skirt_front", 2, 2.5) in edges
    options = print_options(_args(), checked.allowance, edges)["aama"]
    plan = cut_plan(pattern, **options)
    front = next(p for p in plan.pieces if p.name == "skirt_front")
    cutting = LineString(list(front.cutting) + [front.cutting[0]])
    measured = {}
    for edge in front.edges:
        middle = LineString(edge.points).interpolate(0.5, normalized=True)
        measured[edge.index] = (edge.kind, round(cutting.distance(middle), 3))
    assert measured[2] == ("seam", 2.5)
    assert {cm for kind, cm in measured.values() if kind == HEM} == {4.0}
    assert {cm for index, (kind, cm) in measured.items() if kind != HEM and index != 2} == {1.5}
    # the DXF-AAMA file written with these options holds this cutting line
    readback = aama_readback(plan, EMITTERS["aama"].render(pattern, **options))
    assert readback["audit_errors"] == 0 and readback["max_outline_error_mm"] < 0.1


def test_the_command_line_allowances_win_over_the_file_s(cli, tmp_path):
    done = cli("compile", str(_design(tmp_path)), "-o", str(tmp_path / "out"), "--format", "cutlist",
               "--seam-allowance", "2")
    assert done.code == 0, done.out + done.err
    cutlist = json.loads((tmp_path / "out" / "skirt" / "skirt_cutlist.json").read_text())
    assert (cutlist["seam_allowance_cm"], cutlist["hem_allowance_cm"]) == (2.0, 4.0)  # the hem is the file's
    rows = {row["panel"]: row for row in cutlist["pieces"]}
    assert rows["skirt_front"]["seam_allowance_cm"] == [2.0, 2.5]  # an edge's own allowance stays


@pytest.mark.parametrize("section, pointer", [
    ("allowance:\n  seam: 25\n", "/allowance/seam"),
    ("allowance:\n  hem: '3'\n", "/allowance/hem"),
    ("allowance:\n  seem: 1\n", "/allowance/seem"),
    ("allowance:\n  edges:\n    skirt_front: 1\n", "/allowance/edges/skirt_front"),
    ("allowance:\n  edges:\n    skirt_front/2: -1\n", "/allowance/edges/skirt_front~12"),
    ("allowance: 1.5\n", "/allowance"),
])
def test_a_bad_allowance_is_an_error_at_its_place(cli, tmp_path, section, pointer):
    done = cli("compile", str(_design(tmp_path, section)), "-o", str(tmp_path / "out"), "--format", "cutlist",
               "--diagnostics", "json")
    assert done.code == 1 and "Traceback" not in done.err
    found = [d for f in json.loads(done.out)["files"] for d in f["diagnostics"]]
    bad = [d for d in found if d["code"] == "allowance-invalid"]
    assert [d["location"]["pointer"] for d in bad] == [pointer], found
    assert bad[0]["location"]["line"] is not None and bad[0]["hint"]
    assert not (tmp_path / "out" / "skirt" / "skirt_cutlist.json").exists()


def test_an_unknown_panel_or_edge_is_a_warning_naming_what_there_is(cli, tmp_path):
    section = "allowance:\n  edges:\n    sleeve/1: 2\n    wb_back/99: 2\n    skirt_front/2: 2.5\n"
    done = cli("compile", str(_design(tmp_path, section)), "-o", str(tmp_path / "out"), "--format", "cutlist",
               "--diagnostics", "json")
    assert done.code == 0, done.out + done.err
    found = [d for f in json.loads(done.out)["files"] for d in f["diagnostics"] if d["code"] == "allowance-edge-unknown"]
    by_pointer = {d["location"]["pointer"]: d for d in found}
    assert set(by_pointer) == {"/allowance/edges/sleeve~11", "/allowance/edges/wb_back~199"}
    sleeve, wb_back = by_pointer["/allowance/edges/sleeve~11"], by_pointer["/allowance/edges/wb_back~199"]
    assert sleeve["severity"] == "warning"
    assert sleeve["ctx"]["panels"] == ["skirt_front", "skirt_back", "wb_front", "wb_back"]
    assert wb_back["ctx"]["edges"] == {"count": 8, "labels": ["lower_interface"]}
    cutlist = json.loads((tmp_path / "out" / "skirt" / "skirt_cutlist.json").read_text())
    rows = {row["panel"]: row for row in cutlist["pieces"]}
    assert rows["skirt_front"]["seam_allowance_cm"] == [1.0, 2.5]  # the known override still applies


def test_the_design_record_and_normalize_keep_the_section(cli, tmp_path):
    out = tmp_path / "out"
    assert cli("compile", str(_design(tmp_path)), "-o", str(out), "--format", "cutlist").code == 0
    record = out / "skirt" / "skirt_design.yaml"
    again = tmp_path / "again"
    done = cli("compile", str(record), "-o", str(again), "--format", "cutlist")
    assert done.code == 0, done.out + done.err
    first = json.loads((out / "skirt" / "skirt_cutlist.json").read_text())
    rebuilt = json.loads((again / "skirt_design" / "skirt_design_cutlist.json").read_text())
    for key in ("seam_allowance_cm", "hem_allowance_cm", "pieces"):
        assert rebuilt[key] == first[key], key
    done = cli("normalize", str(_design(tmp_path)))
    assert done.code == 0, done.err
    normalized = tmp_path / "normalized.yaml"
    normalized.write_text(done.out)
    assert check_path(str(normalized)).allowance.to_data() == {
        "seam": 1.5, "hem": 4.0, "edges": {"skirt_front/2": 2.5, "wb_front/lower_interface": 0.5}}


def test_the_python_api_uses_the_design_s_allowances_unless_given_others(tmp_path):
    import d2gc

    result = d2gc.compile(_design(tmp_path, SECTION + "    sleeve/1: 2\n"))
    assert [d.code for d in result.diagnostics if d.code.startswith("allowance")] == ["allowance-edge-unknown"]
    rows = {row["panel"]: row for row in result.pattern.cut_list()["pieces"]}
    assert rows["skirt_front"]["seam_allowance_cm"] == [1.5, 2.5] and rows["skirt_front"]["hem_allowance_cm"] == [4.0]
    given = result.pattern.cut_list(seam_allowance=1.0, hem_allowance=2.0)
    assert {row["panel"]: row for row in given["pieces"]}["skirt_front"]["hem_allowance_cm"] == [2.0]
    plain = d2gc.compile(REPO / "examples" / "pencil-skirt.yaml").pattern
    assert plain.allowance is None and plain.cut_list()["seam_allowance_cm"] == 1.0


def test_an_edge_name_with_a_lone_surrogate_is_refused_at_its_place(tmp_path, cli):
    """A JSON escape (``\\ud800``) gives a name no file can hold: refused where it is, so that
    the design record ``d2gc compile`` writes is a file d2gc reads."""
    path = tmp_path / "pants.json"
    path.write_text('{"design": {"meta": {"bottom": "Pants"}}, "allowance": {"edges": {"pant_f_l\\ud800/0": 2}}}')
    done = cli("compile", str(path), "-o", str(tmp_path / "out"))
    assert done.code == 1 and "error[allowance-invalid]" in done.out and "lone surrogate" in done.out
    assert "internal error" not in done.err
