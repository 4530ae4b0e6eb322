"""Write one body mesh per body the corpus drafts for, for ``drape_gpu.py --bodies DIR``.

    python bench/corpus_bodies.py DIR

For each body named by the `ok` cases' meta.json (mean_all, mean_female, mean_male): GarmentCode's
own mesh where ../shared/garmentcode/bodies has one (mean_all.obj), else anny fitted to the
case's body.yaml (d2gc.sim.fitted_body: from its cache when fitted before, else a 7-10 minute fit
that needs anny + torch). Prints each body with its source and the fit's residuals. A body name
whose cases disagree on the measurements is refused: one file per name could not serve them all.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drape_gpu import SHARED, body_name, ok_cases  # noqa: E402 - bench/ is on sys.path here


def measurements_by_body() -> dict[str, str]:
    """body name -> the body.yaml text its cases share."""
    texts: dict[str, set[str]] = {}
    for case in ok_cases("*/*"):
        texts.setdefault(body_name(case), set()).add((case / "body.yaml").read_text())
    mixed = sorted(name for name, found in texts.items() if len(found) > 1)
    if mixed:
        raise SystemExit(f"cases named {', '.join(mixed)} disagree on the measurements")
    return {name: found.pop() for name, found in sorted(texts.items())}


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out", type=Path, help="folder for the meshes (created)")
    out = parser.parse_args(argv).out
    out.mkdir(parents=True, exist_ok=True)
    for name, text in measurements_by_body().items():
        own = SHARED / "garmentcode" / "bodies" / f"{name}.obj"
        if own.is_file():
            shutil.copyfile(own, out / f"{name}.obj")
            print(f"{name}: GarmentCode's {own.name}")
            continue
        from d2gc.sim.fitted_body import fitted_body

        fit = fitted_body(yaml.safe_load(text)["body"])
        shutil.copyfile(fit.mesh.source, out / f"{name}.obj")
        worst = max(fit.residuals.items(), key=lambda item: abs(item[1]))
        print(f"{name}: anny fitted ({'cached' if fit.cached else 'fitted now'}), "
              f"largest residual {worst[0]} {worst[1]:+.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
