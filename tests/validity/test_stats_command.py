"""`d2gc stats`: the diversity table (mean and standard deviation, overall and per garment type)."""

import json
import math

import pytest

from d2gc.pattern import gcjson
from d2gc.pattern.ir import Edge, EdgeRef, Panel, Pattern, Stitch
from d2gc.tools.stats import Sample, group_stats


def _square(name: str, size: float, corners: int = 4) -> Panel:
    # a regular polygon with `corners` vertices (counter-clockwise)
    vertices = tuple((round(size * math.cos(2 * math.pi * k / corners), 6),
                      round(size * math.sin(2 * math.pi * k / corners), 6)) for k in range(corners))
    return Panel(name, vertices, tuple(Edge(k, (k + 1) % corners) for k in range(corners)))


def _pattern(name: str, corners: list[int], stitches: int) -> Pattern:
    panels = tuple(_square(f"p{i}", 10 + i, n) for i, n in enumerate(corners))
    sewn = tuple(Stitch(EdgeRef("p0", k), EdgeRef("p1", k)) for k in range(stitches))
    return Pattern(name, panels, sewn)


def test_group_stats_are_population_mean_and_std():
    samples = [Sample("a", "t", 2, (4, 4), 1), Sample("b", "t", 4, (3, 5, 4, 6), 3)]
    stats = group_stats(samples)
    assert stats["patterns"] == 2
    assert stats["panels_per_pattern"] == {"mean": 3.0, "std": 1.0, "n": 2}
    edges = [4, 4, 3, 5, 4, 6]
    mean = sum(edges) / 6
    assert stats["edges_per_panel"]["mean"] == pytest.approx(mean)
    assert stats["edges_per_panel"]["std"] == pytest.approx(math.sqrt(sum((e - mean) ** 2 for e in edges) / 6))
    assert stats["stitches_per_pattern"] == {"mean": 2.0, "std": 1.0, "n": 2}
    assert group_stats([])["panels_per_pattern"]["mean"] is None


def test_stats_over_pattern_files_grouped_by_sibling_design(cli, tmp_path):
    cases = {"one": (_pattern("one", [4, 4], 2), "Skirt2"), "two": (_pattern("two", [3, 5, 6], 1), "Skirt2"),
             "three": (_pattern("three", [4, 4], 0), "Pants")}
    for name, (pattern, bottom) in cases.items():
        folder = tmp_path / "corpus" / name
        folder.mkdir(parents=True)
        (folder / "specification.json").write_text(gcjson.dumps(pattern), encoding="utf-8")
        (folder / "design.yaml").write_text(f"design:\n  meta:\n    bottom: {bottom}\n", encoding="utf-8")
    result = cli("stats", "--patterns", str(tmp_path / "corpus"), "--format", "json")
    assert result.code == 0, result.out + result.err
    groups = {g["garment_type"]: g for g in json.loads(result.out)["groups"]}
    assert list(groups) == ["all", "-+-+Pants", "-+-+Skirt2"]
    assert groups["all"]["patterns"] == 3
    assert groups["all"]["panels_per_pattern"]["mean"] == pytest.approx(7 / 3)
    assert groups["-+-+Skirt2"]["stitches_per_pattern"] == {"mean": 1.5, "std": 0.5, "n": 2}
    assert groups["-+-+Skirt2"]["edges_per_panel"]["mean"] == pytest.approx((4 + 4 + 3 + 5 + 6) / 5)
    text = cli("stats", "--patterns", str(tmp_path / "corpus"))
    assert text.code == 0
    header, rule, first = text.out.splitlines()[:3]
    assert "panels/pattern" in header and "edges/panel" in header and "stitches/pattern" in header
    assert first.split()[:2] == ["all", "3"] and "±" in first


def test_stats_compiles_designs_and_lists_failures(cli, tube_library, tmp_path):
    designs = tmp_path / "designs"
    designs.mkdir()
    (designs / "a.yaml").write_text("design:\n  meta:\n    bottom: Skirt2\n", encoding="utf-8")
    (designs / "b.yaml").write_text("design:\n  meta:\n    bottom: Skirt2\n  skirt:\n    length: 0.5\n",
                                    encoding="utf-8")
    (designs / "c.yaml").write_text("design:\n  meta:\n    bottom: Pants\n", encoding="utf-8")
    (designs / "notes.yaml").write_text("other: 1\n", encoding="utf-8")  # neither design nor body: skipped
    program = str(tube_library / "garment.d2g")
    result = cli("stats", str(designs), "--program", program, "--format", "json")
    report = json.loads(result.out)
    assert result.code == 1  # c.yaml is refused by the library: listed, not counted
    assert [f["path"].rsplit("/", 1)[-1] for f in report["failed"]] == ["c.yaml"]
    assert report["failed"][0]["codes"] == ["eval-failed"]
    groups = {g["garment_type"]: g for g in report["groups"]}
    assert groups["all"]["patterns"] == 2 and groups["-+-+Skirt2"]["panels_per_pattern"]["mean"] == 1.0
    assert groups["all"]["edges_per_panel"] == {"mean": 4.0, "std": 0.0, "n": 2}


def test_stats_exit_codes(cli, tmp_path):
    assert cli("stats", str(tmp_path / "absent")).code == 2
    assert cli("stats").code == 2
    empty = tmp_path / "empty"
    empty.mkdir()
    result = cli("stats", str(empty), "--format", "json")
    assert result.code == 0 and json.loads(result.out)["groups"][0]["patterns"] == 0


def test_stats_reads_the_garment_type_d2gc_records_in_its_patterns(cli, tmp_path):
    designs = tmp_path / "designs"
    designs.mkdir()
    (designs / "skirt.yaml").write_text("design:\n  meta:\n    bottom: Skirt2\n", encoding="utf-8")
    (designs / "pants.yaml").write_text("design:\n  meta:\n    bottom: Pants\n    wb: StraightWB\n",
                                        encoding="utf-8")
    out = tmp_path / "out"
    assert cli("compile", str(designs), "-o", str(out)).code == 0
    result = cli("stats", "--patterns", str(out), "--format", "json")
    assert result.code == 0, result.out + result.err
    groups = {g["garment_type"]: g["patterns"] for g in json.loads(result.out)["groups"]}
    assert groups == {"all": 2, "-+StraightWB+Pants": 1, "-+-+Skirt2": 1}
    one = cli("stats", str(out / "skirt" / "skirt_specification.json"), "--format", "json")
    assert [g["garment_type"] for g in json.loads(one.out)["groups"]] == ["all", "-+-+Skirt2"]
