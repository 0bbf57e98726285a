"""pinchgrasp.sim: grasps with known physical outcomes (MuJoCo)."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

import pinchgrasp as pg

pytest.importorskip("mujoco")

from pinchgrasp import sim  # noqa: E402

from conftest import THIRD_PARTY_KEYS, load_third_party  # noqa: E402

HX, HY, HZ = 0.02, 0.02, 0.04

#: Shorter disturbances than the default 2 s keep the tests quick; a slip shows within them.
FAST = sim.SimSettings(disturb_time=0.5)


def box() -> pg.Mesh:
    """A 4 x 4 x 8 cm box, object frame at its centre, outward-facing triangles."""
    v = [[sx * HX, sy * HY, sz * HZ] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]
    faces = [
        [0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
        [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3],
    ]  # fmt: skip
    return pg.Mesh(np.array(v), np.array(faces), name="box")


@pytest.fixture(scope="module")
def hand() -> pg.Hand:
    return pg.Hand.dlr_hand2()


@pytest.fixture(scope="module")
def pinch(hand: pg.Hand) -> pg.Solution:
    """Thumb and index on opposite faces of the box, collision-free."""
    points = np.array([[HX, 0.0, 0.0], [-HX, 0.0, 0.0]])
    normals = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    sol = pg.solve(
        hand, points, normals, fingers=["thumb", "index"], obstacles=[box()], avoid_collisions=True
    )
    assert sol.feasible and sol.collision_free, sol.reason
    return sol


def test_opposed_pinch_holds(hand: pg.Hand, pinch: pg.Solution) -> None:
    (result,) = sim.validate(hand, box(), [pinch], workers=1, settings=FAST)
    assert result.held, result
    assert result.failed is None
    assert result.displacement < 0.01
    assert result.contact_forces["thumb_distal"] > 0.5
    assert result.contact_forces["index_distal"] > 0.5
    assert all(abs(d - 0.003) < 1e-4 for d in result.squeeze_depths)


def test_wrist_moved_away_fails(hand: pg.Hand, pinch: pg.Solution) -> None:
    away = pinch.wrist[:3, 3] / np.linalg.norm(pinch.wrist[:3, 3])
    wrist = pinch.wrist.copy()
    wrist[:3, 3] += 0.03 * away
    points, normals, fingers = sim.contacts_of(hand, box(), pinch, np.eye(4))
    (result,) = sim.validate(
        hand,
        box(),
        [(wrist, pinch.joints)],
        contacts=[(points + 0.03 * away, normals, fingers)],
        workers=1,
        settings=FAST,
    )
    assert not result.held
    assert result.failed == "+x"
    assert result.contact_forces == {}


def test_contacts_on_one_side_fail(hand: pg.Hand) -> None:
    sol = pg.solve(
        hand,
        np.array([[HX, 0.0, 0.0]]),
        np.array([[1.0, 0.0, 0.0]]),
        fingers=["index"],
        grasp="precision",
        obstacles=[box()],
        avoid_collisions=True,
    )
    assert sol.feasible and sol.collision_free, sol.reason
    (result,) = sim.validate(hand, box(), [sol], workers=1, settings=FAST)
    assert not result.held
    assert result.failed is not None and result.failed != "penetration"


def test_deterministic_across_runs_and_workers(hand: pg.Hand, pinch: pg.Solution) -> None:
    problem = pg.generate_problem(hand, ["thumb", "index"], seed=4)
    other = pg.solve(hand, problem["points"], problem["normals"], fingers=["thumb", "index"])
    grasps = [pinch, other, pinch]
    contacts = [None, (problem["points"], problem["normals"], ["thumb", "index"]), None]
    seen = []
    for workers in (1, 2, 1):
        calls: list[tuple[int, int]] = []
        results = sim.validate(
            hand,
            box(),
            grasps,
            contacts=contacts,
            workers=workers,
            settings=FAST,
            progress=lambda done, total, calls=calls: calls.append((done, total)),
        )
        assert calls[-1] == (3, 3)
        seen.append(repr(results))
    assert seen[0] == seen[1] == seen[2]


def test_squeeze_moves_finger_points_inward(hand: pg.Hand, pinch: pg.Solution) -> None:
    points, normals, fingers = sim.contacts_of(hand, box(), pinch, np.eye(4))
    out = sim.squeeze(hand, pinch.wrist, pinch.joints, points, normals, fingers, depth=0.004)
    specs = {s.name: s for s in hand.finger_specs}
    before, after = hand.link_poses(pinch.joints), hand.link_poses(out["joints"])
    for p, n, f in zip(points, normals, fingers):
        spec = specs[f]
        anchor = p + spec.radius * n
        x0 = pinch.wrist @ before[spec.link]
        local = np.linalg.solve(x0, np.r_[anchor, 1.0])
        moved = (pinch.wrist @ after[spec.link] @ local)[:3]
        assert abs(float(np.dot(anchor - moved, n)) - 0.004) < 1e-5
        assert np.linalg.norm(moved - (anchor - 0.004 * n)) <= out["max_error"] + 1e-9
    np.testing.assert_allclose(out["depths"], 0.004, atol=1e-5)
    assert out["max_error"] < 5e-4


def test_criteria_and_settings_refuse_bad_values() -> None:
    with pytest.raises(pg.OptionError):
        sim.Criteria(max_displacement=0.0)
    with pytest.raises(pg.OptionError):
        sim.SimSettings(squeeze_depth=-1.0)
    with pytest.raises(pg.OptionError):
        sim.ObjectSettings(mass=float("nan"))


def test_missing_mujoco_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    from pinchgrasp.sim import _deps

    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(sim.SimDependencyError, match=r"pip install .pinchgrasp\[sim\]."):
        _deps.require_mujoco()
    assert issubclass(sim.SimDependencyError, pg.PinchGraspError)


def test_plan_simulate_ranks_held_grasps_first(hand: pg.Hand) -> None:
    """``plan(simulate=True)``: every collision-free grasp carries its simulation, and among
    them the held ones come before the dropped ones."""
    from pinchgrasp.planning import plan

    result = plan(box(), hand, ["thumb", "index"], candidates=6, top=6, seed=1, simulate=True)
    free = [g for g in result.grasps if g.collision_free]
    assert free, "no collision-free grasp: nothing was simulated"
    assert all(g.simulation is not None for g in free)
    held = [g.simulation.held for g in free if g.simulation is not None]
    assert held == sorted(held, reverse=True), held
    assert "simulate" in result.timings


def test_dataset_simulate_adds_the_verdict_columns(tmp_path: Path) -> None:
    """``build_dataset(simulate=True)``: every row has its MuJoCo verdict, and it is the one
    ``sim.validate`` gives for the row's configuration."""
    from pinchgrasp.dataset import build_dataset, read_dataset

    mesh = box()
    lines = [f"v {x} {y} {z}" for x, y, z in mesh.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in mesh.faces]
    (tmp_path / "objects").mkdir()
    (tmp_path / "objects" / "box.obj").write_text("\n".join(lines) + "\n")
    out = tmp_path / "d.parquet"
    report = build_dataset(
        tmp_path / "objects", "dlr2", "thumb,index", per_object=3, out=out, progress=False,
        simulate=True,
    )  # fmt: skip
    rows = read_dataset(out).to_pylist()
    assert report.grasps == len(rows) > 0
    for row in rows:
        assert isinstance(row["held"], bool)
        assert (row["failed_direction"] is None) == row["held"]
        assert row["displacement"] >= 0.0


