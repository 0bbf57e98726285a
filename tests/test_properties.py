"""Property tests (hypothesis): valid input gives a verified or an honestly infeasible answer;
invalid input raises a PinchGraspError subclass, never anything else.

A feasible answer is re-verified independently by ``conftest.check_solution`` (numpy forward
kinematics from ``hand.link_poses(sol.joints)`` and ``sol.wrist``, not the solver's code).
``InternalError`` (a caught Rust panic) is a PinchGraspError too, but here it counts as a bug.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import pinchgrasp as pg

from conftest import THIRD_PARTY_KEYS, check_solution, load_third_party

DLR = pg.Hand.dlr_hand2()
FINGERS = list(DLR.finger_names)
GRASPS = ["pinch", "precision"]
DLR_URDF = (
    Path(__file__).resolve().parent.parent / "crates" / "grasp_core" / "data" / "dlr_hand2"
).joinpath("dlr_hand2.urdf")
SIDECAR_TEXT = DLR_URDF.with_name("dlr_hand2.hand.toml").read_text()
HONEST_STOPS = {"restarts_exhausted", "time_budget", "unreachable"}
#: Small budget: enough to verify most generated problems, quick when it cannot.
QUICK = {"max_restarts": 4}

FAST = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
FAST_INVALID = settings(max_examples=60, deadline=None)
HEAVY = settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def expect_clean_error(call: Callable[[], Any], expected: type[pg.PinchGraspError]) -> None:
    """`call` raises `expected` (a PinchGraspError subclass), not InternalError or anything else."""
    try:
        call()
    except pg.InternalError as e:  # a Rust panic caught at the boundary: a bug
        pytest.fail(f"InternalError (panic in the core): {e}")
    except pg.PinchGraspError as e:
        assert isinstance(e, expected), (type(e).__name__, str(e))
        assert str(e)
    else:
        pytest.fail(f"no exception; expected {expected.__name__}")


def clean_or_error(call: Callable[[], Any]) -> Any:
    """Run `call`; a PinchGraspError other than InternalError is fine, and so is a result."""
    try:
        return call()
    except pg.InternalError as e:
        pytest.fail(f"InternalError (panic in the core): {e}")
    except pg.PinchGraspError as e:
        assert str(e)
        return None


def check_answer(
    hand: pg.Hand,
    sol: pg.Solution,
    points: np.ndarray,
    normals: np.ndarray,
    fingers: list[str],
    grasp: list[str],
    options: pg.SolveOptions,
) -> None:
    """A verified answer that re-checks independently, or an honest infeasible one."""
    assert sol.fingers == fingers
    assert len(sol.contacts) == len(fingers)
    if sol.feasible:
        assert sol.reason == "verified" and sol.termination == "verified"
        check_solution(hand, sol, points, normals, fingers, grasp, options)
    else:
        assert sol.termination in HONEST_STOPS, sol.termination
        assert sol.reason and sol.reason != "verified"
        failing = [c for c in sol.contacts if not c.ok]
        assert failing or sol.limit_violations or sol.termination == "unreachable", sol.reason
        # The reason names every failing contact's finger.
        for c in failing:
            assert f"({c.finger})" in sol.reason, (c.finger, sol.reason)


# Valid input ---------------------------------------------------------------------------------

finger_sets = st.permutations(FINGERS).flatmap(
    lambda order: st.integers(1, len(order)).map(lambda k: list(order[:k]))
)


@st.composite
def generated(draw: st.DrawFn, hand: pg.Hand = DLR, perturb: bool = True) -> dict[str, Any]:
    """A generated reachable problem, maybe perturbed; grasp one for all or one per contact."""
    names = list(hand.finger_names)
    fingers = draw(
        st.permutations(names).flatmap(
            lambda order: st.integers(1, len(order)).map(lambda k: list(order[:k]))
        )
    )
    if draw(st.booleans()):
        grasp_arg: str | list[str] = draw(st.sampled_from(GRASPS))
        grasp = [grasp_arg] * len(fingers)
    else:
        grasp = draw(
            st.lists(st.sampled_from(GRASPS), min_size=len(fingers), max_size=len(fingers))
        )
        grasp_arg = grasp
    seed = draw(st.integers(0, 2**32 - 1))
    problem = pg.generate_problem(hand, fingers, grasp_arg, seed=seed)
    points = problem["points"].copy()
    normals = problem["normals"].copy()
    # Perturbations: none, below the tolerance, about it, far beyond it.
    scale = draw(st.sampled_from([0.0, 1e-5, 5e-4, 3e-3, 3e-2])) if perturb else 0.0
    if scale:
        rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
        points += scale * rng.standard_normal(points.shape)
        normals += 10.0 * scale * rng.standard_normal(normals.shape)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return {
        "points": points,
        "normals": normals,
        "fingers": fingers,
        "grasp": grasp,
        "grasp_arg": grasp_arg,
        "seed": seed,
        "perturbed": bool(scale),
        "answer": problem,
    }


def solve_and_check(hand: pg.Hand, case: dict[str, Any], options: pg.SolveOptions) -> pg.Solution:
    sol = pg.solve(
        hand,
        case["points"],
        case["normals"],
        fingers=case["fingers"],
        grasp=case["grasp_arg"],
        seed=case["seed"] % 1000,
        options=options,
    )
    check_answer(
        hand, sol, case["points"], case["normals"], case["fingers"], case["grasp"], options
    )
    if not case["perturbed"]:
        # Reachable by construction: the reach certificate must never refuse it.
        assert sol.termination != "unreachable", sol.reason
    return sol


@FAST
@given(case=generated(), restarts=st.integers(0, 4))
def test_generated_problems_verify_or_fail_honestly(case: dict[str, Any], restarts: int) -> None:
    solve_and_check(DLR, case, pg.SolveOptions(max_restarts=restarts))


@FAST
@given(case=generated(perturb=False))
def test_generated_problem_from_its_answer(case: dict[str, Any]) -> None:
    """Started at the configuration it was read off, an unperturbed problem verifies at once."""
    assert not case["perturbed"]
    answer = case["answer"]
    initial = {"wrist": answer["wrist"], "joints": answer["joints"]}
    sol = pg.solve(
        DLR,
        case["points"],
        case["normals"],
        fingers=case["fingers"],
        grasp=case["grasp_arg"],
        initial=initial,
        options=pg.SolveOptions(max_restarts=0),
    )
    check_answer(
        DLR, sol, case["points"], case["normals"], case["fingers"], case["grasp"], pg.SolveOptions()
    )
    assert sol.feasible, sol.reason
    fixed = pg.solve(
        DLR,
        case["points"],
        case["normals"],
        fingers=case["fingers"],
        grasp=case["grasp_arg"],
        fixed_wrist=answer["wrist"],
        options=pg.SolveOptions(**QUICK),
    )
    check_answer(
        DLR,
        fixed,
        case["points"],
        case["normals"],
        case["fingers"],
        case["grasp"],
        pg.SolveOptions(),
    )
    # The fingers alone can reach the contacts (the answer's joints do), so the fixed-wrist
    # solve verifies: measured on 100 examples (4 hypothesis seeds), none failed.
    assert fixed.feasible, fixed.reason
    np.testing.assert_allclose(fixed.wrist, answer["wrist"], atol=1e-12)


@FAST
@given(
    case=generated(),
    tol=st.sampled_from([1e-5, 1e-4, 1e-3, 1e-2]),
    orientation=st.sampled_from([1e-3, 0.02, 0.2]),
)
def test_tolerances_are_honoured(case: dict[str, Any], tol: float, orientation: float) -> None:
    options = pg.SolveOptions(
        position_tolerance=tol, orientation_tolerance=orientation, max_restarts=2
    )
    solve_and_check(DLR, case, options)


@FAST
@given(case=generated(), threads=st.sampled_from([1, 2]))
def test_batch_of_one_matches_solve(case: dict[str, Any], threads: int) -> None:
    options = pg.SolveOptions(**QUICK)
    seed = case["seed"] % 1000
    single = pg.solve(
        DLR,
        case["points"],
        case["normals"],
        fingers=case["fingers"],
        grasp=case["grasp_arg"],
        seed=seed,
        options=options,
    )
    batch = pg.solve_batch(
        DLR,
        [case["points"]],
        [case["normals"]],
        fingers=[case["fingers"]],
        grasp=[case["grasp"]],
        seed=seed,
        threads=threads,
        options=options,
    )
    assert batch.errors == [None]
    np.testing.assert_array_equal(batch[0].wrist, single.wrist)
    assert batch[0].joints == single.joints
    check_answer(
        DLR, batch[0], case["points"], case["normals"], case["fingers"], case["grasp"], options
    )


@pytest.mark.slow
@HEAVY
@given(case=generated(), restarts=st.integers(0, 40))
def test_generated_problems_heavy(case: dict[str, Any], restarts: int) -> None:
    solve_and_check(DLR, case, pg.SolveOptions(max_restarts=restarts))


@pytest.mark.slow
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_third_party_hands_heavy(shared_hands: Path, data: st.DataObject) -> None:
    key = data.draw(st.sampled_from(THIRD_PARTY_KEYS))
    hand = load_third_party(shared_hands, key)
    case = data.draw(generated(hand))
    solve_and_check(hand, case, pg.SolveOptions(max_restarts=10))


@pytest.mark.parametrize("key", THIRD_PARTY_KEYS)
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_third_party_hands(shared_hands: Path, key: str, data: st.DataObject) -> None:
    """The heavy variant's property, each hand in turn, in the default (CI) run."""
    hand = load_third_party(shared_hands, key)
    case = data.draw(generated(hand))
    solve_and_check(hand, case, pg.SolveOptions(max_restarts=10))


