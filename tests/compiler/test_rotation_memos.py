"""The rotation memos of lowering, validation and the specification writer give the bits the
computation gives, whatever was asked before: keyed by the bits, so -0.0 and 0.0 stay apart."""

from __future__ import annotations

import pytest

from d2gc.runtime import geometry
from d2gc.pattern import gcjson, lower, validate

_TRIPLES = [(0.0, 0.0, 0.0), (-0.0, 0.0, 0.0), (0.0, -0.0, -0.0), (0.0, 180.0, 0.0), (0.0, -180.0, 0.0),
            (12.5, -33.0, 170.0), (12.5, -33.0, 170.00000000000003)]


@pytest.fixture(autouse=True)
def _empty_memos(monkeypatch):
    monkeypatch.setattr(gcjson, "_READER_ROTATIONS", {})
    monkeypatch.setattr(validate, "_ROTATIONS", {})
    monkeypatch.setattr(lower, "_EULER", {})


@pytest.mark.parametrize("order", [1, -1])
def test_each_triple_gets_its_own_matrices_in_any_order(order):
    for triple in _TRIPLES[::order]:
        assert repr(gcjson.reader_rotation(triple)) == repr(gcjson._reader_rotation(*triple))
        assert repr(validate._rotation_matrix(triple)) == repr(geometry.euler_xyz_to_matrix(*triple))
    assert len(gcjson._READER_ROTATIONS) == len(validate._ROTATIONS) == len(_TRIPLES)


@pytest.mark.parametrize("order", [1, -1])
def test_each_matrix_gets_its_own_euler_angles_in_any_order(order):
    matrices = [geometry.euler_xyz_to_matrix(*t) for t in _TRIPLES]
    matrices.append(tuple(tuple(-0.0 if v == 0 else v for v in row) for row in matrices[0]))
    for matrix in matrices[::order]:
        assert repr(lower._euler_angles(matrix)) == repr(geometry.matrix_to_euler_xyz(matrix))
