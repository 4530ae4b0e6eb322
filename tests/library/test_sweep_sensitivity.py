"""All 122 parameters change d2gc's output where they change GarmentCode's (issue 4's acceptance).

The sweep corpus (../shared/corpus/sweep) changes one parameter at a time (folders
``sweep_<param>__<value>``, meta.json ``param`` and ``value``). For each parameter, every pair of
built sweep designs that differ in that parameter alone (its own cases on their common base, and
cases of other parameters that are the same design with this one at another value) is compared
twice: GarmentCode's two outputs, and d2gc's outputs for the same two designs, each reduced to its
geometry (panels sorted by name with their translation, rotation, vertices and edges, and the
sorted stitches, numbers rounded to 1e-3 cm). Where GarmentCode's differ, d2gc's must differ; where
GarmentCode's are identical, d2gc's must be identical too, except the pairs listed in
``EXPECTED_EXTRA_CHANGES``. Every one of the 122 parameters must have a pair where GarmentCode's
output changes, or be listed (``INACTIVE_ON_SWEEP_BASE``, ``NO_BUILT_PAIR``) with the reason.

The whole sweep (378 compiles) is the default run: about 25 s on two cores."""

import json
from functools import lru_cache
from itertools import combinations
from pathlib import Path

import pytest

from d2gc.pattern import gcjson
from d2gc.pipeline import compile_design
from d2gc.inputs.body import read_body
from d2gc.inputs.design import read_design
from d2gc.inputs.params import PARAMS
from d2gc.inputs.source import load_path
from shared_data import shared_path

SWEEP = shared_path("corpus", "sweep")
DIGITS = 3  # 10 µm: far below any tolerance, far above float noise

#: parameters without two built sweep designs that differ in them alone, so no pair to compare (and why)
NO_BUILT_PAIR: dict[str, str] = {
    "waistband.waist": "only 1.0 (the default) is built: GarmentCode's sampler rule rejects 1.5 and 2 "
                       "(\"Skirt2 ruffles + belt\": a ruffled Skirt2 under a band wider than the waist), and "
                       "every other built design has the default too",
}

_CIRCLE_NECK = "the sweep base's neckline is CircleNeckHalf, which does not read it"
_LEFT_CIRCLE_NECK = "the sweep base's left neckline is CircleNeckHalf, which does not read it"
#: parameters whose every built sweep pair is identical in GarmentCode's output (the sweep base
#: does not activate them), and why; d2gc's outputs must be identical there as well
INACTIVE_ON_SWEEP_BASE: dict[str, str] = {
    **{f"{side}collar.{name}": (_LEFT_CIRCLE_NECK if side else _CIRCLE_NECK)
       for side in ("", "left.")
       for name in ("f_bezier_x", "f_bezier_y", "b_bezier_x", "b_bezier_y", "f_flip_curve", "b_flip_curve",
                    "fc_angle", "bc_angle")},
    **{f"flare-skirt.cut.{name}": "flare-skirt.cut.add is false on the sweep base"
       for name in ("depth", "place", "width")},
    **{f"pants.cuff.{name}": "pants.cuff.type is none on the sweep base"
       for name in ("cuff_len", "skirt_flare", "skirt_fraction", "skirt_ruffle", "top_ruffle")},
    "sleeve.standing_shoulder": "ignored unless max(sleeve_angle, shoulder incline) > incline + 5° "
                                "(sleeves.md §7.7 and §17.9); not so at the default sleeve angle",
    "sleeve.standing_shoulder_len": "sleeve.standing_shoulder is false on the sweep base",
    "left.sleeve.standing_shoulder": "as sleeve.standing_shoulder, for the left half",
    "left.sleeve.standing_shoulder_len": "left.sleeve.standing_shoulder is false on the sweep base",
    "left.sleeve.armhole_shape": "the left half has a sleeve on the sweep base; the shape is for "
                                 "sleeveless armholes only (sleeves.md bug 10)",
    "left.sleeve.smoothing_coeff": "only ArmholeAngle (sleeveless) reads it; the left half has a sleeve",
}

#: (parameter, value a, value b) pairs where d2gc's output changes and GarmentCode's does not, and why
EXPECTED_EXTRA_CHANGES: dict[tuple[str, str, str], str] = {}

