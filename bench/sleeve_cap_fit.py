#!/usr/bin/env python3
"""How well does each sleeve cap fit the armhole it is sewn to? GarmentCode's corpus vs d2gc.

For every corpus case with sleeves (random/ and sweep/), both GarmentCode's pattern (the corpus
specification.json) and d2gc's (compiled here) are measured the same way, from the JSON alone plus
the two design values that define the target tangents (rest angle a = max(sleeve_angle,
shoulder_incl) and opening_dir_mix m, sleeves.md §4.2):

* length mismatch: for each torso panel in an armhole seam, |Σ torso armhole edges − Σ sleeve cap
  edges sewn to them| (mm), i.e. front and back separately, per sleeve;
* tangent error: the cap of each sleeve panel (the front cap put back together from the front
  panel's cubic and the piece the evening moved to the back panel, sleeves.md §5) against its
  targets: at the shoulder point it must leave along the armhole's vertical, at the underarm
  along the blend τ1* of the rest direction u (sleeves.md §4.2). The panel's frame is recovered
  from the cap's chord, which is along u by construction. Degrees.

Halves with a gathered cap (connect_ruffle ≠ 1) are left out (the gathering stretches the cap on
purpose). Usage: python bench/sleeve_cap_fit.py [--limit N]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT / ".." / "shared"
sys.path.insert(0, str(ROOT))


# --- geometry of the JSON ------------------------------------------------------------------------

def _controls(panel: dict, edge: dict) -> np.ndarray:
    """Absolute control polygon of an edge (2 points for a line)."""
    verts = panel["vertices"]
    a, b = (np.array(verts[i], float) for i in edge["endpoints"])
    e = b - a
    perp = np.array([-e[1], e[0]])
    curv = edge.get("curvature")
    if not curv:
        return np.array([a, b])
    inner = [a + u * e + w * perp for u, w in curv["params"]]
    return np.array([a, *inner, b])


def _length(ctrl: np.ndarray) -> float:
    if len(ctrl) == 2:
        return float(np.linalg.norm(ctrl[1] - ctrl[0]))
    x, w = np.polynomial.legendre.leggauss(64)
    t = ((x + 1) / 2)[:, None]
    n = len(ctrl) - 1
    diffs = np.diff(ctrl, axis=0) * n
    if n == 3:
        d = (1 - t) ** 2 * diffs[0] + 2 * (1 - t) * t * diffs[1] + t ** 2 * diffs[2]
    else:
        d = (1 - t) * diffs[0] + t * diffs[1]
    return float(np.linalg.norm(d, axis=1) @ (w / 2))


def _angle(v) -> float:
    return math.atan2(v[1], v[0])


def _angle_between(a, b) -> float:
    return abs(math.degrees(math.remainder(_angle(a) - _angle(b), 2 * math.pi)))


def _rotate(v, angle: float):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


# --- one half -----------------------------------------------------------------------------------

def _cap_edges(panel: dict) -> list[np.ndarray]:
    """The panel's cubic edges as control polygons, in the right-half frame (left halves are
    mirrored back, x -> -x)."""
    return [_controls(panel, e) for e in panel["edges"] if e.get("curvature", {}).get("type") == "cubic"]


def _oriented_up(ctrl: np.ndarray) -> np.ndarray:
    """Orient a cap piece from the underarm (lower) to the shoulder (upper) end."""
    return ctrl if ctrl[-1][1] >= ctrl[0][1] else ctrl[::-1]


def _caps(front: dict, back: dict, mirror: bool) -> tuple[list[np.ndarray], list[np.ndarray]]:
    flip = np.array([-1.0, 1.0]) if mirror else np.array([1.0, 1.0])
    fronts = [_oriented_up(c * flip) for c in _cap_edges(front)]
    backs = sorted((_oriented_up(c * flip) for c in _cap_edges(back)), key=lambda c: c[0][1])
    if len(backs) == 2:  # the evening moved the top of the front cap to the back (sleeves.md §5)
        moved = backs[1] * np.array([1.0, -1.0])
        moved = moved[::-1]
        moved = moved - moved[0] + fronts[-1][-1]
        fronts = fronts + [moved]
        backs = backs[:1]
    return fronts, backs


def _tangent_errors(chain: list[np.ndarray], rest: float, mix: float) -> tuple[float, float]:
    """(underarm, shoulder) angle errors of an opening chain bottom -> top (degrees)."""
    u = np.array([-math.sin(rest), -math.cos(rest)])
    blend = (1 - mix) * u + (np.array([0.0, -mix]) if mix > 0 else np.array([mix, 0.0]))
    tau1 = blend / np.linalg.norm(blend)
    turn = _angle(chain[-1][-1] - chain[0][0]) - _angle(-u)  # panel frame vs armhole frame
    start = chain[0][1] - chain[0][0]
    end = chain[-1][-1] - chain[-1][-2]
    return (_angle_between(start, _rotate(-tau1, turn)), _angle_between(end, _rotate((0.0, 1.0), turn)))


def _seam_lengths(spec: dict, tag: str) -> list[tuple[float, float]]:
    """[(torso armhole length, sleeve cap length)] per torso panel of this half's armhole seam."""
    panels = spec["pattern"]["panels"]
    sleeve_names = {f"{tag}_sleeve_f", f"{tag}_sleeve_b"}
    per_torso: dict[str, list[float]] = {}
    for stitch in spec["pattern"]["stitches"]:
        ends = [x for x in stitch if isinstance(x, dict)]  # a third item may be the "right_wrong" tag
        names = [x["panel"] for x in ends]
        if sum(n in sleeve_names for n in names) != 1:
            continue
        sleeve, torso = (ends if names[0] in sleeve_names else ends[::-1])
        s_edge = panels[sleeve["panel"]]["edges"][sleeve["edge"]]
        if s_edge.get("curvature", {}).get("type") != "cubic" or "torso" not in torso["panel"]:
            continue
        t_panel = panels[torso["panel"]]
        pair = per_torso.setdefault(torso["panel"], [0.0, 0.0])
        pair[0] += _length(_controls(t_panel, t_panel["edges"][torso["edge"]]))
        pair[1] += _length(_controls(panels[sleeve["panel"]], s_edge))
    return [tuple(v) for _, v in sorted(per_torso.items())]


