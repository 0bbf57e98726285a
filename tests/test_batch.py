"""solve_batch: order, determinism across thread counts, per-slot errors, list form."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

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
