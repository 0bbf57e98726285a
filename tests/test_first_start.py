"""`pinchgrasp.first_start`: the start a solve tries first, for other solvers to share."""

from __future__ import annotations

import numpy as np
import pytest

import pinchgrasp as pg


def test_a_solve_started_at_first_start_gives_the_same_answer(dlr: pg.Hand) -> None:
    for seed in range(6):
        problem = pg.generate_problem(dlr, ["thumb", "index"], "pinch", seed=seed)
        points, normals = problem["points"], problem["normals"]
        start = pg.first_start(dlr, points, normals, ["thumb", "index"])
        assert start["wrist"].shape == (4, 4)
        assert set(start["joints"]) == set(dlr.joint_names)
        plain = pg.solve(dlr, points, normals, fingers=["thumb", "index"], seed=seed)
        given = pg.solve(dlr, points, normals, fingers=["thumb", "index"], seed=seed, initial=start)
        assert plain.feasible == given.feasible
        # Equal up to the rounding of the wrist's trip through a (4, 4) array.
        np.testing.assert_allclose(plain.wrist, given.wrist, rtol=0, atol=1e-9)
        for name, value in plain.joints.items():
            assert given.joints[name] == pytest.approx(value, abs=1e-9), name


def test_first_start_is_the_mid_range_hand(dlr: pg.Hand) -> None:
    problem = pg.generate_problem(dlr, ["thumb", "index"], "precision", seed=2)
    points, normals = problem["points"], problem["normals"]
    start = pg.first_start(dlr, points, normals, ["thumb", "index"], grasp="precision")
    dofs = [start["joints"][name] for name in dlr.dof_names]
    np.testing.assert_allclose(dofs, dlr.mid_configuration(), rtol=0, atol=1e-12)


def test_first_start_rejects_bad_contacts(dlr: pg.Hand) -> None:
    problem = pg.generate_problem(dlr, ["thumb", "index"], "pinch", seed=0)
    points, normals = problem["points"], problem["normals"]
    with pytest.raises(pg.UnknownNameError):
        pg.first_start(dlr, points, normals, ["thumb", "nope"])
    with pytest.raises(pg.ShapeError):
        pg.first_start(dlr, points[:1], normals, ["thumb", "index"])
    bad = points.copy()
    bad[0, 0] = np.nan
    with pytest.raises(pg.NonFiniteError):
        pg.first_start(dlr, bad, normals, ["thumb", "index"])
