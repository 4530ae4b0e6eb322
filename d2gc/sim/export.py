"""Writing a draped garment: OBJ and GLB (one group per panel, UVs = pattern coordinates).

UVs are the panel-local pattern coordinates in metres (u = x, v = y of the panel's own
frame), so a texture in pattern space maps 1:1. Output is deterministic: fixed number
formatting, panels in pattern order.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path
from typing import Sequence

import numpy as np

from d2gc.files.writing import write_file
from d2gc.sim.mesh import GarmentMesh

CM = 0.01


def obj_name(name: str) -> str:
    """A panel name as one OBJ group name: OBJ ends a statement at a line break and splits names
    at white space, so a name with either would break the file or become several groups."""
    cleaned = "".join("_" if ch.isspace() or not ch.isprintable() else ch for ch in name)
    return cleaned or "panel"


def obj_text(garment: GarmentMesh, positions: np.ndarray) -> str:
    lines = ["# d2gc drape: metres, Y up; vt = pattern coordinates (m)"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in positions]
    lines += [f"vt {u:.6f} {v:.6f}" for u, v in garment.uvs() * CM]
    for panel, offset in zip(garment.panels, garment.offsets):
        lines.append(f"g {obj_name(panel.name)}")
        lines += [f"f {a}/{a} {b}/{b} {c}/{c}" for a, b, c in panel.triangles + offset + 1]
    return "\n".join(lines) + "\n"


def _pad(data: bytes, fill: bytes) -> bytes:
    return data + fill * ((4 - len(data) % 4) % 4)


def glb_bytes(garment: GarmentMesh, positions: np.ndarray) -> bytes:
    """A binary glTF 2.0 with one mesh per panel (one node each, named by the panel)."""
    blob = bytearray()
    views, accessors, meshes, nodes = [], [], [], []

    def add_view(arr: np.ndarray, target: int) -> int:
        data = arr.tobytes()
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob.extend(_pad(data, b"\0"))
        return len(views) - 1

    for panel, offset in zip(garment.panels, garment.offsets):
        n = len(panel.uv)
        pos = positions[offset:offset + n].astype(np.float32)
        uv = (panel.uv * CM).astype(np.float32)
        idx = panel.triangles.astype(np.uint32).flatten()
        base = len(accessors)
        accessors.append({"bufferView": add_view(pos, 34962), "componentType": 5126, "count": n, "type": "VEC3",
                          "min": pos.min(0).tolist(), "max": pos.max(0).tolist()})
        accessors.append({"bufferView": add_view(uv, 34962), "componentType": 5126, "count": n, "type": "VEC2"})
        accessors.append({"bufferView": add_view(idx, 34963), "componentType": 5125, "count": len(idx),
                          "type": "SCALAR"})
        meshes.append({"name": panel.name, "primitives": [
            {"attributes": {"POSITION": base, "TEXCOORD_0": base + 1}, "indices": base + 2, "material": 0}]})
        nodes.append({"name": panel.name, "mesh": len(meshes) - 1})
    doc = {
        "asset": {"version": "2.0", "generator": "d2gc drape"},
        "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}], "nodes": nodes, "meshes": meshes,
        "materials": [{"name": "fabric", "doubleSided": True,
                       "pbrMetallicRoughness": {"baseColorFactor": [0.36, 0.52, 0.78, 1.0], "metallicFactor": 0.0}}],
        "accessors": accessors, "bufferViews": views, "buffers": [{"byteLength": len(blob)}],
    }
    js = _pad(json.dumps(doc, separators=(",", ":"), sort_keys=True).encode(), b" ")
    bin_chunk = bytes(blob)
    total = 12 + 8 + len(js) + 8 + len(bin_chunk)
    return (struct.pack("<4sII", b"glTF", 2, total) + struct.pack("<I4s", len(js), b"JSON") + js
            + struct.pack("<I4s", len(bin_chunk), b"BIN\0") + bin_chunk)


def report_bytes(report: dict) -> bytes:
    return (json.dumps(report, indent=2, sort_keys=True) + "\n").encode("utf-8")


def write_outputs(out_dir: Path, garment: GarmentMesh, positions: np.ndarray, report: dict,
                  inputs: Sequence[str | Path] = ()) -> dict[str, Path]:
    """drape.obj, drape.glb and report.json in ``out_dir``, through the safe-output layer
    (atomic, inside ``out_dir``, never over one of ``inputs``, a link or a device); FileRefused
    otherwise."""
    paths = {"obj": out_dir / "drape.obj", "glb": out_dir / "drape.glb", "report": out_dir / "report.json"}
    write_file(paths["obj"], obj_text(garment, positions).encode("utf-8"), folder=out_dir, inputs=inputs)
    write_file(paths["glb"], glb_bytes(garment, positions), folder=out_dir, inputs=inputs)
    write_file(paths["report"], report_bytes(report), folder=out_dir, inputs=inputs)
    return paths