#: pairs d2gc cannot compare because it does not build one of the two designs, and why
EXPECTED_UNBUILT = {
    "sweep_pencil_skirt.style_side_cut__SIGGRAPH_logo":
        "the SIGGRAPH logo side cut needs GarmentCode's SVG outline, which the reference does not give; "
        "d2gc reports eval-failed with that explanation (docs/deviations.md)",
}


def _round(x):
    return round(float(x), DIGITS) + 0.0  # + 0.0 folds -0.0 into 0.0


def _curvature(edge):
    c = edge.get("curvature")
    if c is None:
        return None
    params = c.get("params")
    flat = tuple(tuple(_round(x) for x in p) if isinstance(p, list) else
                 (p if isinstance(p, bool) else _round(p)) for p in params)
    return c.get("type"), flat


def _stitch(sides: list) -> tuple:
    """A stitch as its two (panel, edge) sides in sorted order, plus its right_wrong flag."""
    pairs = tuple(sorted((side["panel"], side["edge"]) for side in sides if isinstance(side, dict)))
    return pairs, "right_wrong" in sides


def geometry(spec: dict) -> tuple:
    """A pattern's geometry as a comparable value: panels by name, stitches sorted."""
    pattern = spec["pattern"]
    panels = []
    for name in sorted(pattern["panels"]):
        p = pattern["panels"][name]
        panels.append((name, tuple(_round(x) for x in p["translation"]), tuple(_round(x) for x in p["rotation"]),
                       tuple(tuple(_round(x) for x in v) for v in p["vertices"]),
                       tuple((tuple(e["endpoints"]), _curvature(e)) for e in p["edges"])))
    stitches = sorted(_stitch(s) for s in pattern["stitches"])
    return tuple(panels), tuple(stitches)


@lru_cache(maxsize=None)
def sweep_cases() -> dict[str, list[Path]]:
    """Parameter -> the sweep's case folders for it that GarmentCode built."""
    if not SWEEP.is_dir():
        pytest.skip(f"no GarmentCode sweep corpus at {SWEEP} (a clone without shared/)")
    by_param: dict[str, list[Path]] = {}
    for folder in sorted(SWEEP.iterdir()):
        meta = json.loads((folder / "meta.json").read_text())
        by_param.setdefault(meta["param"], [])
        if (folder / "specification.json").is_file():
            by_param[meta["param"]].append(folder)
    return by_param


@lru_cache(maxsize=None)
def _inputs(folder: Path):
    design, _ = read_design(load_path(str(folder / "design.yaml"))[0])
    body, _ = read_body(load_path(str(folder / "body.yaml"))[0])
    return design, body


@lru_cache(maxsize=None)
def built_pairs() -> dict[str, list[tuple[Path, Path]]]:
    """Parameter -> pairs of built sweep cases whose designs (and bodies) differ in that parameter only.

    Besides the pairs of one parameter's own cases (one base, two values), this finds pairs across
    bases: a case of another parameter may be the same design with this parameter at its default
    (e.g. a pencil skirt without a side cut beside the one with the Sun cut)."""
    folders = sorted({f for fs in sweep_cases().values() for f in fs})
    rows = []
    for folder in folders:
        design, body = _inputs(folder)
        rows.append((folder, tuple(sorted(design.values.items(), key=lambda kv: kv[0])),
                     tuple(sorted(body.measurements.items()))))
    pairs: dict[str, list[tuple[Path, Path]]] = {param: [] for param in sweep_cases()}
    for index, param in enumerate(k for k, _ in rows[0][1]):
        buckets: dict[tuple, list[tuple[Path, object]]] = {}
        for folder, values, body in rows:
            rest = values[:index] + values[index + 1:]
            buckets.setdefault((rest, body), []).append((folder, values[index][1]))
        for members in buckets.values():
            for (fa, va), (fb, vb) in combinations(members, 2):
                if va != vb:
                    pairs[param].append((fa, fb))
    return pairs


@lru_cache(maxsize=None)
def gc_geometry(folder: Path) -> tuple:
    return geometry(json.loads((folder / "specification.json").read_text()))


@lru_cache(maxsize=None)
def d2gc_geometry(folder: Path) -> tuple | None:
    design, body = _inputs(folder)
    result = compile_design(design, body, name=folder.name, validate=False)
    if result.pattern is None:
        return None
    return geometry(json.loads(gcjson.dumps(result.pattern)))


