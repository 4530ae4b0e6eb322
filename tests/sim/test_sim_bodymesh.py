"""Body meshes: reading OBJ/PLY, refusing unusable files, measuring girths by slicing."""

from __future__ import annotations

import gzip
import lzma
from pathlib import Path

import numpy as np
import pytest
import yaml

import d2gc
from d2gc.sim.bodymesh import (BodyMeshError, default_body_mesh, default_body_path, read_body_mesh,
                               torso_circumference)

from simcase import SHARED


def _box_obj(tmp_path, height=1.7):
    v = np.array([[x, y, z] for x in (-0.2, 0.2) for y in (0.0, height) for z in (-0.1, 0.1)])
    faces = [(1, 2, 4, 3), (5, 7, 8, 6), (1, 5, 6, 2), (3, 4, 8, 7), (1, 3, 7, 5), (2, 6, 8, 4)]
    text = "".join(f"v {a} {b} {c}\n" for a, b, c in v) + "".join(f"f {' '.join(map(str, f))}\n" for f in faces)
    path = tmp_path / "box.obj"
    path.write_text(text)
    return path, v


def test_obj_quads_are_split_and_box_girth_is_its_perimeter(tmp_path):
    path, _ = _box_obj(tmp_path)
    body = read_body_mesh(path)
    assert body.triangles.shape == (12, 3)
    assert torso_circumference(body, 0.8) == pytest.approx(2 * (0.4 + 0.2), abs=1e-9)


def test_ascii_ply_reads_like_obj(tmp_path):
    _, v = _box_obj(tmp_path)
    obj = read_body_mesh(tmp_path / "box.obj")
    lines = ["ply", "format ascii 1.0", f"element vertex {len(v)}", "property float x", "property float y",
             "property float z", f"element face {len(obj.triangles)}", "property list uchar int vertex_indices",
             "end_header"]
    lines += [f"{a} {b} {c}" for a, b, c in v] + [f"3 {a} {b} {c}" for a, b, c in obj.triangles]
    (tmp_path / "box.ply").write_text("\n".join(lines) + "\n")
    ply = read_body_mesh(tmp_path / "box.ply")
    assert np.array_equal(ply.triangles, obj.triangles) and np.allclose(ply.vertices, obj.vertices)


@pytest.mark.parametrize("name,content,reason", [
    ("body.stl", "solid", "unknown mesh format"),
    ("body.obj", "v 0 0 0\n", "no usable triangle mesh"),
])
def test_unusable_files_raise_with_a_reason(tmp_path, name, content, reason):
    (tmp_path / name).write_text(content)
    with pytest.raises(BodyMeshError) as err:
        read_body_mesh(tmp_path / name)
    assert reason in err.value.reason


@pytest.mark.parametrize("suffix,compress", [(".obj.xz", lzma.compress), (".obj.gz", gzip.compress)])
def test_compressed_obj_reads_like_the_plain_file(tmp_path, suffix, compress):
    path, _ = _box_obj(tmp_path)
    packed = tmp_path / f"box{suffix}"
    packed.write_bytes(compress(path.read_bytes()))
    plain, body = read_body_mesh(path), read_body_mesh(packed)
    assert np.array_equal(body.triangles, plain.triangles) and np.array_equal(body.vertices, plain.vertices)


@pytest.mark.parametrize("name", ["body.obj.xz", "body.obj.gz"])
def test_a_corrupt_compressed_mesh_raises_with_a_reason(tmp_path, name):
    (tmp_path / name).write_bytes(b"not compressed at all")
    with pytest.raises(BodyMeshError, match="cannot be read"):
        read_body_mesh(tmp_path / name)


def test_an_unknown_format_inside_a_compressed_file_is_named(tmp_path):
    (tmp_path / "body.stl.xz").write_bytes(lzma.compress(b"solid"))
    with pytest.raises(BodyMeshError, match="unknown mesh format 'body.stl.xz'"):
        read_body_mesh(tmp_path / "body.stl.xz")


def test_the_default_body_mesh_is_package_data():
    package = Path(d2gc.__file__).resolve().parent
    path = default_body_path()
    assert path.resolve().is_relative_to(package) and (path.parent / "LICENSE").is_file()
    body = default_body_mesh()
    assert body.vertices.shape == (23752, 3) and body.triangles.shape == (47500, 3)
    assert 1.6 < body.height < 1.8  # GarmentCode's mean_all, in metres


def test_the_default_body_mesh_is_garmentcodes_mean_all():
    reference = SHARED / "garmentcode" / "bodies" / "mean_all.obj"
    if not reference.is_file():
        pytest.skip(f"GarmentCode's mean_all.obj is not at {reference}")
    assert lzma.decompress(default_body_path().read_bytes()) == reference.read_bytes()


def test_body_in_centimetres_is_refused(tmp_path):
    path, _ = _box_obj(tmp_path, height=170.0)
    with pytest.raises(BodyMeshError, match="not a human height"):
        read_body_mesh(path)


def test_mean_all_girths_agree_with_its_measurements(body_obj_path):
    body = read_body_mesh(body_obj_path)
    meas = yaml.safe_load((SHARED / "garmentcode" / "bodies" / "mean_all.yaml").read_text())["body"]
    assert body.height * 100 == pytest.approx(meas["height"], abs=2.0)
    floor = body.vertices[:, 1].min()

    def girth(lo, hi):
        return np.array([torso_circumference(body, floor + y) for y in np.linspace(lo, hi, 25)]) * 100

    # hips: the fullest girth below the waist; waist: the narrowest; bust: the fullest above it
    assert girth(0.80, 1.00).max() == pytest.approx(meas["hips"], abs=1.0)
    assert girth(1.00, 1.20).min() == pytest.approx(meas["waist"], abs=1.0)
    assert girth(1.15, 1.28).max() == pytest.approx(meas["bust"], abs=2.5)