# Invalid input: contacts ---------------------------------------------------------------------

bad_numbers = st.sampled_from([math.nan, math.inf, -math.inf])
ARRAY = st.sampled_from(["points", "normals"])


def base_case(seed: int = 0) -> dict[str, Any]:
    problem = pg.generate_problem(DLR, ["thumb", "index", "middle"], seed=seed)
    return {
        "points": problem["points"].copy(),
        "normals": problem["normals"].copy(),
        "fingers": ["thumb", "index", "middle"],
    }


def solve_case(case: dict[str, Any], **kw: Any) -> pg.Solution:
    args = {"options": pg.SolveOptions(max_restarts=0), **case, **kw}
    points = args.pop("points")
    normals = args.pop("normals")
    return pg.solve(DLR, points, normals, **args)


@FAST_INVALID
@given(
    which=ARRAY,
    row=st.integers(0, 2),
    col=st.integers(0, 2),
    value=bad_numbers,
    as_list=st.booleans(),
)
def test_non_finite_contacts_raise(
    which: str, row: int, col: int, value: float, as_list: bool
) -> None:
    case = base_case()
    case[which][row, col] = value
    if as_list:
        case[which] = case[which].tolist()
    expect_clean_error(lambda: solve_case(case), pg.NonFiniteError)


@FAST_INVALID
@given(
    shape=st.lists(st.integers(0, 5), min_size=0, max_size=4),
    which=ARRAY,
)
def test_wrong_shapes_raise(shape: list[int], which: str) -> None:
    case = base_case()
    assume(tuple(shape) != (3, 3))
    case[which] = np.ones(shape)
    expect_clean_error(lambda: solve_case(case), pg.ShapeError)


