"""Small object meshes written by the dataset tests (no shared assets needed), and checks."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pinchgrasp as pg

FINGERS = ["thumb", "index"]


def box(size: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """An axis-aligned box centred on the origin, outward-facing triangles (m)."""
    half = np.asarray(size) / 2.0
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    faces = np.array(
        [
            [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5],  # x-, x+
            [0, 4, 5], [0, 5, 1], [2, 3, 7], [2, 7, 6],  # y-, y+
            [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],  # z-, z+
        ]
    )  # fmt: skip
    return corners * half, faces


def cylinder(radius: float, height: float, segments: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """A closed cylinder along z centred on the origin, outward-facing triangles (m)."""
    angles = 2 * np.pi * np.arange(segments) / segments
    ring = np.stack([radius * np.cos(angles), radius * np.sin(angles)], axis=1)
    bottom = np.hstack([ring, np.full((segments, 1), -height / 2)])
    top = np.hstack([ring, np.full((segments, 1), height / 2)])
    vertices = np.vstack([bottom, top, [[0, 0, -height / 2], [0, 0, height / 2]]])
    faces = []
    for i in range(segments):
        j = (i + 1) % segments
        faces += [[i, j, segments + j], [i, segments + j, segments + i]]
        faces += [[2 * segments, j, i], [2 * segments + 1, segments + i, segments + j]]
    return vertices, np.array(faces)


def write_obj(path: Path, mesh: tuple[np.ndarray, np.ndarray]) -> Path:
    """Write a mesh as a Wavefront OBJ (1-based indices)."""
    vertices, faces = mesh
    path.parent.mkdir(parents=True, exist_ok=True)
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def make_objects(folder: Path) -> Path:
    """Three graspable objects: two in the YCB layout (``<id>/textured.obj``), one plain file."""
    write_obj(folder / "001_box" / "textured.obj", box((0.04, 0.03, 0.06)))
    write_obj(folder / "002_can" / "textured.obj", cylinder(0.02, 0.06))
    write_obj(folder / "cube.obj", box((0.02, 0.02, 0.02)))
    return folder


def rows(out: Path) -> list[dict]:
    """Every row of a dataset folder, in row order, as plain dicts."""
    from pinchgrasp.dataset import read_dataset

    return list(read_dataset(out).to_pylist())


def check_row_reproduces(hand: pg.Hand, row: dict, options: pg.SolveOptions | None = None) -> None:
    """A row's seed, contacts and grasp solve again to the row's verified configuration."""
    sol = pg.solve(
        hand,
        np.array(row["points"]),
        np.array(row["normals"]),
        fingers=row["fingers"],
        grasp=row["grasp"],
        seed=row["seed"],
        options=options,
    )
    assert sol.feasible, sol.reason
    np.testing.assert_array_equal(sol.wrist.reshape(16), row["wrist"])
    assert sol.joints == row["joints"]
    assert [c.position_error for c in sol.contacts] == row["position_error"]
    assert sol.max_position_error == row["max_position_error"] <= 1e-3
