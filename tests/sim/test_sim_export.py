"""Drape outputs: OBJ and GLB with one group per panel and pattern UVs; strain maps."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest

from d2gc.pattern.ir import Edge, EdgeRef, Panel, Pattern, Stitch
from d2gc.sim.export import glb_bytes, obj_text
from d2gc.sim.maps import strain_per_triangle
from d2gc.sim.mesh import mesh_pattern


def _two_panels():
    def rect(name, z):
        return Panel(name, ((0.0, 0.0), (10.0, 0.0), (10.0, 8.0), (0.0, 8.0)),
                     (Edge(0, 1), Edge(1, 2), Edge(2, 3), Edge(3, 0)), (0.0, 100.0, z))
    return mesh_pattern(Pattern("two", (rect("front", 10.0), rect("back", -10.0)),
                                (Stitch(EdgeRef("front", 1), EdgeRef("back", 3)),)), 2.0)


def test_obj_has_one_group_per_panel_and_uvs_in_metres():
    g = _two_panels()
    text = obj_text(g, g.positions() * 0.01)
    assert [line for line in text.splitlines() if line.startswith("g ")] == ["g front", "g back"]
    vts = np.array([[float(x) for x in line.split()[1:]] for line in text.splitlines() if line.startswith("vt ")])
    assert np.allclose(vts, g.uvs() * 0.01, atol=1e-6)
    faces = [line for line in text.splitlines() if line.startswith("f ")]
    assert len(faces) == len(g.triangles())
    assert obj_text(g, g.positions() * 0.01) == text  # deterministic


def test_glb_is_valid_gltf_with_a_named_mesh_per_panel():
    g = _two_panels()
    data = glb_bytes(g, g.positions() * 0.01)
    magic, version, total = struct.unpack("<4sII", data[:12])
    assert (magic, version, total) == (b"glTF", 2, len(data))
    js_len, js_type = struct.unpack("<I4s", data[12:20])
    doc = json.loads(data[20:20 + js_len])
    assert js_type == b"JSON" and [m["name"] for m in doc["meshes"]] == ["front", "back"]
    bin_len, bin_type = struct.unpack("<I4s", data[20 + js_len:28 + js_len])
    assert bin_type == b"BIN\0" and bin_len == doc["buffers"][0]["byteLength"]
    pos = doc["accessors"][doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]]
    assert pos["count"] == len(g.panels[0].uv)


def test_strain_is_zero_at_rest_and_measures_stretch_along_each_direction():
    g = _two_panels()
    uv_m = g.uvs() * 0.01
    tris = g.triangles()
    rest = np.c_[uv_m, np.zeros(len(uv_m))]
    principal, weft, warp, area = strain_per_triangle(uv_m, rest, tris)
    assert np.allclose(principal, 0, atol=1e-9) and np.allclose(weft, 0, atol=1e-9)
    stretched = rest * [1.1, 1.0, 1.0]  # 10 % along the pattern's x (weft)
    principal, weft, warp, _ = strain_per_triangle(uv_m, stretched, tris)
    assert np.allclose(weft, 0.1) and np.allclose(warp, 0.0, atol=1e-9) and np.allclose(principal, 0.1)
    assert area.sum() == pytest.approx(2 * 10 * 8 * 1e-4)
