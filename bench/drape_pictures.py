"""Front and back pictures of draped meshes fetched from the GPU machine (``run.sh "objs TAG"``).

    python bench/drape_pictures.py RUN_DIR BODIES_DIR OUT_DIR [--case GLOB]

RUN_DIR holds ``cases/<corpus folder>/<case>/drape.obj`` (the unpacked objs-TAG.tar.xz); each case
is drawn on the body it was draped on: ``BODIES_DIR/<body>.obj`` for the body its ``meta.json``
in ../shared/corpus names (the benchmark's --bodies), with one shade per panel (the OBJ's groups)
and a thin line at the body's lowest point, the floor. Writes OUT_DIR/<case>-front.png and -back.png.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drape_gpu import body_name  # noqa: E402 - bench/ is on sys.path when this script runs
from d2gc.sim.bodymesh import read_body_mesh  # noqa: E402
from d2gc.sim.pictures import GARMENT_RGB, render_views  # noqa: E402

CORPUS = ROOT.parent / "shared" / "corpus"


def read_drape_obj(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices, triangles (0-based) and each triangle's group index, from d2gc's drape OBJ."""
    verts, tris, groups = [], [], []
    group = -1
    for line in path.read_text().splitlines():
        head = line[:2]
        if head == "v ":
            verts.append([float(v) for v in line.split()[1:4]])
        elif head == "g ":
            group += 1
        elif head == "f ":
            tris.append([int(w.split("/")[0]) - 1 for w in line.split()[1:4]])
            groups.append(max(group, 0))
    return np.array(verts), np.array(tris, dtype=int), np.array(groups, dtype=int)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("bodies_dir")
    ap.add_argument("out_dir")
    ap.add_argument("--case", default="*/*")
    args = ap.parse_args()
    out = Path(args.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    bodies: dict[str, object] = {}
    for obj in sorted((Path(args.run_dir) / "cases").glob(f"{args.case}/drape.obj")):
        case = f"{obj.parent.parent.name}/{obj.parent.name}"
        name = body_name(CORPUS / case) or "mean_all"
        if name not in bodies:
            bodies[name] = read_body_mesh(Path(args.bodies_dir) / f"{name}.obj")
        body = bodies[name]
        x, tris, groups = read_drape_obj(obj)
        shade = 0.75 + 0.25 * (groups % 3) / 2  # neighbouring panels told apart
        rgb = np.asarray(GARMENT_RGB)[None, :] * shade[:, None]
        stem = obj.parent.name
        render_views(body.vertices, body.triangles, x, tris, rgb,
                     {"front": out / f"{stem}-front.png", "back": out / f"{stem}-back.png"})
        low = body.vertices[:, 1].min()
        print(f"{case}: {len(x)} vertices on {name}; lowest cloth {100 * (x[:, 1].min() - low):.1f} cm "
              f"above the body's lowest point; {100 * np.mean(x[:, 1] < low + 0.02):.2f} % within 2 cm of it")
    return 0


if __name__ == "__main__":
    sys.exit(main())
