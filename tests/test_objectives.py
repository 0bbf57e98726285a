"""Secondary objectives and wrist constraints from Python."""

from __future__ import annotations

import numpy as np
import pytest

import pinchgrasp as pg
from pinchgrasp.planning.contacts import candidate_contact_sets

from conftest import require_shared, shared_dir


def _weakest(sol: pg.Solution) -> float:
    return float(min(sol.criteria["max_normal_force"]))


def test_joint_margin_objective_keeps_constraints_and_raises_margin(dlr: pg.Hand) -> None:
    opts = pg.SolveOptions(objective="joint_margin")
    assert opts.objective == {"joint_margin": 1.0, "force": 0.0}
    for seed in range(5):
        p = pg.generate_problem(dlr, ["thumb", "index"], "pinch", seed=seed)
        plain = pg.solve(dlr, p["points"], p["normals"], fingers=p["fingers"], seed=seed)
        best = pg.solve(
            dlr, p["points"], p["normals"], fingers=p["fingers"], seed=seed, options=opts
        )
        assert best.feasible and plain.feasible
        assert best.max_position_error <= 1e-3
        assert best.criteria["min_joint_margin"] >= plain.criteria["min_joint_margin"] - 1e-9


def test_force_objective_and_weights(dlr: pg.Hand) -> None:
    opts = pg.SolveOptions(objective={"force": 1.0, "joint_margin": 0.1})
    p = pg.generate_problem(dlr, ["thumb", "index", "middle"], "precision", seed=3)
    plain = pg.solve(dlr, p["points"], p["normals"], fingers=p["fingers"], grasp="precision")
    sol = pg.solve(
        dlr, p["points"], p["normals"], fingers=p["fingers"], grasp="precision", options=opts
    )
    assert sol.feasible
    assert len(sol.criteria["max_normal_force"]) == 3
    assert _weakest(sol) > 0 and np.isfinite(_weakest(sol))
    assert _weakest(sol) >= 0.9 * _weakest(plain)
    with pytest.raises(pg.UnknownNameError, match="objective"):
        pg.SolveOptions(objective="comfort")
    with pytest.raises(pg.OptionError):
        pg.SolveOptions(objective={"force": -1.0})


def test_wrist_box_approach_hold_rest(dlr: pg.Hand) -> None:
    p = pg.generate_problem(dlr, ["thumb", "index"], "pinch", seed=11)
    t = p["wrist"][:3, 3]
    palm_normal_w = p["wrist"][:3, 0]  # DLR palm frame: +x is the palmar normal
    sol = pg.solve(
        dlr,
        p["points"],
        p["normals"],
        fingers=p["fingers"],
        wrist_box=(t - 0.01, t + 0.01),
        approach=((1.0, 0.0, 0.0), palm_normal_w, np.radians(20.0)),
        hold={"thumb_abduction": p["joints"]["thumb_abduction"]},
        rest={"ring_proximal_flexion": 1.0},
    )
    assert sol.feasible, sol.reason
    assert np.all(sol.wrist[:3, 3] >= t - 0.01 - 1e-5) and np.all(
        sol.wrist[:3, 3] <= t + 0.01 + 1e-5
    )
    angle = np.arccos(np.clip(sol.wrist[:3, 0] @ palm_normal_w, -1.0, 1.0))
    assert angle <= np.radians(20.0) + 1e-4
    assert sol.joints["thumb_abduction"] == p["joints"]["thumb_abduction"]
    assert sol.joints["ring_proximal_flexion"] == 1.0
    assert sol.wrist_box_violation == 0.0 or sol.wrist_box_violation <= 1e-5
    with pytest.raises(pg.OptionError, match="hold"):
        pg.solve(
            dlr, p["points"], p["normals"], fingers=p["fingers"], hold={"thumb_abduction": 3.0}
        )
    with pytest.raises(pg.OptionError):
        pg.solve(
            dlr, p["points"], p["normals"], fingers=p["fingers"], wrist_box=((0, 0, 1), (0, 0, 0))
        )


def test_objective_starts_is_an_option_with_a_checked_range(dlr: pg.Hand) -> None:
    assert pg.SolveOptions().objective_starts == 1
    assert pg.SolveOptions(objective_starts=3).objective_starts == 3
    with pytest.raises(pg.OptionError, match="objective_starts"):
        pg.SolveOptions(objective_starts=0)


def test_joint_margin_answers_agree_from_different_starts(dlr: pg.Hand) -> None:
    p = pg.generate_problem(dlr, ["thumb", "index"], "pinch", seed=4)
    opts = pg.SolveOptions(objective="joint_margin", objective_starts=6)
    answers = []
    for k, wiggle in enumerate((-0.05, 0.0, 0.05)):
        joints = {
            name: float(np.clip(v + wiggle, *dlr.joint_limits[name]))
            for name, v in p["joints"].items()
            if name in dlr.dof_names
        }
        sol = pg.solve(
            dlr,
            p["points"],
            p["normals"],
            fingers=p["fingers"],
            seed=k,
            options=opts,
            initial={"wrist": p["wrist"], "joints": joints},
        )
        assert sol.feasible, sol.reason
        answers.append(sol.dofs)
    assert np.max(np.abs(np.array(answers) - answers[0])) <= 1e-3


def test_objective_solves_always_return_an_answer(dlr: pg.Hand) -> None:
    """Was: with both objectives, a refined first answer whose smallest margin came out
    below its start's by rounding was dropped, and the solve raised "no start was run"
    (benchmarks/objectives.py, two-finger precision)."""
    opts = pg.SolveOptions(objective={"joint_margin": 1.0, "force": 1.0})
    for seed in range(100):
        p = pg.generate_problem(dlr, ["thumb", "index"], "precision", seed=seed)
        sol = pg.solve(
            dlr,
            p["points"],
            p["normals"],
            fingers=p["fingers"],
            grasp="precision",
            seed=seed,
            options=opts,
        )
        assert sol.feasible, (seed, sol.reason)


@pytest.mark.parametrize("objective", ["force", "joint_margin"])
def test_an_objective_with_avoidance_collides_no_more_than_the_plain_solve(
    dlr: pg.Hand, objective: str
) -> None:
    """A thumb-index pinch of the banana scan with the object as obstacle, avoided: every
    set whose plain answer verifies collision-free has an objective answer that does too."""
    ycb = require_shared(shared_dir() / "assets" / "objects" / "ycb", "YCB meshes")
    mesh = pg.Mesh.load(ycb / "011_banana" / "textured.obj")
    sets = candidate_contact_sets(mesh, 2, 8, seed=0)

    def answers(objective: str) -> list[pg.Solution]:
        return pg.solve_batch(
            dlr,
            sets.points,
            sets.normals,
            fingers=["thumb", "index"],
            obstacles=[(mesh, np.eye(4))],
            avoid_collisions=True,
            options=pg.SolveOptions(objective=objective),
        )

    plain = answers("none")
    free = [i for i, s in enumerate(plain) if s.feasible and s.collision_free]
    assert free, "no plain answer is collision-free: the test checks nothing"
    refined = answers(objective)
    colliding = [i for i in free if not (refined[i].feasible and refined[i].collision_free)]
    assert not colliding, f"sets {colliding} of the free {free} collide with {objective}"
