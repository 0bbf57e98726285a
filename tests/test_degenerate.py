"""Degenerate but valid input: joints exactly at their limits, parallel normals."""

from __future__ import annotations

import numpy as np

import pinchgrasp as pg

from conftest import check_solution


def _index_tip_at(dlr: pg.Hand, joints: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """Tip-sphere centre and a valid precision normal of the index for these joints (hand frame)."""
    spec = next(s for s in dlr.finger_specs if s.name == "index")
    pose = dlr.link_poses(joints)[spec.link]
    start, end = (np.asarray(p, dtype=float) for p in spec.segment)
    axis = pose[:3, :3] @ ((end - start) / np.linalg.norm(end - start))
    pad = pose[:3, :3] @ np.asarray(spec.pad, dtype=float)
    normal = -(axis + pad) / np.linalg.norm(axis + pad)
    tip = pose[:3, :3] @ end + pose[:3, 3]
    return tip - normal * spec.radius, normal


def test_contact_reachable_only_with_joints_at_their_limits(dlr: pg.Hand) -> None:
    limits = dlr.joint_limits
    at_limit = {
        "index_abduction": limits["index_abduction"][1],
        "index_proximal_flexion": limits["index_proximal_flexion"][1],
        "index_medial_flexion": limits["index_medial_flexion"][1],
    }
    point, normal = _index_tip_at(dlr, at_limit)
    sol = pg.solve(
        dlr, [point], [normal], fingers=["index"], grasp="precision", fixed_wrist=np.eye(4)
    )
    assert sol.feasible, sol.reason
    for name, value in at_limit.items():
        lower, upper = limits[name]
        assert lower <= sol.joints[name] <= upper
        assert abs(sol.joints[name] - value) < 0.05, (name, sol.joints[name], value)


def test_parallel_and_antiparallel_normals_give_an_answer(dlr: pg.Hand) -> None:
    p = pg.generate_problem(dlr, ["thumb", "index"], "pinch", seed=4)
    same = np.repeat(p["normals"][:1], 2, axis=0)
    # Measured: both verify (the contact model allows a pinch on a sheet or two parallel
    # faces); each answer re-checked against its own normals.
    for normals in (same, np.stack([p["normals"][0], -p["normals"][0]])):
        sol = pg.solve(dlr, p["points"], normals, fingers=p["fingers"])
        assert sol.termination == "verified", sol.reason
        check_solution(dlr, sol, p["points"], normals, p["fingers"], ["pinch", "pinch"])
