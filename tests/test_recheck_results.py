"""Plan results and dataset rows re-checked with the independent kinematics and depths.

Each grasp a plan returns and each row a dataset stores is re-verified from its configuration
alone (``conftest.check_configuration``: yourdfpy's forward kinematics, the contact model, the
limits and mimic couplings) and, when called collision-free, against the object's mesh with
trimesh on the hand's sampled surfaces (``recheck.recheck_depths``), not against the figures
the build stored nor by solving again. Avoidance is asked for explicitly, whatever the
defaults.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

import pinchgrasp as pg
from pinchgrasp.dataset import build_dataset, read_dataset
from pinchgrasp.planning import plan

from conftest import check_configuration, require_shared, shared_dir
from recheck import assert_clear

FINGERS = ["thumb", "index"]
GRASP = ["pinch", "pinch"]


@pytest.fixture(scope="module")
def sponge() -> Path:
    ycb = require_shared(shared_dir() / "assets" / "objects" / "ycb", "YCB meshes")
    return ycb / "026_sponge" / "textured.obj"


def test_plan_grasps_recheck_independently(dlr: pg.Hand, sponge: Path) -> None:
    mesh = pg.Mesh.load(sponge)
    # A placed object, so that a frame mix-up between O and W shows.
    x_wo = trimesh.transformations.euler_matrix(0.3, -0.7, 1.1)
    x_wo[:3, 3] = [0.2, -0.1, 0.05]
    result = plan(
        mesh, dlr, FINGERS, "pinch", top=5, seed=2, candidates=24, object_pose=x_wo,
        avoid_collisions=True, threads=2,
    )  # fmt: skip
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    # Measured: 5 grasps returned, all collision-free.
    assert len(result.grasps) == 5
    assert all(g.collision_free for g in result.grasps)
    for g in result.grasps:
        sol = g.solution
        np.testing.assert_allclose(
            g.points, g.points_object @ x_wo[:3, :3].T + x_wo[:3, 3], atol=1e-12
        )
        check_configuration(dlr, sol.wrist, sol.joints, g.points, g.normals, g.fingers, g.grasp)
        assert_clear(tm, x_wo, dlr, sol.wrist, sol.joints, g.points, FINGERS, GRASP, g.rank)


def test_dataset_rows_recheck_independently(dlr: pg.Hand, sponge: Path, tmp_path: Path) -> None:
    out = tmp_path / "grasps.parquet"
    report = build_dataset(
        sponge, dlr, FINGERS, "pinch", per_object=16, chunk_size=8, out=out, seed=3,
        check_collisions=True, avoid_collisions=True, threads=2, progress=False,
    )  # fmt: skip
    assert report.complete
    rows = read_dataset(out).to_pylist()
    # Measured: 15 of the 16 contact sets give a collision-free row (the pipeline's 16
    # restarts per set; 16 of 16 with the solver's default 40).
    assert len(rows) == 15, len(rows)
    mesh = pg.Mesh.load(sponge)
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    x_wo = np.eye(4)  # the dataset's world frame is the object's
    for k, row in enumerate(rows):
        wrist = np.asarray(row["wrist"], dtype=float).reshape(4, 4)
        points = np.asarray(row["points"], dtype=float)
        normals = np.asarray(row["normals"], dtype=float)
        joints = {name: float(v) for name, v in row["joints"].items()}
        figures = check_configuration(
            dlr, wrist, joints, points, normals, row["fingers"], row["grasp"]
        )
        # The stored verification figures agree with the ones recomputed here.
        np.testing.assert_allclose([e for e, _ in figures], row["position_error"], atol=1e-7)
        np.testing.assert_allclose([s for _, s in figures], row["slides"], atol=1e-6)
        assert row["collision_free"] is True
        assert_clear(tm, x_wo, dlr, wrist, joints, points, FINGERS, GRASP, k)
