"""The sleeve panels of library/sleeves.d2g on their own (no torso): the t-shirt's armhole numbers
of sleeves.md §3 go in, GarmentCode's panels of sleeves.md §7 and §12 come out (to within the cap
rule's millimetres)."""

import json
from pathlib import Path

import pytest
import yaml

from d2gc.pattern import gcjson
from d2gc.pipeline import compile_design
from d2gc.inputs.body import read_body
from d2gc.inputs.design import read_design
from d2gc.inputs.source import load_text
from shared_data import shared_path

SHARED = shared_path()
TSHIRT = SHARED / "garmentcode" / "design_params" / "t-shirt.yaml"
MEAN_ALL = SHARED / "garmentcode" / "bodies" / "mean_all.yaml"

PROGRAM = """import "sleeves.d2g" as sleeves
component Garment() {
  let s = sleeves.Sleeve("right", design, 10.158015 cm, 7.8015525 cm, 18.44148 cm)
}
"""


def _need_shared():
    if not TSHIRT.is_file() or not MEAN_ALL.is_file():
        pytest.skip("../shared/garmentcode (t-shirt design, mean_all body) is not available")


def _design(changes: dict):
    doc = yaml.safe_load(TSHIRT.read_text())
    for path, value in changes.items():
        node = doc["design"]
        for key in path.split("."):
            node = node[key]
        node["v"] = value
    design, problems = read_design(load_text(yaml.safe_dump(doc), "t-shirt.yaml")[0])
    assert not [p for p in problems if p.is_error]
    return design


def _compile(tmp_path, changes=None, program=PROGRAM) -> dict:
    _need_shared()
    entry = tmp_path / "entry.d2g"
    entry.write_text(program)
    body, _ = read_body(load_text(MEAN_ALL.read_text(), "mean_all.yaml")[0])
    result = compile_design(_design(changes or {}), body, program=str(entry))
    assert result.ok, [d.message for d in result.diagnostics]
    return json.loads(gcjson.dumps(result.pattern))["pattern"]


def test_tshirt_sleeve_panels(tmp_path):
    pattern = _compile(tmp_path)
    front, back = pattern["panels"]["right_sleeve_f"], pattern["panels"]["right_sleeve_b"]
    # sleeves.md §7: (0,0), (0,-21.059046), (13.681512,-21.059046), (22.046172,0) and the back with
    # the moved piece's vertex (22.047321,-0.559897); our cap differs by GarmentCode's own noise
    expected = [[0, 0], [0, -21.059046], [13.681512, -21.059046], [22.046172, 0]]
    assert len(front["vertices"]) == 4
    for ours, theirs in zip(front["vertices"], expected):
        assert ours == pytest.approx(theirs, abs=0.1)
    assert [len(e.get("curvature", {})) > 0 for e in front["edges"]] == [False, False, True, False]
    assert len(back["vertices"]) == 5 and back["vertices"][2] == pytest.approx([22.047321, -0.559897], abs=0.1)
    assert [e.get("curvature", {}).get("type") for e in back["edges"]] == [None, "cubic", "cubic", None, None]
    assert front["rotation"] == pytest.approx([0, 0, 45.483]) and back["rotation"] == pytest.approx([0, 0, 45.483])
    assert front["translation"][2] - back["translation"][2] == pytest.approx(30.0)
    assert front["label"] == back["label"] == "arm"
    # top seam and underarm seam (sleeves.md §12)
    pairs = {(a["panel"], a["edge"], b["panel"], b["edge"]) for a, b in pattern["stitches"]}
    assert pairs == {("right_sleeve_f", 3, "right_sleeve_b", 0), ("right_sleeve_f", 1, "right_sleeve_b", 3)}


def test_standing_shoulder_needs_a_steep_rest_angle(tmp_path):
    flat = _compile(tmp_path, {"sleeve.standing_shoulder": True})  # 10° < shoulder slope + 5°: ignored
    assert len(flat["panels"]["right_sleeve_f"]["vertices"]) == 4
    steep = _compile(tmp_path, {"sleeve.standing_shoulder": True, "sleeve.sleeve_angle": 40,
                                "sleeve.standing_shoulder_len": 6.0})
    front = steep["panels"]["right_sleeve_f"]
    v3, vs = front["vertices"][3], front["vertices"][4]
    assert len(front["vertices"]) == 5
    assert ((v3[0] - vs[0]) ** 2 + (v3[1] - vs[1]) ** 2) ** 0.5 == pytest.approx(6.0)
    assert len(steep["stitches"]) == 3  # the shelf is sewn front to back too


@pytest.mark.parametrize("kind, names, stitches", [
    ("CuffBand", {"sl_right_cuff_f", "sl_right_cuff_b"}, 2 + 2 + 2),
    ("CuffSkirt", {"sl_right_cuff_skirt_f", "sl_right_cuff_skirt_b"}, 2 + 2 + 2),
    ("CuffBandSkirt", {"sl_right_cuff_f", "sl_right_cuff_b", "sl_right_cuff_skirt_f", "sl_right_cuff_skirt_b"},
     2 + 4 + 2 + 2),
])
def test_cuffs(tmp_path, kind, names, stitches):
    plain = _compile(tmp_path)["panels"]["right_sleeve_f"]
    pattern = _compile(tmp_path, {"sleeve.cuff.type": kind, "sleeve.cuff.cuff_len": 0.05})
    assert set(pattern["panels"]) == {"right_sleeve_f", "right_sleeve_b"} | names
    assert len(pattern["stitches"]) == stitches
    # the sleeve gets shorter by the cuff's length (sleeves.md §6, §7.4)
    front = pattern["panels"]["right_sleeve_f"]
    assert plain["vertices"][2][0] - front["vertices"][2][0] == pytest.approx(0.05 * 53.9697, abs=1e-3)
    for name in names:
        assert pattern["panels"][name]["rotation"] == pytest.approx([0, 0, 45.483 - 90])
        assert pattern["panels"][name]["label"] == "arm"


def test_cap_ruffle_lengthens_the_cap(tmp_path):
    plain = _compile(tmp_path)["panels"]["right_sleeve_f"]
    gathered = _compile(tmp_path, {"sleeve.connect_ruffle": 1.5})["panels"]["right_sleeve_f"]

    def width(p):  # the cap chord's horizontal extent ol
        return p["vertices"][3][0] - p["vertices"][2][0]

    def height(p):  # aw
        return -p["vertices"][2][1]

    assert gathered["vertices"][3][0] > plain["vertices"][3][0]
    assert (width(gathered) ** 2 + height(gathered) ** 2) ** 0.5 == pytest.approx(
        1.5 * (width(plain) ** 2 + height(plain) ** 2) ** 0.5, rel=0.02)


def test_end_width_is_clamped_at_half_the_wrist(tmp_path):
    narrow = _compile(tmp_path, {"sleeve.end_width": 0.2})["panels"]["right_sleeve_f"]
    assert narrow["vertices"][1][1] == pytest.approx(-16.5945 / 2)
