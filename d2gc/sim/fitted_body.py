"""A body mesh made from body measurements: anny's parametric body fitted to them, arms posed.

anny (PyPI, Apache-2.0 code, CC0 MakeHuman data) makes a watertight body from six phenotype
values in [0, 1] (gender, age, muscle, weight, height, proportions) and MakeHuman's local
changes (sliders in [-1, 1]); it is rigged. d2gc fits, by bounded least squares:

* the six phenotypes to the height, bust, underbust, waist, hips and thigh girth;
* eight local changes (neck girth, wrist girth, shoulder distance, upper + lower arm length, the
  torso's V shape, bust, underbust and waist girths) to ``neck_w``, ``wrist``, ``shoulder_w``,
  ``arm_length``, bust, underbust and waist (narrowing anny's shoulders to GarmentCode's narrows
  the chest and widens the waist, which the girths give back);
* the two in turn, up to three rounds, until every residual is within 1 mm;

with the arms in mean_all's A-pose (measured as GarmentCode measures it, 45.5 degrees), then
poses the arms straight, hanging ``arm_pose_angle`` below the horizontal in the frontal plane
(the upper arm is turned at the shoulder joint, the forearm at the elbow in line with it),
because GarmentCode drafts and places the sleeves for that pose. The shape measurements are
those of the reference pose (a tape measure's are pose-free); the angle is the final mesh's.

The mesh is measured the way :mod:`d2gc.sim.measure_body` measures any mesh. Its definitions
are tape-measure ones; GarmentCode's are landmark vertices of its own body model, and the two
differ on GarmentCode's ``mean_all.obj`` by ``GARMENTCODE_OFFSET``. The fit aims at
GarmentCode's value plus that offset, so that the fitted body is the body GarmentCode drafted
for, not one that merely shares the numbers under other definitions. The residual of every
measurement is reported in GarmentCode's terms (d2gc's measure minus the offset minus the
target). The fit is cached per measurement set (``$D2GC_CACHE_DIR`` or ``~/.cache/d2gc``).

anny stands Z up facing -Y, in metres; the mesh is turned into GarmentCode's frame (Y up,
facing +Z), feet on y = 0, hips centred where GarmentCode's mean body has them, because
GarmentCode places panels in that frame.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Mapping

import numpy as np

from d2gc.sim.bodymesh import BodyMesh, read_body_mesh
from d2gc.sim.measure_body import (GARMENTCODE_OFFSET, LIMB_MEASUREMENTS, TORSO_MEASUREMENTS, measure_all,
                                   measure_limbs)

FITTED = TORSO_MEASUREMENTS + LIMB_MEASUREMENTS
SHAPE_FITTED = tuple(k for k in FITTED if k != "arm_pose_angle")
FIT_VERSION = 3
# Hip-slice centre (x, z) of GarmentCode's mean_all body, metres: the fitted body is put there.
HIP_CENTRE_XZ = (0.0, -0.005)
# anny's local changes fitted, by the name of their value (labels under one name move together):
# the limbs' measures move with the first four; the V shape (shoulders against waist) narrows the
# shoulders more than the shoulder distance alone can (anny's are ~4 cm wider than mean_all's),
# which takes the bust with it and widens the waist: the three girths give that back.
LOCAL_CHANGES = {
    "neck": ("measure-neck-circ-incr",),
    "wrist": ("measure-wrist-circ-incr",),
    "shoulders": ("measure-shoulder-dist-incr",),
    "arms": ("measure-upperarm-length-incr", "measure-lowerarm-length-incr"),
    "vshape": ("torso-vshape-incr",),
    "bust": ("measure-bust-circ-incr",),
    "underbust": ("measure-underbust-circ-incr",),
    "waist": ("measure-waist-circ-incr",),
}
# MakeHuman's sliders span [-1, 1]; its targets are linear displacements that extrapolate smoothly
# a little further, which anny's shoulders need to come down to GarmentCode's female body's.
LOCAL_CHANGE_LIMIT = 1.5
LIMB_SHAPE = ("neck_w", "wrist", "shoulder_w", "arm_length")
ARM_BONES = {"L": ("upperarm01.L", "lowerarm01.L", "wrist.L"), "R": ("upperarm01.R", "lowerarm01.R", "wrist.R")}
# Evaluation budgets (function evaluations, the finite-difference Jacobians not counted) of the stages.
_PHENOTYPE_EVALUATIONS = 15
_LOCAL_EVALUATIONS = 8
_ROUNDS = 3
_POSE_ITERATIONS = 4
POSE_TOLERANCE_DEG = 0.1
# The arm pose the shape is fitted and measured in: mean_all's, where GARMENTCODE_OFFSET was measured
# (the shoulder point is only found with the arms well down: at 10 degrees the outline has no turn).
REFERENCE_ARM_POSE_DEG = 45.483
_JACOBIAN_STEP = 0.05  # of a phenotype or local change value: a few mm of the measures
FIT_TOLERANCE = 0.1  # cm: a stage stops once every residual it fits is this small
_FAILED_RESIDUAL = 50.0  # what a measurement that could not be taken counts as (cm)


@dataclass(frozen=True)
class FittedBody:
    mesh: BodyMesh
    parameters: dict  # {"phenotypes": {...}, "local_changes": {...}, "arm_angle_deg": float}
    target: dict[str, float]  # GarmentCode's values (cm, degrees)
    measured: dict[str, float]  # d2gc's measures of the fitted mesh (cm, degrees)
    cached: bool

    @property
    def phenotypes(self) -> dict[str, float]:
        return self.parameters["phenotypes"]

    @property
    def residuals(self) -> dict[str, float]:
        """Fitted minus target, in GarmentCode's terms (d2gc's measure less its offset)."""
        return {k: self.measured[k] - GARMENTCODE_OFFSET[k] - self.target[k] for k in self.target}

    def to_json(self) -> dict:
        return {"parameters": self.parameters, "target": self.target, "measured_d2gc": self.measured,
                "garmentcode_offset": {k: GARMENTCODE_OFFSET[k] for k in self.target},
                "residual": {k: round(v, 3) for k, v in self.residuals.items()}, "cached": self.cached}


def cache_dir() -> Path:
    root = Path(os.environ.get("D2GC_CACHE_DIR", Path.home() / ".cache" / "d2gc"))
    os.environ.setdefault("ANNY_CACHE_DIR", str(root / "anny"))
    return root


class _Anny:
    """The anny model, built once per process (its first build writes ~1 GB of cache)."""

    model = None

    @classmethod
    def get(cls):
        if cls.model is None:
            cache_dir()
            import anny  # optional dependency, imported only when a body is fitted
            import torch

            torch.set_num_threads(1)  # measuring dominates; a forward pass takes ~20 ms anyway
            labels = [name for names in LOCAL_CHANGES.values() for name in names]
            cls.model = anny.Anny(topology="anny", local_changes=labels)
        return cls.model


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking direction a to direction b (Rodrigues)."""
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    v, c = np.cross(a, b), float(a @ b)
    vx = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + vx + vx @ vx / (1.0 + c)


