"""Mesh every `ok` case of ../shared/corpus and report triangle quality.

    python bench/mesh_quality.py [--resolution 1.0] [--cases GLOB]

Prints how many patterns mesh, the triangle count, the triangles with an angle under
20 degrees and what forces each one: an outline corner sharper than 25 degrees, an
outline segment shorter than half the target length next to it (an edge shorter than
the target, e.g. the narrow ends of cuff strips), or a part of the outline narrower than
half the target length (a panel tapering to a tip); "other" is the mesher's own doing.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from drape_gpu import ok_cases  # noqa: E402 - bench/ is on sys.path when this script runs
from d2gc.pattern.gcjson import read_pattern_file  # noqa: E402
from d2gc.sim.mesh import MeshingError, PanelMesh, mesh_pattern, triangle_angles_deg  # noqa: E402

GOOD_ANGLE_DEG = 20.0
SHARP_CORNER_DEG = 25.0


def outline_features(panel: PanelMesh) -> tuple[int, np.ndarray, np.ndarray]:
    """(boundary vertex count, corner angle at each boundary vertex in degrees, length of the
    segment from each boundary vertex to the next)."""
    n = sum(len(ids) - 1 for ids in panel.edge_vertices)
    loop = panel.uv[:n]
    to_prev, to_next = np.roll(loop, 1, axis=0) - loop, np.roll(loop, -1, axis=0) - loop
    cos = (to_prev * to_next).sum(1) / np.linalg.norm(to_prev, axis=1) / np.linalg.norm(to_next, axis=1)
    return n, np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))), np.linalg.norm(to_next, axis=1)


def cause(uv: np.ndarray, triangle: np.ndarray, angles: np.ndarray, n: int, corner: np.ndarray,
          segment: np.ndarray, h: float) -> str:
    """Why this triangle has a small angle."""
    apex = triangle[angles.argmin()]
    if apex < n and corner[apex] < SHARP_CORNER_DEG:
        return "sharp outline corner"
    for a, b in ((triangle[0], triangle[1]), (triangle[1], triangle[2]), (triangle[2], triangle[0])):
        if a < n and b < n and (b - a) % n in (1, n - 1):
            first = a if (b - a) % n == 1 else b  # the segment runs first -> first + 1
            if segment[first] < 0.5 * h:
                return "short outline segment"
        elif a < n and b < n and np.linalg.norm(uv[a] - uv[b]) < 0.5 * h:
            return "narrow outline part"  # two far-apart stretches of the outline nearer than h / 2
    return "other"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--resolution", type=float, default=1.0)
    ap.add_argument("--cases", default="*/*")
    args = ap.parse_args()
    causes, failures, shares, total = Counter(), [], [], 0
    for case in ok_cases(args.cases):
        name = f"{case.parent.name}/{case.name}"
        pattern, _ = read_pattern_file(str(case / "specification.json"))
        try:
            garment = mesh_pattern(pattern, args.resolution)
        except MeshingError as exc:
            failures.append(f"{name}: {exc}")
            continue
        small = count = 0
        for panel in garment.panels:
            n, corner, segment = outline_features(panel)
            angles = triangle_angles_deg(panel.uv, panel.triangles)
            count += len(angles)
            for triangle, row in zip(panel.triangles, angles):
                if row.min() < GOOD_ANGLE_DEG:
                    small += 1
                    causes[cause(panel.uv, triangle, row, n, corner, segment, args.resolution)] += 1
        total += count
        shares.append((small / count, name))
    bad = sum(causes.values())
    print(f"{len(shares)} patterns meshed at {args.resolution} cm, {len(failures)} failed")
    for line in failures:
        print(f"  FAILED {line}")
    print(f"{total} triangles; {bad} ({100 * bad / max(total, 1):.4f} %) with an angle under {GOOD_ANGLE_DEG:g} deg, "
          f"in {sum(1 for s, _ in shares if s)} patterns; by cause: {dict(causes.most_common())}")
    for share, name in sorted(shares, reverse=True)[:5]:
        print(f"  {100 * share:.2f} %  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
