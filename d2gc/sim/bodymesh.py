"""Body meshes: reading a user's OBJ/PLY (metres, Y up) and measuring a mesh by slicing.

An OBJ or PLY file may be xz- or gzip-compressed (``body.obj.xz``, ``body.ply.gz``): the format
is the name's suffix before the compression suffix. The default body, GarmentCode's
``mean_all.obj`` (MIT, its licence beside it), ships compressed in ``d2gc/sim/bodies/``.

A body mesh is a plain (vertices, triangles) pair in metres. Measurements are taken as a
tailor takes them: a circumference is the perimeter of the convex hull of a horizontal
slice (a tape measure bridges the hollows), at the height where the measurement lives.
"""

from __future__ import annotations

import gzip
import lzma
import zlib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from d2gc.files.reading import FileRefused, read_file


class BodyMeshError(Exception):
    """A body mesh file that cannot be used; ``reason`` says why."""

    def __init__(self, path: str, reason: str):
        super().__init__(f"{path}: {reason}")
        self.path = path
        self.reason = reason


@dataclass(frozen=True)
class BodyMesh:
    vertices: np.ndarray  # (n, 3) metres, Y up, front +Z
    triangles: np.ndarray  # (m, 3)
    source: str = "<memory>"

    @property
    def height(self) -> float:
        return float(self.vertices[:, 1].max() - self.vertices[:, 1].min())


def _obj(text: str):
    verts, tris = [], []
    for line in text.splitlines():
        if line.startswith("v "):
            verts.append([float(x) for x in line.split()[1:4]])
        elif line.startswith("f "):
            ids = [int(tok.split("/")[0]) for tok in line.split()[1:]]
            ids = [i - 1 if i > 0 else len(verts) + i for i in ids]
            tris.extend([ids[0], ids[k], ids[k + 1]] for k in range(1, len(ids) - 1))
    return verts, tris


def _ply(text: str):
    lines = text.splitlines()
    if not lines or lines[0].strip() != "ply" or "ascii" not in lines[1]:
        raise ValueError("only ASCII PLY files are read")
    counts, end = {}, 0
    for i, line in enumerate(lines):
        parts = line.split()
        if parts[:1] == ["element"]:
            counts[parts[1]] = int(parts[2])
        if line.strip() == "end_header":
            end = i + 1
            break
    nv, nf = counts.get("vertex", 0), counts.get("face", 0)
    verts = [[float(x) for x in lines[end + i].split()[:3]] for i in range(nv)]
    tris = []
    for line in lines[end + nv:end + nv + nf]:
        ids = [int(x) for x in line.split()]
        ids = ids[1:1 + ids[0]]
        tris.extend([ids[0], ids[k], ids[k + 1]] for k in range(1, len(ids) - 1))
    return verts, tris


_READERS = {".obj": _obj, ".ply": _ply}
#: the largest body mesh file read, and the most text it may decompress to: a scanned body of a
#: million triangles is about 60 MB of OBJ text
MAX_MESH_BYTES = 200_000_000


def _bounded(decompressor_class, *args):
    """A decompressor that stops past MAX_MESH_BYTES of output (a small .xz can expand to GB)."""
    def decompress(data: bytes) -> bytes:
        decompressor = decompressor_class(*args)
        out = decompressor.decompress(data, MAX_MESH_BYTES + 1)
        if len(out) > MAX_MESH_BYTES:
            raise ValueError(f"it decompresses to more than {MAX_MESH_BYTES} bytes")
        if not decompressor.eof:
            raise ValueError("the compressed data ends early")
        return out
    return decompress


_DECOMPRESSORS = {".xz": _bounded(lzma.LZMADecompressor), ".gz": _bounded(zlib.decompressobj, 16 + zlib.MAX_WBITS)}

#: The body a pattern drafted for the mean measurements is draped on (package data).
DEFAULT_BODY_FILE = "mean_all.obj.xz"


def _mesh_text(path: Path) -> str:
    """The file's text, decompressed when its name ends in a compression suffix."""
    try:
        data = read_file(path, MAX_MESH_BYTES)  # a regular file only: never a pipe or /dev/zero
    except FileRefused as refusal:
        raise ValueError(refusal.message) from None
    decompress = _DECOMPRESSORS.get(path.suffix.lower())
    if decompress is not None:
        data = decompress(data)
    return data.decode("utf-8", errors="replace")


def _mesh_format(path: Path) -> str:
    """The mesh format's suffix: ``.obj`` for both ``body.obj`` and ``body.obj.xz``."""
    if path.suffix.lower() in _DECOMPRESSORS:
        path = path.with_suffix("")
    return path.suffix.lower()


def read_body_mesh(path: str | Path) -> BodyMesh:
    """Read an OBJ or ASCII PLY body in metres (optionally .xz/.gz-compressed); raise
    :class:`BodyMeshError` when unusable."""
    path = Path(path)
    reader = _READERS.get(_mesh_format(path))
    if reader is None:
        raise BodyMeshError(str(path), f"unknown mesh format {path.name!r} (OBJ or PLY expected, "
                                       "optionally compressed: .obj.xz, .ply.gz)")
    try:
        verts, tris = reader(_mesh_text(path))
    except (OSError, ValueError, IndexError, EOFError, lzma.LZMAError, gzip.BadGzipFile, zlib.error) as exc:
        raise BodyMeshError(str(path), f"cannot be read ({exc})") from None
    v = np.asarray(verts, dtype=float).reshape(-1, 3)
    t = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    if len(v) < 4 or len(t) < 4 or t.min() < 0 or t.max() >= len(v) or not np.isfinite(v).all():
        raise BodyMeshError(str(path), "no usable triangle mesh (too few or invalid vertices/faces)")
    height = v[:, 1].max() - v[:, 1].min()
    if not 0.5 < height < 2.6:
        raise BodyMeshError(str(path), f"height {height:.3g} is not a human height in metres, Y up")
    return BodyMesh(v, t, str(path))


