"""MJCF hands read with MuJoCo's compiler: kinematics equal MuJoCo's, couplings, solves."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import pinchgrasp as pg
from pinchgrasp import mjcf

mujoco = pytest.importorskip("mujoco")

MJCF_HANDS = ["allegro_hand/mjcf/right_hand.xml", "shadow_hand/mjcf/right_hand.xml"]
N_CONFIGURATIONS = 20
N_PROBLEMS = 200
MIN_VERIFIED = 0.995

#: Two hinges in one body placed off its origin, a slide, a linear joint coupling, a capsule,
#: an ellipsoid and a rotated body: the cases the Menagerie hands do not exercise.
SYNTHETIC = """
<mujoco model="synthetic">
  <compiler angle="degree"/>
  <worldbody>
    <body name="palm" pos="0.1 0 0" euler="10 20 30">
      <geom type="box" size="0.03 0.03 0.01"/>
      <body name="knuckle" pos="0 0.02 0.01" quat="0.9 0.1 0.3 0.2">
        <joint name="spread" axis="1 0 0" range="-20 20" pos="0 0 0.004"/>
        <joint name="flex" axis="0 1 0" range="-10 90" pos="0.001 0 0.002"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.008"/>
        <body name="distal" pos="0 0 0.045">
          <joint name="distal_flex" axis="0 1 0" range="-10 90"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.025" size="0.007"/>
        </body>
      </body>
      <body name="thumb_base" pos="0 -0.03 0">
        <joint name="thumb_slide" type="slide" axis="0 0 1" range="-0.01 0.01"/>
        <geom type="ellipsoid" size="0.01 0.012 0.008"/>
        <body name="thumb_distal" pos="0 0 0.02">
          <joint name="thumb_flex" axis="1 0 0" range="-80 10"/>
          <geom type="cylinder" size="0.008 0.015" pos="0 0 0.015"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint joint1="distal_flex" joint2="flex" polycoef="0.05 0.7 0 0 0"/>
  </equality>
</mujoco>
"""


def fk_error(path: Path, hand: pg.Hand, seed: int) -> float:
    """Largest entry of X_HB(hand) - X_HB(MuJoCo) over bodies and random configurations.

    The hand frame H is the one body under MuJoCo's world body; joints coupled by a joint
    equality get MuJoCo's value ``c0 + c1 q2`` from the drawn value of their source.
    """
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(seed)
    limits = hand.joint_limits
    tops = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    assert len(tops) == 1
    worst = 0.0
    for _ in range(N_CONFIGURATIONS):
        dofs = {n: rng.uniform(*limits[n]) for n in hand.dof_names}
        for name, value in dofs.items():
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = value
        for e in range(model.neq):
            c = model.eq_data[e]
            source = data.qpos[model.jnt_qposadr[model.eq_obj2id[e]]]
            data.qpos[model.jnt_qposadr[model.eq_obj1id[e]]] = c[0] + c[1] * source
        mujoco.mj_kinematics(model, data)
        poses = hand.link_poses(dofs)
        root = _pose(data, tops[0])
        for b in range(1, model.nbody):
            x_hb = np.linalg.inv(root) @ _pose(data, b)
            worst = max(worst, float(np.abs(x_hb - poses[model.body(b).name]).max()))
    return worst


def _pose(data: object, body: int) -> np.ndarray:
    x = np.eye(4)
    x[:3, :3] = data.xmat[body].reshape(3, 3)  # type: ignore[attr-defined]
    x[:3, 3] = data.xpos[body]  # type: ignore[attr-defined]
    return x


def load_quietly(path: Path) -> pg.Hand:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mjcf.MjcfCouplingWarning)
        return pg.Hand.from_mjcf(path)


@pytest.fixture()
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("PINCHGRASP_CACHE", str(tmp_path / "cache"))
    return tmp_path / "cache"


@pytest.mark.parametrize("rel", MJCF_HANDS)
def test_kinematics_equal_mujoco(shared_hands: Path, rel: str, cache: Path) -> None:
    hand = load_quietly(shared_hands / rel)
    model = mujoco.MjModel.from_xml_path(str(shared_hands / rel))
    assert sorted(hand.dof_names) == sorted(model.joint(j).name for j in range(model.njnt))
    assert fk_error(shared_hands / rel, hand, seed=1) <= 1e-9


@pytest.mark.parametrize("rel", MJCF_HANDS)
def test_mjcf_solves_verify(shared_hands: Path, rel: str, cache: Path) -> None:
    hand = load_quietly(shared_hands / rel)
    fingers = hand.finger_names
    assert "thumb" in fingers and "index" in fingers
    problems = [pg.generate_problem(hand, fingers, "pinch", seed=s) for s in range(N_PROBLEMS)]
    sols = pg.solve_batch(
        hand,
        [p["points"] for p in problems],
        [p["normals"] for p in problems],
        fingers=fingers,
        grasp="pinch",
        threads=1,
    )
    verified = sum(s.reason == "verified" for s in sols)
    assert verified >= MIN_VERIFIED * N_PROBLEMS, f"{rel}: {verified}/{N_PROBLEMS}"


def test_mjcf_meshes_become_collision_hulls(shared_hands: Path, cache: Path) -> None:
    hand = load_quietly(shared_hands / MJCF_HANDS[1])
    kinds = {s["kind"] for s in hand.link_shapes() if s["link"] == "rh_ffdistal"}
    assert kinds == {"convex"}
    assert hand.collision_notes == []


def test_shadow_tendons_are_warned(shared_hands: Path, cache: Path) -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        hand = pg.Hand.from_mjcf(shared_hands / MJCF_HANDS[1])
    messages = [str(w.message) for w in caught if w.category is mjcf.MjcfCouplingWarning]
    assert len(messages) == 4
    assert "tendon 'rh_FFJ0' (1 * rh_FFJ2 + 1 * rh_FFJ1)" in messages[0]
    assert all("independent DOF" in m for m in messages)
    assert hand.n_dofs == 24  # the tendons leave J1 and J2 independent


def test_synthetic_couplings_and_frames(tmp_path: Path, cache: Path) -> None:
    path = tmp_path / "synthetic.xml"
    path.write_text(SYNTHETIC)
    hand = pg.Hand.from_mjcf(path, tips=["distal", "thumb_distal"])
    assert "distal_flex" in hand.joint_names and "distal_flex" not in hand.dof_names
    assert hand.n_dofs == 4
    assert fk_error(path, hand, seed=2) <= 1e-9
    assert hand.finger_names == ["finger0", "thumb"]


def test_nonlinear_coupling_is_an_error(tmp_path: Path, cache: Path) -> None:
    path = tmp_path / "poly.xml"
    path.write_text(SYNTHETIC.replace("0.05 0.7 0 0 0", "0 0.7 0.1 0 0"))
    with pytest.raises(mjcf.MjcfError, match="polynomial"):
        pg.Hand.from_mjcf(path)
    assert issubclass(mjcf.MjcfError, pg.PinchGraspError)


def test_missing_mujoco_names_the_extra(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, cache: Path
) -> None:
    path = tmp_path / "synthetic.xml"
    path.write_text(SYNTHETIC)
    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(pg.MissingDependencyError, match=r"pinchgrasp\[mjcf\]"):
        pg.Hand.from_mjcf(path)