@FAST_INVALID
@given(n=st.integers(0, 6), which=st.sampled_from(["points", "normals", "fingers", "grasp"]))
def test_mismatched_lengths_raise(n: int, which: str) -> None:
    assume(n != 3)
    case = base_case()
    if which == "fingers":
        case["fingers"] = (FINGERS * 2)[:n]
        expected: type[pg.PinchGraspError] = pg.ShapeError
    elif which == "grasp":
        assume(n != 1)
        case["grasp"] = ["pinch"] * n
        expected = pg.ShapeError
    else:
        case[which] = np.tile(case[which][:1], (n, 1))
        expected = pg.ShapeError
    expect_clean_error(lambda: solve_case(case), expected)


@FAST_INVALID
@given(
    row=st.integers(0, 2),
    length=st.one_of(st.just(0.0), st.floats(0.0, 0.99), st.floats(1.01, 1e300)),
)
def test_non_unit_normals_raise(row: int, length: float) -> None:
    case = base_case()
    case["normals"][row] *= length
    expect_clean_error(lambda: solve_case(case), pg.NormalError)


@FAST_INVALID
@given(
    names=st.lists(st.one_of(st.sampled_from(FINGERS), st.text(max_size=8)), min_size=3, max_size=3)
)
def test_unknown_or_repeated_fingers_raise(names: list[str]) -> None:
    unknown = [n for n in names if n not in FINGERS]
    repeated = len(set(names)) < len(names)
    assume(unknown or repeated)
    case = base_case()
    case["fingers"] = names
    # The first offending contact decides which error.
    seen: set[str] = set()
    expected: type[pg.PinchGraspError] = pg.UnknownNameError
    for n in names:
        if n not in FINGERS:
            expected = pg.UnknownNameError
            break
        if n in seen:
            expected = pg.RepeatedFingerError
            break
        seen.add(n)
    expect_clean_error(lambda: solve_case(case), expected)