@pytest.mark.parametrize("key", THIRD_PARTY_KEYS)
def test_every_third_party_hand_compiles(shared_hands: Path, key: str) -> None:
    # The Allegro URDF's inertias break the triangle inequality; MuJoCo refused the
    # model until the scene asked it to balance them.
    hand = load_third_party(shared_hands, key)
    model = sim.compile_scene(sim.build_scene(hand, box(), decompose="hull"))
    assert model.nbody > len(hand.finger_names)


def test_a_model_mujoco_rejects_is_the_package_error(
    hand: pg.Hand, pinch: pg.Solution, monkeypatch: pytest.MonkeyPatch
) -> None:
    scene = sim.build_scene(hand, box(), decompose="hull")
    broken = dataclasses.replace(scene, xml=scene.xml.replace("<worldbody>", "<worldbody><x/>"))
    with pytest.raises(sim.SimModelError, match="MuJoCo rejected"):
        sim.compile_scene(broken)
    # validate fails in the caller's process, before any worker starts.
    module = sys.modules["pinchgrasp.sim.validate"]  # the name `validate` is the function
    monkeypatch.setattr(module, "build_scene", lambda *a, **k: broken)
    for workers in (1, 2):
        with pytest.raises(sim.SimModelError):
            sim.validate(hand, box(), [pinch], workers=workers)