def _arm_pose(model, bone_poses, angle_deg: float) -> dict:
    """Pose deltas that straighten both arms along a line ``angle_deg`` below the horizontal,
    in the frontal plane (anny's frame: x lateral, z up). anny's deltas are local: the upper
    arm's turns it about the shoulder joint in the world frame; the forearm's is expressed
    before its parent's turn, hence the conjugation."""
    import torch

    heads = {name: bone_poses[model.bone_labels.index(name), :3, 3] for bones in ARM_BONES.values()
             for name in bones}
    angle = np.radians(angle_deg)
    deltas = {}
    for upper, lower, wrist in ARM_BONES.values():
        s, e, w = heads[upper], heads[lower], heads[wrist]
        goal = np.array([np.sign(s[0]) * np.cos(angle), 0.0, -np.sin(angle)])
        turn_upper = _rotation_between(e - s, goal)
        turn_lower = _rotation_between(turn_upper @ (w - e), goal)
        for bone, rot in ((upper, turn_upper), (lower, turn_upper.T @ turn_lower @ turn_upper)):
            t = torch.eye(4, dtype=model.dtype)[None].clone()
            t[0, :3, :3] = torch.as_tensor(rot, dtype=model.dtype)
            deltas[bone] = t
    return deltas


def _anny_output(phenotypes: Mapping[str, float], local_changes: Mapping[str, float] | None,
                 arm_angle_deg: float | None) -> dict:
    import torch

    model = _Anny.get()

    def batch(values):
        return {k: torch.tensor([float(v)], dtype=model.dtype) for k, v in values.items()}

    local = batch({name: local_changes.get(key, 0.0) for key, names in LOCAL_CHANGES.items()
                   for name in names}) if local_changes else None
    kwargs = batch({k: phenotypes[k] for k in model.phenotype_labels})
    with torch.no_grad():
        out = model(phenotype_kwargs=kwargs, local_changes_kwargs=local)
        if arm_angle_deg is not None:
            pose = _arm_pose(model, out["bone_poses"][0].cpu().numpy().astype(float), arm_angle_deg)
            out = model(pose_parameters=pose, phenotype_kwargs=kwargs, local_changes_kwargs=local)
    return out