def default_body_path() -> Path:
    """Where the packaged default body mesh lies (GarmentCode's mean_all, metres, Y up)."""
    return Path(str(resources.files("d2gc.sim") / "bodies" / DEFAULT_BODY_FILE))


def default_body_mesh() -> BodyMesh:
    """GarmentCode's mean_all body mesh, read from the package."""
    return read_body_mesh(default_body_path())


def slice_loops(body: BodyMesh, y: float) -> list[np.ndarray]:
    """The closed curves (as (x, z) point sets) where the plane at height y cuts the mesh.

    Each triangle that straddles the plane contributes a segment between its two cut
    edges; segments sharing a cut edge belong to the same curve (connected components).
    """
    v, t = body.vertices, body.triangles
    ty = v[t, 1]
    t = t[(ty.min(axis=1) < y) & (ty.max(axis=1) > y)]
    side = v[:, 1] > y
    tri_edges = np.stack([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]], axis=1)  # (m, 3, 2)
    cut = side[tri_edges[..., 0]] != side[tri_edges[..., 1]]
    crossing = cut.sum(axis=1) == 2
    if not crossing.any():
        return []
    keys = np.sort(tri_edges[crossing][cut[crossing]].reshape(-1, 2), axis=1)  # two cut edges per triangle
    uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1, 2)
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n = len(uniq)
    graph = coo_matrix((np.ones(len(inverse)), (inverse[:, 0], inverse[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    a, b = v[uniq[:, 0]], v[uniq[:, 1]]
    s = ((y - a[:, 1]) / (b[:, 1] - a[:, 1]))[:, None]
    pts = (a + s * (b - a))[:, [0, 2]]
    return [pts[labels == k] for k in np.unique(labels)]


def hull_perimeter(points: np.ndarray) -> float:
    if len(points) < 3:
        return 0.0
    from scipy.spatial import ConvexHull

    hull = ConvexHull(points)
    ring = points[hull.vertices]
    return float(np.linalg.norm(np.roll(ring, -1, axis=0) - ring, axis=1).sum())


def torso_circumference(body: BodyMesh, y: float) -> float:
    """Girth of the torso at height y (metres): the hull of the slice curve nearest x = 0
    (the arms, cut as separate curves, are left out, as a tape measure leaves them out)."""
    loops = [p for p in slice_loops(body, y) if len(p) >= 3]
    if not loops:
        return 0.0
    centre = min(loops, key=lambda p: abs(float(np.median(p[:, 0]))))
    return hull_perimeter(centre)


# Where on the body each girth is searched, as fractions of the body height (an adult's
# proportions: hips around 0.52, waist around 0.62, the thigh just below the crotch).
HIP_WINDOW = (0.45, 0.60)
WAIST_WINDOW = (0.56, 0.70)
THIGH_WINDOW = (0.38, 0.46)
UNDERBUST_BELOW_BUST_M = 0.10
_STEP_M = 0.0125


def _heights(body: BodyMesh, window) -> np.ndarray:
    floor, h = float(body.vertices[:, 1].min()), body.height
    return np.arange(floor + window[0] * h, floor + window[1] * h, _STEP_M)


def _armpit(body: BodyMesh, above: float) -> float:
    """The lowest height above ``above`` where the arms merge into the torso's slice."""
    base = len(slice_loops(body, above))
    for y in np.arange(above, body.vertices[:, 1].max(), _STEP_M / 2):
        if len(slice_loops(body, y)) < base:
            return float(y)
    return float(body.vertices[:, 1].max())


def _thigh(body: BodyMesh) -> float:
    best = 0.0
    for y in _heights(body, THIGH_WINDOW):
        legs = [p for p in slice_loops(body, y) if len(p) >= 3 and np.median(p[:, 0]) > 0.02]
        if legs:
            best = max(best, max(hull_perimeter(p) for p in legs))
    return best


def measure_body(body: BodyMesh) -> dict[str, float]:
    """Height and the main girths of a body mesh, in cm (GarmentCode's measurement names)."""
    hips_y = max(_heights(body, HIP_WINDOW), key=lambda y: torso_circumference(body, y))
    waist_y = min(_heights(body, WAIST_WINDOW), key=lambda y: torso_circumference(body, y))
    armpit = _armpit(body, waist_y)
    bust_ys = np.arange(waist_y, armpit - _STEP_M / 2, _STEP_M / 2)
    bust_y = max(bust_ys, key=lambda y: torso_circumference(body, y)) if len(bust_ys) else waist_y
    return {
        "height": body.height * 100,
        "bust": torso_circumference(body, bust_y) * 100,
        "underbust": torso_circumference(body, bust_y - UNDERBUST_BELOW_BUST_M) * 100,
        "waist": torso_circumference(body, waist_y) * 100,
        "hips": torso_circumference(body, hips_y) * 100,
        "leg_circ": _thigh(body) * 100,
    }