def measure(spec: dict, design, body) -> list[dict]:
    """One record per sleeve (half) of a pattern."""
    out = []
    panels = spec["pattern"]["panels"]
    for tag in ("right", "left"):
        if f"{tag}_sleeve_f" not in panels or f"{tag}_sleeve_b" not in panels:
            continue
        prefix = "left.sleeve." if tag == "left" and design["left.enable_asym"] else "sleeve."
        if abs(design[prefix + "connect_ruffle"] - 1) >= 1e-4:
            continue
        rest = math.radians(max(design[prefix + "sleeve_angle"], body["shoulder_incl"]))
        mix = design[prefix + "opening_dir_mix"]
        fronts, backs = _caps(panels[f"{tag}_sleeve_f"], panels[f"{tag}_sleeve_b"], tag == "left")
        tangent = [*_tangent_errors(fronts, rest, mix), *_tangent_errors(backs, rest, mix)]
        lengths = [abs(t - s) * 10 for t, s in _seam_lengths(spec, tag)]
        out.append({"tangent_deg": tangent, "length_mm": lengths})
    return out


# --- corpus ---------------------------------------------------------------------------------------

def _cases(limit: int | None) -> list[Path]:
    found = []
    for group in ("random", "sweep"):
        for spec in sorted((SHARED / "corpus" / group).glob("*/specification.json")):
            names = json.loads(spec.read_text())["pattern"]["panels"]
            if any("sleeve" in n for n in names):
                found.append(spec.parent)
    return found[:limit] if limit else found


def _load(case: Path):
    from d2gc.spec.body import read_body
    from d2gc.spec.design import read_design
    from d2gc.spec.source import load_path

    design, _ = read_design(load_path(str(case / "design.yaml"))[0])
    body, _ = read_body(load_path(str(case / "body.yaml"))[0])
    return design, body


def _compile(design, body, program: str | None) -> dict | None:
    from d2gc.compiler import gcjson
    from d2gc.compiler.pipeline import compile_design

    result = compile_design(design, body, program=program)
    if not result.ok:
        return None
    return json.loads(gcjson.dumps(result.pattern))


def _summary(label: str, records: list[dict]) -> str:
    lengths = np.array([x for r in records for x in r["length_mm"]]) if records else np.zeros(0)
    tangents = np.array([x for r in records for x in r["tangent_deg"]]) if records else np.zeros(0)
    if not len(lengths) or not len(tangents):
        return f"{label:10s} no sleeves measured"
    return (f"{label:10s} sleeves {len(records):4d} | length mismatch mm: median {np.median(lengths):9.2e} "
            f"p95 {np.percentile(lengths, 95):9.2e} max {lengths.max():9.2e} | tangent error deg: median "
            f"{np.median(tangents):9.2e} p95 {np.percentile(tangents, 95):9.2e} max {tangents.max():9.2e}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--limit", type=int, default=None, help="only the first N cases")
    parser.add_argument("--program", default=None, help="entry program (default: the built-in library)")
    args = parser.parse_args(argv)
    if not (SHARED / "corpus").is_dir():
        print("no ../shared/corpus next to the repository; nothing to measure")
        return 1
    gc_all, gc_records, d2_records, failed = [], [], [], []
    for case in _cases(args.limit):
        design, body = _load(case)
        gc = measure(json.loads((case / "specification.json").read_text()), design, body)
        gc_all += gc
        spec = _compile(design, body, args.program)
        if spec is None:
            failed.append(case.name)
            continue
        gc_records += gc
        d2_records += measure(spec, design, body)
    print("cases both compiled (side by side):")
    print(_summary("GarmentCode", gc_records))
    print(_summary("d2gc", d2_records))
    print("all GarmentCode corpus cases with sleeves:")
    print(_summary("GarmentCode", gc_all))
    if failed:
        print(f"d2gc did not compile {len(failed)} cases: {', '.join(failed[:10])}{' ...' if len(failed) > 10 else ''}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