def _to_garmentcode_frame(points: np.ndarray) -> np.ndarray:
    return np.stack([points[:, 0], points[:, 2], -points[:, 1]], axis=1)  # Z up facing -Y -> Y up facing +Z


def anny_mesh(phenotypes: Mapping[str, float], local_changes: Mapping[str, float] | None = None,
              arm_angle_deg: float | None = None) -> BodyMesh:
    """anny's body for these parameters in GarmentCode's frame; arms posed when an angle is given
    (the angle of anny's arm bones below the horizontal, see :func:`pose_arms`)."""
    return _anny_body(phenotypes, local_changes, arm_angle_deg)[0]


def arm_joints(phenotypes: Mapping[str, float], local_changes: Mapping[str, float] | None = None,
               arm_angle_deg: float | None = None) -> dict[str, np.ndarray]:
    """Shoulder, elbow and wrist joint centres of both arms (GarmentCode's frame, the mesh's
    placement), keyed like ``"upperarm01.L"``; to check that a pose is what it should be."""
    return _anny_body(phenotypes, local_changes, arm_angle_deg)[1]


def _anny_body(phenotypes, local_changes, arm_angle_deg) -> tuple[BodyMesh, dict[str, np.ndarray]]:
    model = _Anny.get()
    out = _anny_output(phenotypes, local_changes, arm_angle_deg)
    v = _to_garmentcode_frame(out["vertices"][0].cpu().numpy().astype(float))
    poses = out["bone_poses"][0].cpu().numpy().astype(float)
    names = [name for bones in ARM_BONES.values() for name in bones]
    joints = _to_garmentcode_frame(np.array([poses[model.bone_labels.index(n), :3, 3] for n in names]))
    floor = v[:, 1].min()
    v[:, 1] -= floor
    joints[:, 1] -= floor
    body, shift = _centre_hips(BodyMesh(v, model.faces.cpu().numpy().astype(np.int64), "anny"))
    return body, dict(zip(names, joints + shift))


def _centre_hips(body: BodyMesh) -> tuple[BodyMesh, np.ndarray]:
    """The body moved (in x, z) so that its hip slice is centred at HIP_CENTRE_XZ; and the shift."""
    from d2gc.sim.bodymesh import HIP_WINDOW, slice_loops

    y = body.height * sum(HIP_WINDOW) / 2
    loops = [p for p in slice_loops(body, y) if len(p) >= 3]
    centre = min(loops, key=lambda p: abs(float(np.median(p[:, 0])))).mean(axis=0) if loops else np.zeros(2)
    shift = np.array([HIP_CENTRE_XZ[0] - centre[0], 0.0, HIP_CENTRE_XZ[1] - centre[1]])
    return BodyMesh(body.vertices + shift, body.triangles, body.source), shift


def _key(target: Mapping[str, float]) -> str:
    doc = json.dumps({"v": FIT_VERSION, "m": {k: round(float(target[k]), 4) for k in FITTED}}, sort_keys=True)
    return hashlib.sha256(doc.encode()).hexdigest()[:20]


