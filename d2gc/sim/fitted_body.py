"""A body mesh made from body measurements: anny's parametric body fitted to them.

anny (PyPI, Apache-2.0 code, CC0 MakeHuman data) makes a watertight body from six
phenotype values in [0, 1] (gender, age, muscle, weight, height, proportions). We choose
them by least squares so that the mesh, measured as :func:`measure_body` measures it
(plane slices, convex-hull girths), matches the body's height, bust, underbust, waist,
hips and thigh girth. The residual of every measurement is reported, so a user sees how
well the drape body agrees with the drafting body. The fit is cached per measurement set
(``$D2GC_CACHE_DIR`` or ``~/.cache/d2gc``), so a body file is fitted once.

anny stands Z up facing -Y, in metres; the mesh is turned into GarmentCode's frame
(Y up, facing +Z), feet on y = 0, hips centred where GarmentCode's mean body has them,
because GarmentCode places panels in that frame.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping

import numpy as np

from d2gc.sim.bodymesh import BodyMesh, measure_body, read_body_mesh

FITTED = ("height", "bust", "underbust", "waist", "hips", "leg_circ")
FIT_VERSION = 1
# Hip-slice centre (x, z) of GarmentCode's mean_all body, metres: the fitted body is put there.
HIP_CENTRE_XZ = (0.0, -0.005)
_MAX_EVALUATIONS = 80


@dataclass(frozen=True)
class FittedBody:
    mesh: BodyMesh
    phenotypes: dict[str, float]
    target: dict[str, float]  # cm
    measured: dict[str, float]  # cm, on the fitted mesh
    cached: bool

    @property
    def residuals(self) -> dict[str, float]:
        return {k: self.measured[k] - self.target[k] for k in self.target}

    def to_json(self) -> dict:
        return {"phenotypes": self.phenotypes, "target_cm": self.target, "measured_cm": self.measured,
                "residual_cm": {k: round(v, 3) for k, v in self.residuals.items()}, "cached": self.cached}


def cache_dir() -> Path:
    root = Path(os.environ.get("D2GC_CACHE_DIR", Path.home() / ".cache" / "d2gc"))
    os.environ.setdefault("ANNY_CACHE_DIR", str(root / "anny"))
    return root


class _Anny:
    """The anny model, built once per process (its first build writes ~800 MB of cache)."""

    model = None

    @classmethod
    def get(cls):
        if cls.model is None:
            cache_dir()
            import anny  # noqa: F401 - optional dependency, imported only when a body is fitted

            cls.model = anny.Anny(topology="anny")
        return cls.model


def anny_mesh(phenotypes: Mapping[str, float]) -> BodyMesh:
    import torch

    model = _Anny.get()
    kwargs = {k: torch.tensor([float(phenotypes[k])], dtype=model.dtype) for k in model.phenotype_labels}
    with torch.no_grad():
        v = model(phenotype_kwargs=kwargs)["vertices"][0].cpu().numpy().astype(float)
    faces = model.faces.cpu().numpy().astype(np.int64)
    v = np.stack([v[:, 0], v[:, 2], -v[:, 1]], axis=1)  # Z up facing -Y -> Y up facing +Z
    v[:, 1] -= v[:, 1].min()
    return _centre_hips(BodyMesh(v, faces, "anny"))


def _centre_hips(body: BodyMesh) -> BodyMesh:
    from d2gc.sim.bodymesh import HIP_WINDOW, slice_loops

    y = body.height * sum(HIP_WINDOW) / 2
    loops = [p for p in slice_loops(body, y) if len(p) >= 3]
    centre = min(loops, key=lambda p: abs(float(np.median(p[:, 0])))).mean(axis=0) if loops else np.zeros(2)
    shift = np.array([HIP_CENTRE_XZ[0] - centre[0], 0.0, HIP_CENTRE_XZ[1] - centre[1]])
    return BodyMesh(body.vertices + shift, body.triangles, body.source)


def _key(target: Mapping[str, float]) -> str:
    doc = json.dumps({"v": FIT_VERSION, "m": {k: round(float(target[k]), 4) for k in FITTED}}, sort_keys=True)
    return hashlib.sha256(doc.encode()).hexdigest()[:20]


def _fit(target: Mapping[str, float]):
    from scipy.optimize import least_squares

    labels = list(_Anny.get().phenotype_labels)
    goal = np.array([float(target[k]) for k in FITTED])
    memo: dict[tuple, np.ndarray] = {}

    def residual(x):
        key = tuple(np.round(x, 6))
        if key not in memo:
            m = measure_body(anny_mesh(dict(zip(labels, x))))
            memo[key] = np.array([m[k] for k in FITTED]) - goal
        return memo[key]

    x0 = np.full(len(labels), 0.5)
    sol = least_squares(residual, x0, bounds=(0.0, 1.0), diff_step=0.05, max_nfev=_MAX_EVALUATIONS, x_scale=0.3)
    return dict(zip(labels, (float(v) for v in sol.x)))


def fitted_body(measurements: Mapping[str, float]) -> FittedBody:
    """anny fitted to the measurements (cm), from the cache when it was fitted before."""
    target = {k: float(measurements[k]) for k in FITTED}
    folder = cache_dir() / "bodies"
    key = _key(target)
    obj, meta = folder / f"{key}.obj", folder / f"{key}.json"
    if obj.exists() and meta.exists():
        doc = json.loads(meta.read_text())
        return FittedBody(read_body_mesh(obj), doc["phenotypes"], target, doc["measured_cm"], True)
    phenotypes = _fit(target)
    mesh = anny_mesh(phenotypes)
    measured = measure_body(mesh)
    folder.mkdir(parents=True, exist_ok=True)
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mesh.vertices]
    lines += [f"f {a} {b} {c}" for a, b, c in mesh.triangles + 1]
    obj.write_text("\n".join(lines) + "\n")
    result = FittedBody(BodyMesh(mesh.vertices, mesh.triangles, str(obj)), phenotypes, target,
                        {k: measured[k] for k in FITTED}, False)
    meta.write_text(json.dumps(result.to_json(), indent=2, sort_keys=True) + "\n")
    return result