@FAST_INVALID
@given(
    grasp=st.one_of(st.text(max_size=10), st.lists(st.text(max_size=10), min_size=3, max_size=3))
)
def test_unknown_grasp_types_raise(grasp: str | list[str]) -> None:
    values = [grasp] if isinstance(grasp, str) else grasp
    assume(any(g not in GRASPS for g in values))
    expect_clean_error(lambda: solve_case(base_case(), grasp=grasp), pg.UnknownNameError)


@FAST_INVALID
@given(
    where=st.sampled_from(["fixed_wrist", "initial_wrist", "initial_joint", "link_poses"]),
    index=st.integers(0, 15),
    value=bad_numbers,
)
def test_non_finite_poses_and_joints_raise(where: str, index: int, value: float) -> None:
    case = base_case()
    if where == "link_poses":
        name = DLR.joint_names[index % len(DLR.joint_names)]
        expect_clean_error(lambda: DLR.link_poses({name: value}), pg.NonFiniteError)
        return
    if where == "initial_joint":
        name = DLR.joint_names[index % len(DLR.joint_names)]
        initial: dict[str, Any] = {"joints": {name: value}}
        expect_clean_error(lambda: solve_case(case, initial=initial), pg.NonFiniteError)
        return
    pose = np.eye(4)
    pose.flat[index] = value
    if where == "fixed_wrist":
        expect_clean_error(lambda: solve_case(case, fixed_wrist=pose), pg.NonFiniteError)
    else:
        expect_clean_error(lambda: solve_case(case, initial={"wrist": pose}), pg.NonFiniteError)


@FAST_INVALID
@given(
    matrix=st.lists(st.floats(-10, 10, allow_nan=False), min_size=16, max_size=16).map(
        lambda v: np.array(v).reshape(4, 4)
    )
)
def test_non_rigid_wrists_raise(matrix: np.ndarray) -> None:
    rotation = matrix[:3, :3]
    rigid = (
        np.array_equal(matrix[3], [0.0, 0.0, 0.0, 1.0])
        and np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-6)
        and np.linalg.det(rotation) > 0
    )
    assume(not rigid)
    expect_clean_error(lambda: solve_case(base_case(), fixed_wrist=matrix), pg.TransformError)


