"""Mesh files read by the Rust core (STL, OBJ, PLY) without trimesh; others need it."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import pinchgrasp as pg

PLY = """ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 2
property list uchar int vertex_indices
end_header
0 0 0
1000 0 0
0 1000 0
0 0 1000
3 0 2 1
4 0 1 3 2
"""

OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


@pytest.fixture
def no_trimesh(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make `import trimesh` fail, as on a plain install."""
    monkeypatch.setitem(sys.modules, "trimesh", None)


def test_ply_loads_in_the_core_with_scale_and_polygons(tmp_path: Path, no_trimesh: None) -> None:
    path = tmp_path / "tetra_mm.ply"
    path.write_text(PLY)
    m = pg.Mesh.load(path, scale=0.001)
    assert m.name == "tetra_mm"
    np.testing.assert_allclose(m.vertices.max(axis=0), [1.0, 1.0, 1.0])
    # The quad is a fan of two triangles: 1 + 2 faces.
    assert m.faces.tolist() == [[0, 2, 1], [0, 1, 3], [0, 3, 2]]


def test_obj_loads_without_trimesh(tmp_path: Path, no_trimesh: None) -> None:
    path = tmp_path / "tetra.obj"
    path.write_text(OBJ)
    m = pg.Mesh.load(path)
    assert m.faces.shape == (4, 3) and m.vertices.shape == (4, 3)
    assert m.core.n_triangles == 4


def test_other_formats_without_trimesh_name_the_extra(tmp_path: Path, no_trimesh: None) -> None:
    path = tmp_path / "tetra.off"
    path.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    with pytest.raises(pg.MissingDependencyError, match=r"pinchgrasp\[mesh\]"):
        pg.Mesh.load(path)


def test_malformed_ply_is_a_mesh_error(tmp_path: Path) -> None:
    path = tmp_path / "bad.ply"
    path.write_text("ply\nformat ascii 1.0\nelement vertex 2\nend_header\n0 0\n")
    with pytest.raises(pg.MeshError):
        pg.Mesh.load(path)
