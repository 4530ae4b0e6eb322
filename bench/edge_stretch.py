"""How far a draped garment's labelled edges (its waist, by default) are stretched.

    python bench/edge_stretch.py PATTERN.json DRAPE.obj [--label lower_interface] [--resolution 1.0]

Meshes the pattern as the drape does (so the vertex ids match the drape's OBJ, which keeps the
garment's vertex order), then prints, for every edge with the label, its length at rest and in
the drape and the stretch between them, and the mean height of those edges before and after.
A skirt that slides down over the hips shows it here: its waist stretched to the hips' girth.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from d2gc.compiler.gcjson import read_pattern_file  # noqa: E402
from d2gc.sim.drape import mesh_for_drape  # noqa: E402


def obj_vertices(path: Path) -> np.ndarray:
    return np.array([[float(v) for v in line.split()[1:4]] for line in path.read_text().splitlines()
                     if line.startswith("v ")])


def polyline_length(points: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pattern")
    ap.add_argument("drape")
    ap.add_argument("--label", default="lower_interface")
    ap.add_argument("--resolution", type=float, default=1.0)
    args = ap.parse_args()

    pattern = read_pattern_file(args.pattern)[0]
    if pattern is None:
        raise SystemExit(f"{args.pattern}: not a readable pattern")
    garment = mesh_for_drape(pattern, args.resolution).garment
    if garment is None:
        raise SystemExit(f"{args.pattern}: the pattern does not mesh")
    draped = obj_vertices(Path(args.drape))
    if len(draped) != garment.vertex_count:
        raise SystemExit(f"{args.drape}: {len(draped)} vertices, the pattern meshes to {garment.vertex_count}")
    rest = garment.positions() * 0.01
    ids_all = []
    for pi, panel in enumerate(pattern.panels):
        for k, edge in enumerate(panel.edges):
            if edge.label != args.label:
                continue
            ids = garment.global_edge_vertices(pi, k)
            ids_all.append(ids)
            before, after = polyline_length(rest[ids]), polyline_length(draped[ids])
            print(f"{panel.name} edge {k}: {100 * before:.1f} cm at rest, {100 * after:.1f} cm draped "
                  f"({100 * (after / before - 1):+.0f} %)")
    if not ids_all:
        print(f"no edge labelled {args.label!r}")
        return 1
    ids = np.unique(np.concatenate(ids_all))
    print(f"mean height {rest[ids, 1].mean():.3f} m at the start, {draped[ids, 1].mean():.3f} m draped")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