class _Evaluator:
    """Measures anny for a parameter vector (6 phenotypes in [0, 1], then one value within
    ±LOCAL_CHANGE_LIMIT per LOCAL_CHANGES entry) at a bone arm angle; remembers what it measured."""

    def __init__(self, goal: Mapping[str, float]):
        self.labels = list(_Anny.get().phenotype_labels)
        self.goal = goal
        self.memo: dict[tuple, dict[str, float]] = {}

    def split(self, x) -> tuple[dict, dict]:
        n = len(self.labels)
        return dict(zip(self.labels, map(float, x[:n]))), dict(zip(LOCAL_CHANGES, map(float, x[n:])))

    def measure(self, x, angle: float) -> dict[str, float]:
        key = (*np.round(x, 6), round(angle, 4))
        if key not in self.memo:
            phenotypes, local = self.split(x)
            self.memo[key] = measure_all(anny_mesh(phenotypes, local, angle))
        return self.memo[key]

    def residual(self, names, x, angle: float) -> np.ndarray:
        m = self.measure(x, angle)
        r = np.array([m[k] - self.goal[k] for k in names])
        return np.where(np.isfinite(r), r, _FAILED_RESIDUAL)


class _Converged(Exception):
    """Raised from inside the least-squares loop once every residual is within FIT_TOLERANCE."""

    def __init__(self, x: np.ndarray):
        super().__init__("converged")
        self.x = x


def _least_squares(fun: Callable, x0: np.ndarray, lower: np.ndarray, upper: np.ndarray, evaluations: int):
    """Bounded least squares that stops as soon as every residual is within FIT_TOLERANCE (the
    measures are only smooth to about a millimetre, so scipy's own tolerances would never stop
    it before the evaluation budget)."""
    from scipy.optimize import least_squares

    def checked(x):
        r = fun(x)
        if np.max(np.abs(r)) < FIT_TOLERANCE:
            raise _Converged(np.array(x))
        return r

    def jacobian(x):
        # Forward differences with an absolute step (scipy's relative one is zero at x = 0),
        # stepping backwards at an upper bound.
        r = checked(x)
        columns = []
        for i in range(len(x)):
            h = _JACOBIAN_STEP if x[i] + _JACOBIAN_STEP <= upper[i] else -_JACOBIAN_STEP
            moved = np.array(x, dtype=float)
            moved[i] += h
            columns.append((checked(moved) - r) / h)
        return np.stack(columns, axis=1)

    try:
        sol = least_squares(checked, x0, jac=jacobian, bounds=(lower, upper), max_nfev=evaluations,
                            x_scale=0.3, ftol=1e-4, xtol=1e-4)
    except _Converged as done:
        return done.x
    return sol.x


def pose_arms(angle_of: Callable[[float], float], goal_deg: float) -> float:
    """The bone angle whose measured arm angle is ``goal_deg`` (secant steps from the goal itself;
    the measured angle follows the bone angle nearly one to one)."""
    a0, a1 = goal_deg, goal_deg + 2.0
    f0, f1 = angle_of(a0) - goal_deg, angle_of(a1) - goal_deg
    for _ in range(_POSE_ITERATIONS):
        if abs(f1) < POSE_TOLERANCE_DEG or f1 == f0:
            break
        a0, a1, f0 = a1, a1 - f1 * (a1 - a0) / (f1 - f0), f1
        f1 = angle_of(a1) - goal_deg
    return a1 if abs(f1) <= abs(f0) else a0