@lru_cache(maxsize=None)
def sensitivity() -> dict:
    """Every built pair of every parameter, classified."""
    report = {"both_change": [], "missed": [], "both_same": [], "extra": [], "unbuilt": []}
    for param, pairs in built_pairs().items():
        for fa, fb in pairs:
            key = (param, fa.name, fb.name)
            da, db = d2gc_geometry(fa), d2gc_geometry(fb)
            if da is None or db is None:
                report["unbuilt"].append((key, fa.name if da is None else fb.name))
                continue
            gc_changes = gc_geometry(fa) != gc_geometry(fb)
            ours_changes = da != db
            bucket = {(True, True): "both_change", (True, False): "missed",
                      (False, False): "both_same", (False, True): "extra"}[(gc_changes, ours_changes)]
            report[bucket].append(key)
    return report


def _params_with(bucket: str) -> set[str]:
    return {key[0] for key in sensitivity()[bucket]}


def test_every_parameter_is_covered_by_a_built_pair():
    all_params = {p.path for p in PARAMS}
    assert len(all_params) == 122
    assert set(sweep_cases()) == all_params, "the sweep must hold every parameter"
    paired = {param for param, pairs in built_pairs().items() if pairs}
    assert paired | set(NO_BUILT_PAIR) == all_params
    assert not paired & set(NO_BUILT_PAIR), "a parameter listed as unpaired has a pair now"


def test_d2gc_changes_wherever_garmentcode_changes():
    report = sensitivity()
    missed = report["missed"]
    assert not missed, f"GarmentCode's output changes but d2gc's does not: {missed}"
    sensitive = _params_with("both_change")
    unbuilt = {key[0] for key, _ in report["unbuilt"]} - sensitive
    print(f"\nsweep sensitivity: {len(sensitive)}/{len(sensitive) + len(unbuilt)} parameters that change "
          f"GarmentCode's output change d2gc's ({len(report['both_change'])} pairs); not comparable: "
          f"{sorted(unbuilt)} (d2gc does not build one side); {len(INACTIVE_ON_SWEEP_BASE)} inactive on "
          f"their sweep base; {len(NO_BUILT_PAIR)} without a built pair")
    assert sensitive | unbuilt | set(INACTIVE_ON_SWEEP_BASE) | set(NO_BUILT_PAIR) == set(sweep_cases())
    assert len(sweep_cases()) == 122


def test_the_inactive_parameters_are_exactly_the_listed_ones():
    report = sensitivity()
    gc_changes = _params_with("both_change") | _params_with("missed") | \
        {key[0] for key, _ in report["unbuilt"]}
    inactive = set(sweep_cases()) - gc_changes - set(NO_BUILT_PAIR)
    assert inactive == set(INACTIVE_ON_SWEEP_BASE)
    assert inactive <= _params_with("both_same"), "every pair of an inactive parameter is identical in d2gc too"


def test_d2gc_is_unchanged_wherever_garmentcode_is():
    extra = {key for key in sensitivity()["extra"]}
    assert extra == set(EXPECTED_EXTRA_CHANGES), (
        f"unexpected: {sorted(extra - set(EXPECTED_EXTRA_CHANGES))}; "
        f"no longer happen: {sorted(set(EXPECTED_EXTRA_CHANGES) - extra)}")
    print(f"\n{len(sensitivity()['both_same'])} pairs identical in both; {len(extra)} listed exceptions")


def test_only_the_known_cases_are_not_built():
    unbuilt = {case for _, case in sensitivity()["unbuilt"]}
    assert unbuilt == set(EXPECTED_UNBUILT)


def test_geometry_sees_a_change_of_one_vertex():
    spec = json.loads((SWEEP / "sweep_skirt.length__0.375" / "specification.json").read_text()) \
        if SWEEP.is_dir() else pytest.skip(f"no sweep corpus at {SWEEP}")
    moved = json.loads(json.dumps(spec))
    panel = next(iter(moved["pattern"]["panels"].values()))
    panel["vertices"][1][0] += 0.01
    assert geometry(moved) != geometry(spec)
    shuffled = json.loads(json.dumps(spec))
    shuffled["pattern"]["panels"] = dict(reversed(list(shuffled["pattern"]["panels"].items())))
    shuffled["pattern"]["stitches"].reverse()
    assert geometry(shuffled) == geometry(spec)