@FAST_INVALID
@given(
    option=st.sampled_from(
        [
            "position_tolerance",
            "orientation_tolerance",
            "penalty_initial",
            "sharpness_initial",
            "exponent_cap",
            "lambda_initial",
            "penalty_growth",
            "sharpness_growth",
            "precision_max_axis_dot",
            "pad_max_dot",
            "direction_margin",
            "abandon_error",
            "time_budget",
        ]
    ),
    value=st.sampled_from([math.nan, -math.inf, -1.0, -1e-12, 0.0, 1e300, math.inf]),
)
def test_bad_float_options_raise_or_are_accepted(option: str, value: float) -> None:
    """Every value either builds (and then solves cleanly) or raises OptionError."""
    try:
        options = pg.SolveOptions(**{option: value})
    except pg.InternalError as e:
        pytest.fail(f"InternalError: {e}")
    except pg.PinchGraspError as e:
        assert isinstance(e, pg.OptionError), e
        return
    assert math.isfinite(value) or (option in ("abandon_error", "time_budget") and value > 0)
    clean_or_error(lambda: solve_case(base_case(), options=options))


# Invalid input: hand files -------------------------------------------------------------------

SPEC = pg.FingerSpec("f", "tip", ((0, 0, 0), (0, 0, 0.03)), (1, 0, 0), 0.01)
URDF_TEXT = DLR_URDF.read_text()


@st.composite
def mutated(draw: st.DrawFn, text: str) -> str:
    """`text` with a few random deletions, insertions and replacements."""
    for _ in range(draw(st.integers(1, 6))):
        i = draw(st.integers(0, len(text)))
        j = min(len(text), i + draw(st.integers(0, 40)))
        insert = draw(
            st.one_of(
                st.text(max_size=8),
                st.sampled_from(
                    ["<", ">", "/>", '"', "NaN", "inf", "1e308", "-", '<link name="x"/>', "&"]
                ),
            )
        )
        text = text[:i] + insert + text[j:]
    return text


def check_urdf_text(text: str) -> None:
    """Building from `text` (and using the hand if it builds) never goes wrong uncleanly."""
    for fingers in ([], [SPEC], list(DLR.finger_specs)):
        hand = clean_or_error(lambda f=fingers: pg.Hand.from_urdf_string(text, f))
        if hand is not None:
            clean_or_error(lambda h=hand: h.link_poses())
            if hand.finger_names:
                problem = clean_or_error(
                    lambda h=hand: pg.generate_problem(h, h.finger_names[:1], seed=0)
                )
                if problem is not None:
                    clean_or_error(
                        lambda h=hand, p=problem: pg.solve(
                            h,
                            p["points"],
                            p["normals"],
                            fingers=p["fingers"],
                            options=pg.SolveOptions(max_restarts=0),
                        )
                    )


def sidecar_hand(text: str) -> pg.Hand:
    fd, name = tempfile.mkstemp(suffix=".hand.toml")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", errors="surrogatepass") as f:
            f.write(text)
        return pg.Hand.from_sidecar(name, urdf=DLR_URDF)
    finally:
        os.unlink(name)


def check_sidecar_text(text: str) -> None:
    hand = clean_or_error(lambda: sidecar_hand(text))
    if hand is not None:
        clean_or_error(lambda: hand.link_poses())


@FAST_INVALID
@given(text=st.one_of(st.text(max_size=200), mutated(URDF_TEXT)))
def test_garbage_urdf_text(text: str) -> None:
    check_urdf_text(text)


@FAST_INVALID
@given(text=st.one_of(st.text(max_size=200), mutated(SIDECAR_TEXT)))
def test_garbage_sidecar_text(text: str) -> None:
    check_sidecar_text(text)