def _fit(target: Mapping[str, float]) -> dict:
    goal = {k: float(target[k]) + GARMENTCODE_OFFSET[k] for k in FITTED}
    ev = _Evaluator(goal)
    n_ph, n_lc = len(ev.labels), len(LOCAL_CHANGES)
    lower = np.r_[np.zeros(n_ph), np.full(n_lc, -LOCAL_CHANGE_LIMIT)]
    upper = np.r_[np.ones(n_ph), np.full(n_lc, LOCAL_CHANGE_LIMIT)]
    x = np.r_[np.full(n_ph, 0.5), np.zeros(n_lc)]

    reference_goal = REFERENCE_ARM_POSE_DEG + GARMENTCODE_OFFSET["arm_pose_angle"]

    def pose(x):
        return pose_arms(lambda a: ev.measure(x, a)["arm_pose_angle"], reference_goal)

    # The shape is fitted with the arms in the reference pose; first the pose, then, in rounds, the
    # phenotypes to the torso and the local changes to the limbs (and to the bust, which narrowing
    # the shoulders changes) until every residual is small; then the pose again for the final shape.
    angle = pose(x)
    local_goals = LIMB_SHAPE + ("bust", "underbust", "waist")
    for _ in range(_ROUNDS):
        x[:n_ph] = _least_squares(lambda p: ev.residual(TORSO_MEASUREMENTS, np.r_[p, x[n_ph:]], angle),
                                  x[:n_ph], lower[:n_ph], upper[:n_ph], _PHENOTYPE_EVALUATIONS)
        x[n_ph:] = _least_squares(lambda q: ev.residual(local_goals, np.r_[x[:n_ph], q], angle),
                                  x[n_ph:], lower[n_ph:], upper[n_ph:], _LOCAL_EVALUATIONS)
        if np.max(np.abs(ev.residual(SHAPE_FITTED, x, angle))) < FIT_TOLERANCE:
            break
    angle = pose(x)
    phenotypes, local = ev.split(x)
    # Turning the arm line by some angle turns the shoulder -> wrist line by as much (to ~0.5 deg).
    final = angle + float(target["arm_pose_angle"]) - REFERENCE_ARM_POSE_DEG
    return {"phenotypes": phenotypes, "local_changes": local, "arm_angle_deg": final,
            "reference_arm_angle_deg": float(angle), "evaluations": len(ev.memo)}


def _write_obj(path: Path, mesh: BodyMesh) -> None:
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mesh.vertices]
    lines += [f"f {a} {b} {c}" for a, b, c in mesh.triangles + 1]
    _write_cache(path, "\n".join(lines) + "\n")


def _write_cache(path: Path, text: str) -> None:
    """A cache file, atomically (drapes running side by side may fit the same body at once:
    a reader must never see half a mesh)."""
    from d2gc.files.writing import write_file

    write_file(path, text.encode("utf-8"), folder=path.parent)


def _cache_paths(target: Mapping[str, float]) -> tuple[Path, Path]:
    folder = cache_dir() / "bodies"
    key = _key(target)
    return folder / f"{key}.obj", folder / f"{key}.json"


def cached_fit(measurements: Mapping[str, float]) -> FittedBody | None:
    """The fitted body of these measurements if it is in the cache, else None (never fits)."""
    target = {k: float(measurements[k]) for k in FITTED}
    obj, meta = _cache_paths(target)
    if not (obj.exists() and meta.exists()):
        return None
    doc = json.loads(meta.read_text())
    return FittedBody(read_body_mesh(obj), doc["parameters"], target, doc["measured_d2gc"], True)


def fitted_body(measurements: Mapping[str, float]) -> FittedBody:
    """anny fitted to the measurements (GarmentCode's names, cm and degrees), arms posed; from
    the cache when this measurement set was fitted before."""
    cached = cached_fit(measurements)
    if cached is not None:
        return cached
    target = {k: float(measurements[k]) for k in FITTED}
    obj, meta = _cache_paths(target)
    started = time.perf_counter()
    parameters = _fit(target)
    parameters["seconds"] = round(time.perf_counter() - started, 1)
    shape = parameters["phenotypes"], parameters["local_changes"]
    mesh = anny_mesh(*shape, parameters["arm_angle_deg"])
    measured = {**measure_all(anny_mesh(*shape, parameters["reference_arm_angle_deg"])),
                "arm_pose_angle": measure_limbs(mesh)[0]["arm_pose_angle"]}
    _write_obj(obj, mesh)
    result = FittedBody(BodyMesh(mesh.vertices, mesh.triangles, str(obj)), parameters, target,
                        {k: measured[k] for k in FITTED}, False)
    _write_cache(meta, json.dumps(result.to_json(), indent=2, sort_keys=True) + "\n")
    return result
