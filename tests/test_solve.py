"""Solving generated problems, each feasible answer re-verified here with numpy."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import pinchgrasp as pg

from conftest import THIRD_PARTY_KEYS, check_solution, load_third_party, solve_generated

SEEDS = range(6)
DLR_SETS = [
    ["thumb", "index"],
    ["thumb", "index", "middle"],
    ["thumb", "index", "middle", "ring"],
]


def check_generated(hand: pg.Hand, problem: dict, sol: pg.Solution) -> None:
    check_solution(
        hand, sol, problem["points"], problem["normals"], problem["fingers"], problem["grasp"]
    )


@pytest.mark.parametrize("grasp", ["pinch", "precision"])
@pytest.mark.parametrize("fingers", DLR_SETS, ids=len)
@pytest.mark.parametrize("seed", SEEDS)
def test_dlr_reachable(dlr: pg.Hand, fingers: list[str], grasp: str, seed: int) -> None:
    problem = pg.generate_problem(dlr, fingers, grasp, seed=seed)
    assert problem["points"].shape == (len(fingers), 3)
    assert problem["grasp"] == [grasp] * len(fingers)
    sol = solve_generated(dlr, problem, seed)
    check_generated(dlr, problem, sol)
    assert sol.reason == "verified"
    assert sol.termination == "verified"
    assert [c.grasp for c in sol.contacts] == [grasp] * len(fingers)
    if grasp == "precision":
        assert sol.slides == {} and all(c.slide is None for c in sol.contacts)
    else:
        assert set(sol.slides) == set(fingers)


@pytest.mark.parametrize("seed", SEEDS)
def test_dlr_mixed_grasp_types(dlr: pg.Hand, seed: int) -> None:
    grasp = ["pinch", "precision", "precision", "pinch"]
    problem = pg.generate_problem(dlr, ["thumb", "index", "middle", "ring"], grasp, seed=seed)
    sol = pg.solve(dlr, problem["points"], problem["normals"], grasp=grasp, seed=seed)
    check_generated(dlr, problem, sol)
    assert set(sol.slides) == {"thumb", "ring"}


def test_fingers_default_to_all_when_n_matches(dlr: pg.Hand) -> None:
    problem = pg.generate_problem(dlr, dlr.finger_names, seed=3)
    sol = pg.solve(dlr, problem["points"].tolist(), problem["normals"].tolist())
    assert sol.fingers == dlr.finger_names
    check_generated(dlr, problem, sol)


@pytest.mark.parametrize("seed", SEEDS)
def test_fixed_wrist(dlr: pg.Hand, seed: int) -> None:
    problem = pg.generate_problem(dlr, ["thumb", "index", "middle"], "pinch", seed=seed)
    sol = solve_generated(dlr, problem, seed, fixed_wrist=problem["wrist"])
    check_generated(dlr, problem, sol)
    np.testing.assert_allclose(sol.wrist, problem["wrist"], atol=1e-12)


@pytest.mark.parametrize("seed", SEEDS)
def test_initial_from_generated_answer_converges_fast(dlr: pg.Hand, seed: int) -> None:
    problem = pg.generate_problem(dlr, ["thumb", "index"], "precision", seed=seed)
    initial = {"wrist": problem["wrist"], "joints": problem["joints"]}
    sol = solve_generated(dlr, problem, seed, initial=initial)
    check_generated(dlr, problem, sol)
    assert sol.restarts == 0
    assert sol.iterations <= 5, sol.iterations


def test_initial_from_solution(dlr: pg.Hand) -> None:
    problem = pg.generate_problem(dlr, ["thumb", "index", "middle"], "pinch", seed=11)
    first = solve_generated(dlr, problem, 11)
    check_generated(dlr, problem, first)
    again = solve_generated(dlr, problem, 11, initial=first)
    check_generated(dlr, problem, again)
    assert again.restarts == 0 and again.iterations <= 5, again


@pytest.mark.parametrize("seed", SEEDS)
def test_unreachable_is_never_feasible(dlr: pg.Hand, seed: int) -> None:
    fingers = ["thumb", "index"]
    problem = pg.generate_problem(dlr, fingers, "pinch", seed=seed, reachable=False)
    assert "wrist" not in problem and "joints" not in problem
    # The solver itself, without the reach pre-check, fails honestly...
    sol = solve_generated(
        dlr, problem, seed, options=pg.SolveOptions(precheck_reach=False, max_restarts=5)
    )
    assert not sol.feasible
    assert sol.termination in ("restarts_exhausted", "time_budget")
    assert sol.reason != "verified"
    assert "contact" in sol.reason
    assert any(f"({name})" in sol.reason for name in fingers), sol.reason
    assert not all(c.ok for c in sol.contacts)
    assert sol.max_position_error > 1e-3
    # ...and with it, the proof of unreachability comes at once.
    fast = solve_generated(dlr, problem, seed)
    assert not fast.feasible
    assert fast.termination == "unreachable"
    assert fast.iterations == 0
    assert "contacts 0 and 1 are" in fast.reason, fast.reason


def _layouts(a: np.ndarray) -> dict[str, object]:
    """The same float64 values as C-ordered, Fortran-ordered, strided, unaligned,
    big-endian, read-only and list inputs."""
    doubled = np.repeat(a, 2, axis=0)
    unaligned = np.frombuffer(b"\0" + a.tobytes(), dtype=np.float64, offset=1).reshape(a.shape)
    readonly = a.copy()
    readonly.flags.writeable = False
    out: dict[str, object] = {
        "fortran": np.asfortranarray(a),
        "strided": doubled[::2],
        "unaligned": unaligned,
        "big_endian": a.astype(">f8"),
        "readonly": readonly,
        "list": a.tolist(),
    }
    assert not out["fortran"].flags.c_contiguous or a.shape[0] == 1  # type: ignore[attr-defined]
    assert not unaligned.flags.aligned
    return out


def test_array_layouts_give_the_same_answer(dlr: pg.Hand) -> None:
    # Points, normals and a fixed wrist in every memory layout are read as the same values
    # (the C-contiguous float64 fast path and the general path agree bit for bit).
    problem = pg.generate_problem(dlr, ["thumb", "index", "middle"], "pinch", seed=7)
    fingers = problem["fingers"]
    ref = pg.solve(dlr, problem["points"], problem["normals"], fingers=fingers, seed=7)
    fixed = pg.solve(
        dlr, problem["points"], problem["normals"], fingers=fingers, seed=7,
        fixed_wrist=problem["wrist"],
    )  # fmt: skip
    points, normals, wrists = (
        _layouts(problem["points"]),
        _layouts(problem["normals"]),
        _layouts(problem["wrist"]),
    )
    for name in points:
        sol = pg.solve(dlr, points[name], normals[name], fingers=fingers, seed=7)
        assert sol.to_dict() == ref.to_dict(), name
        sol = pg.solve(
            dlr, problem["points"], problem["normals"], fingers=fingers, seed=7,
            fixed_wrist=wrists[name],
        )  # fmt: skip
        assert sol.to_dict() == fixed.to_dict(), name


def test_determinism(dlr: pg.Hand) -> None:
    problem = pg.generate_problem(dlr, ["thumb", "index", "middle", "ring"], seed=5)
    a = solve_generated(dlr, problem, 42)
    b = solve_generated(dlr, problem, 42)
    np.testing.assert_array_equal(a.wrist, b.wrist)
    assert a.joints == b.joints
    np.testing.assert_array_equal(a.dofs, b.dofs)
    assert (a.iterations, a.restarts) == (b.iterations, b.restarts)
    again = pg.generate_problem(dlr, ["thumb", "index", "middle", "ring"], seed=5)
    np.testing.assert_array_equal(problem["points"], again["points"])


def test_solution_fields_and_to_dict(dlr: pg.Hand, tmp_path: Path) -> None:
    problem = pg.generate_problem(dlr, ["thumb", "index"], seed=0)
    sol = solve_generated(dlr, problem, 0)
    check_generated(dlr, problem, sol)
    assert sol.dofs.shape == (dlr.n_dofs,)
    assert list(sol.joints) == dlr.joint_names
    assert sol.errors.shape == (2,)
    assert sol.max_position_error == pytest.approx(float(sol.errors.max()))
    assert sol.limit_violations == []
    assert sol.penalty > 0
    text = repr(sol)
    assert "feasible=True" in text and "mm" in text and "iterations" in text
    d = sol.to_dict()
    path = tmp_path / "sol.json"
    path.write_text(json.dumps(d))
    back = json.loads(path.read_text())
    assert back["feasible"] is True
    np.testing.assert_array_equal(np.array(back["wrist"]), sol.wrist)
    assert back["joints"] == sol.joints
    assert back["fingers"] == ["thumb", "index"]
    assert back["contacts"][0]["finger"] == "thumb"
    # The wrist array is a fresh copy: changing it does not change the solution.
    w = sol.wrist
    w[0, 3] += 1.0
    assert sol.wrist[0, 3] != w[0, 3]


def test_options_are_used(dlr: pg.Hand) -> None:
    problem = pg.generate_problem(dlr, ["thumb", "index", "middle"], seed=2)
    # With a 10 um tolerance and 2 restarts this problem stops unverified (measured: 0.91 mm
    # after restart 2); with 10 restarts, restart 5 verifies it (measured: 3.4 um).
    short = pg.SolveOptions(position_tolerance=1e-5, max_restarts=2)
    assert short.position_tolerance == 1e-5 and short.max_restarts == 2
    sol = solve_generated(dlr, problem, 2, options=short)
    assert not sol.feasible and sol.restarts == 2, (sol.restarts, sol.max_position_error)
    assert sol.max_position_error > 1e-5
    strict = pg.SolveOptions(position_tolerance=1e-5, max_restarts=10)
    sol = solve_generated(dlr, problem, 2, options=strict)
    assert 0 < sol.restarts <= 10
    check_solution(
        dlr,
        sol,
        problem["points"],
        problem["normals"],
        problem["fingers"],
        problem["grasp"],
        strict,
    )
    assert sol.max_position_error <= 1e-5
    none = pg.SolveOptions(max_restarts=0, max_iterations=1, stage_iterations=1, max_stages=1)
    quick = solve_generated(
        dlr, pg.generate_problem(dlr, ["thumb"], seed=1, reachable=True), 0, options=none
    )
    assert quick.restarts == 0 and quick.iterations <= 1


def test_solve_options_defaults_and_repr() -> None:
    o = pg.SolveOptions()
    assert o == pg.SolveOptions()
    assert o != pg.SolveOptions(position_tolerance=2e-3)
    assert o.position_tolerance == 1e-3
    assert o.orientation_tolerance == 0.02
    assert o.time_budget is None
    assert pg.SolveOptions(time_budget=0.5).time_budget == 0.5
    assert "position_tolerance=0.001" in repr(o)


@pytest.mark.parametrize("grasp", ["pinch", "precision"])
@pytest.mark.parametrize("key", THIRD_PARTY_KEYS)
def test_third_party_reachable(shared_hands: Path, key: str, grasp: str) -> None:
    hand = load_third_party(shared_hands, key)
    fingers = hand.finger_names[:2]
    # Measured: 8 of 8 for every hand and grasp type; each answer re-checked.
    for seed in range(8):
        problem = pg.generate_problem(hand, fingers, grasp, seed=seed)
        sol = solve_generated(hand, problem, seed)
        check_generated(hand, problem, sol)


@pytest.mark.parametrize("key", THIRD_PARTY_KEYS)
def test_third_party_reachable_all_fingers(shared_hands: Path, key: str) -> None:
    # Every finger in a pinch (five on the Ability and Shadow hands). Measured: 20 of 20 for
    # every hand; each answer re-checked.
    hand = load_third_party(shared_hands, key)
    for seed in range(20):
        problem = pg.generate_problem(hand, hand.finger_names, "pinch", seed=seed)
        sol = solve_generated(hand, problem, seed)
        check_generated(hand, problem, sol)


def test_solution_json_round_trip_is_lossless(dlr: pg.Hand, tmp_path: Path) -> None:
    p = pg.generate_problem(dlr, ["thumb", "index", "middle"], "pinch", seed=2)
    sol = solve_generated(dlr, p, 0, options=pg.SolveOptions(objective="force"))
    path = tmp_path / "solution.json"
    path.write_text(json.dumps(sol.to_dict()))
    back = pg.Solution.from_dict(json.loads(path.read_text()))
    assert back.to_dict() == sol.to_dict()
    np.testing.assert_array_equal(back.wrist, sol.wrist)
    assert back.joints == sol.joints and back.slides == sol.slides
    assert back.criteria == sol.criteria and back.reason == sol.reason
    broken = sol.to_dict()
    del broken["contacts"]
    with pytest.raises(pg.OptionError, match="contacts"):
        pg.Solution.from_dict(broken)


def test_from_dict_refuses_a_wrist_that_disagrees_with_its_quaternion(dlr: pg.Hand) -> None:
    p = pg.generate_problem(dlr, ["thumb", "index"], "pinch", seed=3)
    d = solve_generated(dlr, p, 0).to_dict()
    d["wrist_quaternion"] = [0.0, 0.0, 0.0, 1.0]
    with pytest.raises(pg.OptionError, match="disagree"):
        pg.Solution.from_dict(d)