@FAST_INVALID
@given(
    name=st.text(max_size=6),
    link=st.sampled_from(["tip", "palm", "nowhere", ""]),
    start=st.tuples(*[st.floats(allow_nan=True, allow_infinity=True)] * 3),
    end=st.tuples(*[st.floats(-0.1, 0.1)] * 3),
    pad=st.tuples(*[st.floats(allow_nan=True, allow_infinity=True)] * 3),
    radius=st.floats(allow_nan=True, allow_infinity=True),
)
def test_garbage_finger_specs(
    name: str,
    link: str,
    start: tuple[float, float, float],
    end: tuple[float, float, float],
    pad: tuple[float, float, float],
    radius: float,
) -> None:
    urdf = (
        '<robot name="r"><link name="palm"/><link name="tip"/><joint name="j" type="revolute">'
        '<parent link="palm"/><child link="tip"/><axis xyz="0 1 0"/>'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )

    def build() -> pg.Hand:
        return pg.Hand.from_urdf_string(
            urdf, [pg.FingerSpec(name, link, (start, end), pad, radius)]
        )

    hand = clean_or_error(build)
    if hand is not None:
        problem = clean_or_error(lambda: pg.generate_problem(hand, [name], seed=0))
        if problem is not None:
            clean_or_error(
                lambda: pg.solve(
                    hand,
                    problem["points"],
                    problem["normals"],
                    fingers=[name],
                    options=pg.SolveOptions(max_restarts=0),
                )
            )


@pytest.mark.slow
@settings(max_examples=1500, deadline=None)
@given(text=st.one_of(st.text(max_size=2000), mutated(URDF_TEXT), mutated(SIDECAR_TEXT)))
def test_garbage_hand_files_heavy(text: str) -> None:
    check_urdf_text(text)
    check_sidecar_text(text)


# Regressions: bugs found by this file and the fuzzers --------------------------------------


@pytest.mark.parametrize(
    "kwargs", [{"max_restarts": -1}, {"max_iterations": -1}, {"stage_iterations": -1}]
)
def test_negative_counts_raise_option_error(kwargs: dict[str, int]) -> None:
    # Was: OverflowError from pyo3's unsigned conversion.
    expect_clean_error(lambda: pg.SolveOptions(**kwargs), pg.OptionError)


def test_negative_seed_raises_option_error() -> None:
    # Was: OverflowError from pyo3's unsigned conversion.
    expect_clean_error(lambda: solve_case(base_case(), seed=-1), pg.OptionError)
    expect_clean_error(lambda: pg.generate_problem(DLR, ["thumb"], seed=-1), pg.OptionError)


WIDE = (
    '<robot name="wide"><link name="palm"/><link name="tip"/>'
    '<joint name="j" type="revolute"><parent link="palm"/><child link="tip"/><axis xyz="0 1 0"/>'
    '<limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/></joint></robot>'
)


def test_generate_problem_on_a_hand_with_a_huge_joint_range() -> None:
    # Was: InternalError (panic: index out of bounds in generate::reachable).
    hand = pg.Hand.from_urdf_string(WIDE.format(lower=-1e308, upper=1e308), [SPEC])
    # Generating a problem or a clean error are both fine; a panic is not.
    clean_or_error(lambda: pg.generate_problem(hand, ["f"], seed=1))


def test_default_link_poses_on_a_hand_with_huge_limits() -> None:
    # Was: NonFiniteError, mid_configuration overflowed (0.5 * (lower + upper)).
    hand = pg.Hand.from_urdf_string(WIDE.format(lower=1e308, upper=1.7e308), [SPEC])
    assert np.isfinite(hand.mid_configuration()).all()
    hand.link_poses()


@pytest.mark.parametrize("seed", [76, 81, 134, 230])
def test_termination_verified_only_when_feasible(seed: int) -> None:
    """Was: a start that verified was discarded for an earlier unverified one with violation 0
    (pad . n == pad_max_dot exactly), and the answer said termination "verified" while
    feasible was False (grasp_core::solve's best-candidate choice)."""
    problem = pg.generate_problem(DLR, ["index"], "pinch", seed=seed)
    with pytest.raises(pg.OptionError, match="pad_max_dot"):
        pg.SolveOptions(pad_max_dot=-1.0)  # pad . n < -1 never holds: refused
    options = pg.SolveOptions(pad_max_dot=-0.9999, max_restarts=2)
    sol = pg.solve(
        DLR, problem["points"], problem["normals"], fingers=["index"], options=options, seed=seed
    )
    assert (sol.termination == "verified") == sol.feasible, (sol.termination, sol.reason)
    check_answer(DLR, sol, problem["points"], problem["normals"], ["index"], ["pinch"], options)
