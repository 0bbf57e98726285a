"""solve_batch: order, determinism across thread counts, per-slot errors, list form."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pinchgrasp as pg

FINGERS = ["thumb", "index", "middle", "ring"]


def _problems(hand: pg.Hand, count: int, grasp: str = "pinch") -> tuple[np.ndarray, np.ndarray]:
    sets = [pg.generate_problem(hand, FINGERS, grasp, seed=100 + i) for i in range(count)]
    return np.stack([s["points"] for s in sets]), np.stack([s["normals"] for s in sets])


def test_batch_matches_single_solves_and_any_thread_count(dlr: pg.Hand) -> None:
    points, normals = _problems(dlr, 40)
    one = pg.solve_batch(dlr, points, normals, seed=7, threads=1)
    two = pg.solve_batch(dlr, points, normals, seed=7, threads=2)
    default = pg.solve_batch(dlr, points, normals, seed=7)
    assert len(one) == 40
    np.testing.assert_array_equal(one.wrists, two.wrists)
    np.testing.assert_array_equal(one.joints, default.joints)
    assert one.feasible.sum() >= 39
    for i in (0, 13, 39):
        single = pg.solve(dlr, points[i], normals[i], fingers=FINGERS, seed=7 + i)
        np.testing.assert_array_equal(single.wrist, one[i].wrist)
        assert single.joints == one[i].joints
        np.testing.assert_array_equal(one.joints[i], [single.joints[n] for n in one.joint_names])


def test_a_bad_problem_reports_in_its_slot(dlr: pg.Hand) -> None:
    points, normals = _problems(dlr, 3)
    normals[1, 2] = 0.0  # a zero normal
    result = pg.solve_batch(dlr, points, normals)
    assert result.solutions[1] is None
    assert isinstance(result.errors[1], pg.NormalError)
    assert result.errors[0] is None and result.errors[2] is None
    assert np.isnan(result.wrists[1]).all()
    assert result.feasible[0] and result.feasible[2] and not result.feasible[1]
    with pytest.raises(pg.NormalError):
        result[1]
    with pytest.raises(IndexError):
        result[3]
    assert result[-1].feasible


def test_list_form_with_different_sizes_and_progress(dlr: pg.Hand) -> None:
    two = pg.generate_problem(dlr, ["thumb", "index"], "precision", seed=1)
    three = pg.generate_problem(dlr, ["thumb", "index", "middle"], seed=2)
    calls: list[tuple[int, int]] = []
    result = pg.solve_batch(
        dlr,
        [two["points"], three["points"]],
        [two["normals"], three["normals"]],
        fingers=[two["fingers"], three["fingers"]],
        grasp=[two["grasp"], three["grasp"]],
        progress=lambda done, total: calls.append((done, total)),
    )
    assert [len(s.contacts) for s in result.solutions if s is not None] == [2, 3]
    assert result[0].contacts[0].grasp == "precision"
    assert calls == [(2, 2)]


def test_bad_batch_arguments(dlr: pg.Hand) -> None:
    points, normals = _problems(dlr, 2)
    with pytest.raises(pg.ShapeError):
        pg.solve_batch(dlr, points, normals[:1])
    with pytest.raises(pg.ShapeError):
        pg.solve_batch(dlr, points[:, :, :2], normals[:, :, :2])
    with pytest.raises(pg.OptionError, match="threads"):
        pg.solve_batch(dlr, points, normals, threads=0)
    with pytest.raises(pg.ShapeError, match="one per problem"):
        pg.solve_batch(dlr, points, normals, fingers=[FINGERS])


def test_ctrl_c_stops_a_long_batch_promptly(tmp_path: Path) -> None:
    # A batch of about 10 s (unreachable sets with the reach pre-check off spend every
    # restart), interrupted after it has started: KeyboardInterrupt well before the end.
    script = tmp_path / "long_batch.py"
    script.write_text(
        textwrap.dedent(
            """
            import sys, time
            import numpy as np
            import pinchgrasp as pg
            hand = pg.Hand.dlr_hand2()
            p = pg.generate_problem(hand, ["thumb", "index"], seed=0, reachable=False)
            points = np.repeat(p["points"][None], 4000, axis=0)
            normals = np.repeat(p["normals"][None], 4000, axis=0)
            opts = pg.SolveOptions(precheck_reach=False)
            print("start", flush=True)
            try:
                pg.solve_batch(hand, points, normals, fingers=p["fingers"], options=opts)
            except KeyboardInterrupt:
                print("interrupted", flush=True)
                sys.exit(3)
            print("finished", flush=True)
            """
        )
    )
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "start"
    time.sleep(0.5)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    waited = time.perf_counter() - sent
    assert proc.returncode == 3, out
    assert "interrupted" in out
    assert waited < 3.0, f"took {waited:.2f} s to stop"


def _slow_batch(hand: pg.Hand, count: int) -> dict[str, Any]:
    """Arguments of a batch of ``count`` unreachable sets, each spending every restart."""
    p = pg.generate_problem(hand, ["thumb", "index"], seed=0, reachable=False)
    return {
        "points": np.repeat(p["points"][None], count, axis=0),
        "normals": np.repeat(p["normals"][None], count, axis=0),
        "fingers": p["fingers"],
        "options": pg.SolveOptions(precheck_reach=False),
    }


def test_progress_is_reported_while_a_batch_runs(dlr: pg.Hand) -> None:
    calls: list[tuple[int, int]] = []
    args = _slow_batch(dlr, 300)
    start = time.perf_counter()
    result = pg.solve_batch(
        dlr, **args, threads=1, progress=lambda done, total: calls.append((done, total))
    )
    took = time.perf_counter() - start
    assert len(result) == 300
    assert calls[-1] == (300, 300)
    assert all(total == 300 for _, total in calls)
    done = [d for d, _ in calls]
    assert done == sorted(done)
    if took > 0.3:  # reports come every 0.1 s: some before the end
        assert len(calls) >= 3 and done[0] < 300, (took, calls)


def test_an_exception_in_progress_stops_the_batch(dlr: pg.Hand) -> None:
    class Stop(Exception):
        pass

    seen: list[int] = []

    def stop(done: int, total: int) -> None:
        seen.append(done)
        raise Stop(f"{done} of {total}")

    # 1-2 s of work on one thread; the first report comes after 0.1 s.
    with pytest.raises(Stop):
        pg.solve_batch(dlr, **_slow_batch(dlr, 500), threads=1, progress=stop)
    assert len(seen) == 1 and seen[0] < 500, seen


# Wrist constraints and joint holds: an object placed at several poses (one translated
# contact set per problem), each with its own wrist box around its known wrist.
PLACEMENTS = np.array([[0.0, 0.0, 0.0], [0.06, 0.0, 0.0], [0.0, -0.05, 0.04], [-0.04, 0.03, -0.06]])
PALM_NORMAL = np.array([1.0, 0.0, 0.0])  # DLR palm frame: +x is the palmar normal


def _placed(hand: pg.Hand) -> tuple[dict[str, Any], np.ndarray, np.ndarray, np.ndarray]:
    """Problem seed 11 moved by each placement; points, normals (B, n, 3), wrists (B, 4, 4)."""
    p = pg.generate_problem(hand, ["thumb", "index"], "pinch", seed=11)
    points = p["points"][None] + PLACEMENTS[:, None, :]
    normals = np.repeat(p["normals"][None], len(PLACEMENTS), axis=0)
    wrists = np.repeat(p["wrist"][None], len(PLACEMENTS), axis=0)
    wrists[:, :3, 3] += PLACEMENTS
    return p, points, normals, wrists


def test_constrained_batch_equals_constrained_solves(dlr: pg.Hand) -> None:
    p, points, normals, wrists = _placed(dlr)
    t = wrists[:, :3, 3]
    lower, upper = t - 0.01, t + 0.01  # disjoint boxes, one per placement
    held = p["joints"]["thumb_abduction"]
    constraints = {
        "approach": (PALM_NORMAL, p["wrist"][:3, 0], np.radians(20.0)),
        "hold": {"thumb_abduction": held},
        "rest": {"ring_proximal_flexion": 1.0},
    }
    kw = {"fingers": p["fingers"], "seed": 5, **constraints}
    one = pg.solve_batch(dlr, points, normals, wrist_box=(lower, upper), threads=1, **kw)
    two = pg.solve_batch(dlr, points, normals, wrist_box=(lower, upper), threads=2, **kw)
    np.testing.assert_array_equal(one.wrists, two.wrists)
    np.testing.assert_array_equal(one.joints, two.joints)
    for i in range(len(PLACEMENTS)):
        single = pg.solve(
            dlr,
            points[i],
            normals[i],
            fingers=p["fingers"],
            seed=5 + i,
            wrist_box=(lower[i], upper[i]),
            **constraints,
        )
        np.testing.assert_array_equal(single.wrist, one[i].wrist)
        assert single.joints == one[i].joints
        assert single.feasible == one.feasible[i]
    assert one.feasible.all(), [s.reason for s in one.solutions if s is not None]
    origin = one.wrists[:, :3, 3]
    assert np.all(origin >= lower - 1e-5) and np.all(origin <= upper + 1e-5)
    cos = np.clip(one.wrists[:, :3, :3] @ PALM_NORMAL @ p["wrist"][:3, 0], -1.0, 1.0)
    assert np.all(np.arccos(cos) <= np.radians(20.0) + 1e-4)
    names = one.joint_names
    np.testing.assert_array_equal(one.joints[:, names.index("thumb_abduction")], held)
    np.testing.assert_array_equal(one.joints[:, names.index("ring_proximal_flexion")], 1.0)


def test_one_box_for_every_problem(dlr: pg.Hand) -> None:
    # A (3,) box is shared: every answer's wrist origin lies in the box of placement 0.
    p, points, normals, wrists = _placed(dlr)
    t = wrists[0, :3, 3]
    box = (t - 0.01, t + 0.01)
    result = pg.solve_batch(dlr, points, normals, fingers=p["fingers"], seed=9, wrist_box=box)
    for i in range(len(PLACEMENTS)):
        single = pg.solve(
            dlr, points[i], normals[i], fingers=p["fingers"], seed=9 + i, wrist_box=box
        )
        np.testing.assert_array_equal(single.wrist, result[i].wrist)
        assert single.joints == result[i].joints
    assert result.feasible[0]
    origin = result.wrists[result.feasible, :3, 3]
    assert np.all(origin >= box[0] - 1e-5) and np.all(origin <= box[1] + 1e-5)


def test_fixed_wrist_shared_and_per_problem(dlr: pg.Hand) -> None:
    sets = [pg.generate_problem(dlr, FINGERS, seed=100 + i) for i in range(3)]
    points = np.stack([s["points"] for s in sets])
    normals = np.stack([s["normals"] for s in sets])
    wrists = np.stack([s["wrist"] for s in sets])
    each = pg.solve_batch(dlr, points, normals, fixed_wrist=wrists, seed=3, threads=2)
    shared = pg.solve_batch(dlr, points, normals, fixed_wrist=wrists[1], seed=3, threads=1)
    for i in range(3):
        own = pg.solve(
            dlr, points[i], normals[i], fingers=FINGERS, seed=3 + i, fixed_wrist=wrists[i]
        )
        np.testing.assert_array_equal(own.wrist, each[i].wrist)
        assert own.joints == each[i].joints
        first = pg.solve(
            dlr, points[i], normals[i], fingers=FINGERS, seed=3 + i, fixed_wrist=wrists[1]
        )
        np.testing.assert_array_equal(first.wrist, shared[i].wrist)
        assert first.joints == shared[i].joints
    np.testing.assert_allclose(each.wrists, wrists, rtol=0, atol=1e-12)
    np.testing.assert_allclose(shared.wrists, np.repeat(wrists[1:2], 3, axis=0), rtol=0, atol=1e-12)
    assert each.feasible.sum() >= 2


def _bad_constraint_inputs(wrist: np.ndarray) -> list[tuple[dict[str, Any], type[Exception]]]:
    t = wrist[:3, 3]
    nan_wrist = wrist.copy()
    nan_wrist[0, 3] = np.nan
    return [
        ({"fixed_wrist": np.eye(3)}, pg.ShapeError),
        ({"fixed_wrist": nan_wrist}, pg.NonFiniteError),
        ({"fixed_wrist": np.diag([1.0, 1.0, -1.0, 1.0])}, pg.TransformError),
        ({"wrist_box": (t - 0.01, (t + 0.01)[:2])}, pg.ShapeError),
        ({"wrist_box": (t,)}, pg.ShapeError),
        ({"wrist_box": (t - 0.01, t + [np.nan, 0.0, 0.0])}, pg.NonFiniteError),
        ({"wrist_box": (t + 0.01, t - 0.01)}, pg.OptionError),
        ({"approach": (PALM_NORMAL, PALM_NORMAL[:2], 0.3)}, pg.ShapeError),
        ({"approach": (PALM_NORMAL, PALM_NORMAL)}, pg.ShapeError),
        ({"approach": (PALM_NORMAL, PALM_NORMAL, np.nan)}, pg.NonFiniteError),
        ({"hold": {"thumb_abduction": np.nan}}, pg.NonFiniteError),
        ({"hold": {"no_such_joint": 0.0}}, pg.UnknownNameError),
        ({"rest": {"no_such_joint": 0.0}}, pg.UnknownNameError),
        ({"hold": {"thumb_abduction": 3.0}}, pg.OptionError),
    ]


def test_constraint_errors_are_those_of_solve(dlr: pg.Hand) -> None:
    p, points, normals, _ = _placed(dlr)
    for kw, expected in _bad_constraint_inputs(p["wrist"]):
        with pytest.raises(expected) as from_solve:
            pg.solve(dlr, points[0], normals[0], fingers=p["fingers"], **kw)
        with pytest.raises(expected) as from_batch:
            pg.solve_batch(dlr, points, normals, fingers=p["fingers"], **kw)
        assert type(from_batch.value) is type(from_solve.value), kw
        assert isinstance(from_batch.value, pg.PinchGraspError)
    # Shared joint constraints are checked up front, also for an empty batch.
    with pytest.raises(pg.UnknownNameError):
        pg.solve_batch(
            dlr, np.zeros((0, 2, 3)), np.zeros((0, 2, 3)), fingers=p["fingers"], hold={"x": 0.0}
        )


def test_per_problem_constraint_errors(dlr: pg.Hand) -> None:
    p, points, normals, wrists = _placed(dlr)
    t = wrists[:, :3, 3]
    kw = {"fingers": p["fingers"]}
    with pytest.raises(pg.ShapeError, match="B = 4"):
        pg.solve_batch(dlr, points, normals, fixed_wrist=wrists[:3], **kw)
    with pytest.raises(pg.ShapeError, match="B = 4"):
        pg.solve_batch(dlr, points, normals, wrist_box=(t[:3] - 0.01, t[:3] + 0.01), **kw)
    with pytest.raises(pg.ShapeError):  # one per problem and one for all mixed
        pg.solve_batch(dlr, points, normals, wrist_box=(t - 0.01, t[0] + 0.01), **kw)
    with pytest.raises(pg.ShapeError):
        pg.solve_batch(dlr, points, normals, fixed_wrist=wrists[:, :3], **kw)
    with pytest.raises(pg.ShapeError):  # a stack is for solve_batch only
        pg.solve(dlr, points[0], normals[0], wrist_box=(t - 0.01, t + 0.01), **kw)
    bad = wrists.copy()
    bad[2, 1, 3] = np.inf
    with pytest.raises(pg.NonFiniteError, match=r"fixed_wrist\[2\]"):
        pg.solve_batch(dlr, points, normals, fixed_wrist=bad, **kw)
    lower, upper = t - 0.01, t + 0.01
    lower[3, 0] = upper[3, 0] + 0.1  # lower > upper in problem 3 only, as solve refuses
    with pytest.raises(pg.OptionError, match="problem 3"):
        pg.solve_batch(dlr, points, normals, wrist_box=(lower, upper), **kw)
    lower[3, 0] = np.nan
    with pytest.raises(pg.NonFiniteError, match="problem 3"):
        pg.solve_batch(dlr, points, normals, wrist_box=(lower, upper), **kw)
