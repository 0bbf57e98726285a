"""One Hand shared by many Python threads gives bit-identical answers to serial use, to
solve_batch at any thread count, and across interpreter restarts."""

from __future__ import annotations

import os
import random
import subprocess
import sys
import textwrap
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np
import pytest

import pinchgrasp as pg

from conftest import solve_generated

FINGERS = ["thumb", "index", "middle", "ring"]
N_PROBLEMS = 50
SEED = 1234
OPTIONS = pg.SolveOptions(max_restarts=8)


def make_problems(hand: pg.Hand) -> list[dict[str, Any]]:
    """50 generated problems with varied finger sets, orders and grasp types."""
    rng = random.Random(7)
    problems = []
    for i in range(N_PROBLEMS):
        fingers = rng.sample(FINGERS, rng.randint(2, 4))
        grasp = [rng.choice(["pinch", "precision"]) for _ in fingers]
        problems.append(pg.generate_problem(hand, fingers, grasp, seed=500 + i))
    return problems


@pytest.fixture(scope="module")
def problems(dlr: pg.Hand) -> list[dict[str, Any]]:
    return make_problems(dlr)


def solve_one(hand: pg.Hand, problem: dict[str, Any], i: int) -> pg.Solution:
    # solve_batch gives problem i the seed SEED + i; use the same here.
    return solve_generated(hand, problem, SEED + i, options=OPTIONS)


Key = tuple[bytes, tuple[tuple[str, bytes], ...], bytes, bool, int, int]


def key(sol: pg.Solution) -> Key:
    """Everything that must be bit-identical: wrist and DOF bytes, joint values by name."""
    joints = tuple((name, np.float64(v).tobytes()) for name, v in sol.joints.items())
    return (
        sol.wrist.tobytes(),
        joints,
        sol.dofs.tobytes(),
        sol.feasible,
        sol.iterations,
        sol.restarts,
    )


@pytest.fixture(scope="module")
def serial(dlr: pg.Hand, problems: list[dict[str, Any]]) -> list[pg.Solution]:
    return [solve_one(dlr, p, i) for i, p in enumerate(problems)]


def threaded(hand: pg.Hand, problems: list[dict[str, Any]], order: list[int]) -> list[Key]:
    """Solve every problem from 8 threads at once, submitted in `order`."""
    with ThreadPoolExecutor(max_workers=8) as pool:
        futures = {i: pool.submit(solve_one, hand, problems[i], i) for i in order}
        return [key(futures[i].result()) for i in range(len(problems))]


def test_serial_answers_are_mostly_verified(serial: list[pg.Solution]) -> None:
    # Not the point of this file, but identical garbage would prove little.
    assert sum(s.feasible for s in serial) >= 45


def test_eight_threads_match_serial(
    dlr: pg.Hand, problems: list[dict[str, Any]], serial: list[pg.Solution]
) -> None:
    expected = [key(s) for s in serial]
    order = list(range(N_PROBLEMS))
    assert threaded(dlr, problems, order) == expected
    random.Random(3).shuffle(order)
    assert threaded(dlr, problems, order) == expected


def test_repeated_threaded_runs_are_identical(dlr: pg.Hand, problems: list[dict[str, Any]]) -> None:
    order = list(range(N_PROBLEMS))[::-1]
    first = threaded(dlr, problems, order)
    for _ in range(2):
        assert threaded(dlr, problems, order) == first


def test_threads_share_one_hand_with_other_calls(
    dlr: pg.Hand, problems: list[dict[str, Any]], serial: list[pg.Solution]
) -> None:
    """Solves interleaved with FK and problem generation on the same Hand."""
    poses = {k: v.tobytes() for k, v in dlr.link_poses().items()}

    def mixed(i: int) -> Key:
        assert {k: v.tobytes() for k, v in dlr.link_poses().items()} == poses
        again = pg.generate_problem(dlr, problems[i]["fingers"], problems[i]["grasp"], seed=500 + i)
        np.testing.assert_array_equal(again["points"], problems[i]["points"])
        return key(solve_one(dlr, problems[i], i))

    with ThreadPoolExecutor(max_workers=8) as pool:
        got = list(pool.map(mixed, range(N_PROBLEMS)))
    assert got == [key(s) for s in serial]


def batch_keys(hand: pg.Hand, problems: list[dict[str, Any]], threads: int | None) -> list[Key]:
    result = pg.solve_batch(
        hand,
        [p["points"] for p in problems],
        [p["normals"] for p in problems],
        fingers=[p["fingers"] for p in problems],
        grasp=[p["grasp"] for p in problems],
        seed=SEED,
        threads=threads,
        options=OPTIONS,
    )
    assert result.errors == [None] * len(problems)
    keys = [key(result[i]) for i in range(len(problems))]
    # The stacked arrays agree with the per-problem solutions.
    for i in range(len(problems)):
        np.testing.assert_array_equal(result.wrists[i], result[i].wrist)
        np.testing.assert_array_equal(
            result.joints[i], [result[i].joints[n] for n in result.joint_names]
        )
    return keys


@pytest.mark.parametrize("threads", [1, 2, None])
def test_solve_batch_matches_serial(
    dlr: pg.Hand,
    problems: list[dict[str, Any]],
    serial: list[pg.Solution],
    threads: int | None,
) -> None:
    assert batch_keys(dlr, problems, threads) == [key(s) for s in serial]


def test_concurrent_batches_from_python_threads(
    dlr: pg.Hand, problems: list[dict[str, Any]], serial: list[pg.Solution]
) -> None:
    expected = [key(s) for s in serial]
    with ThreadPoolExecutor(max_workers=4) as pool:
        runs = list(pool.map(lambda t: batch_keys(dlr, problems, t), [1, 2, 1, 2]))
    for run in runs:
        assert run == expected


SCRIPT = textwrap.dedent(
    """
    import pinchgrasp as pg
    hand = pg.Hand.dlr_hand2()
    p = pg.generate_problem(hand, ["thumb", "index", "middle"], ["pinch", "precision", "pinch"],
                            seed=21)
    sol = pg.solve(hand, p["points"], p["normals"], fingers=p["fingers"], grasp=p["grasp"],
                   seed=5)
    print(repr(sol.wrist.tobytes().hex()))
    print(repr(sol.dofs.tobytes().hex()))
    print(sorted(sol.joints.items()))
    print(sol.feasible, sol.iterations, sol.restarts)
    """
)


def run_fresh(hash_seed: str) -> str:
    env = dict(os.environ, PYTHONHASHSEED=hash_seed)
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    return out.stdout


def test_fresh_interpreters_print_identical_bits() -> None:
    first = run_fresh("1")
    second = run_fresh("2")
    assert first == second
    assert first.splitlines()[3].startswith("True"), first
    # And the same bits as in this process.
    hand = pg.Hand.dlr_hand2()
    p = pg.generate_problem(
        hand, ["thumb", "index", "middle"], ["pinch", "precision", "pinch"], seed=21
    )
    sol = pg.solve(hand, p["points"], p["normals"], fingers=p["fingers"], grasp=p["grasp"], seed=5)
    assert first.splitlines()[0] == repr(sol.wrist.tobytes().hex())
