"""Hands: the built-in DLR Hand II, the five third-party URDFs, forward kinematics."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

import pinchgrasp as pg

from conftest import DATA, THIRD_PARTY, ThirdPartyHand, load_third_party

DLR_FINGERS = ["thumb", "index", "middle", "ring"]
DLR_PARTS = ["abduction", "proximal_flexion", "medial_flexion", "distal_flexion"]

# Tip-frame positions at q = 0 in the root frame (m), from shared/assets/README.md (yourdfpy).
TIPS_AT_ZERO = {
    "allegro": {
        "link_3.0_tip": (0, 0.0564, 0.1454),
        "link_7.0_tip": (0, 0, 0.1482),
        "link_11.0_tip": (0, -0.0564, 0.1454),
        "link_15.0_tip": (-0.0132, 0.1797, -0.0871),
    },
    "leap": {
        "index_tip_head": (0.0195, 0.0456, 0.2282),
        "middle_tip_head": (0.0195, 0.0002, 0.2281),
        "ring_tip_head": (0.0195, -0.0452, 0.2281),
        "thumb_tip_head": (0.0219, 0.1747, 0.0157),
    },
    "ability": {
        "index_anchor": (-0.0299, -0.0088, 0.1667),
        "middle_anchor": (-0.0071, -0.0118, 0.1697),
        "ring_anchor": (0.0156, -0.0098, 0.1676),
        "pinky_anchor": (0.0337, -0.0068, 0.1616),
        "thumb_anchor": (-0.1012, 0.0024, 0.0793),
    },
    "shadow": {
        "fftip": (0.01, 0.033, 0.438),
        "mftip": (0.01, 0.011, 0.442),
        "rftip": (0.01, -0.011, 0.438),
        "lftip": (0.01, -0.033, 0.4296),
        "thtip": (0.0186, 0.1029, 0.345),
    },
    "barrett": {
        "finger_1_dist_link": (0.025, 0.1199, 0.0784),
        "finger_2_dist_link": (-0.025, 0.1199, 0.0788),
        "finger_3_dist_link": (0, -0.1199, 0.0784),
    },
}

# (fingers, movable joints, DOF) of each third-party hand with its test sidecar.
COUNTS = {
    "allegro": (4, 16, 16),
    "leap": (4, 16, 16),
    "ability": (5, 10, 6),
    "shadow": (5, 24, 24),
    "barrett": (3, 8, 8),
}


def test_dlr_names_and_counts(dlr: pg.Hand) -> None:
    assert dlr.name == "dlr_hand2"
    assert dlr.finger_names == DLR_FINGERS
    assert len(dlr.joint_names) == 16
    assert dlr.n_dofs == 12
    assert len(dlr.dof_names) == 12
    assert set(dlr.joint_names) == {f"{f}_{p}" for f in DLR_FINGERS for p in DLR_PARTS}
    mimic = set(dlr.joint_names) - set(dlr.dof_names)
    assert mimic == {f"{f}_distal_flexion" for f in DLR_FINGERS}
    assert dlr.urdf_path is None
    assert [s.name for s in dlr.finger_specs] == DLR_FINGERS
    assert "dlr_hand2" in repr(dlr)


def test_dlr_limits_and_mid_configuration(dlr: pg.Hand) -> None:
    limits = dlr.joint_limits
    assert list(limits) == dlr.joint_names
    for lower, upper in limits.values():
        assert math.isfinite(lower) and math.isfinite(upper) and lower < upper
    mid = dlr.mid_configuration()
    assert mid.shape == (12,) and mid.dtype == np.float64
    for name, value in zip(dlr.dof_names, mid):
        lower, upper = limits[name]
        assert value == pytest.approx(0.5 * (lower + upper))


def test_dlr_finger_spec_matches_sidecar(dlr: pg.Hand) -> None:
    thumb = dlr.finger_specs[0]
    assert thumb == pg.FingerSpec(
        "thumb", "thumb_distal", ((0, 0, 0), (0.029, 0, 0)), (0, 0, 1), 0.014
    )
    assert thumb.segment == ((0.0, 0.0, 0.0), (0.029, 0.0, 0.0))
    assert thumb.pad == (0.0, 0.0, 1.0)
    assert thumb.radius == 0.014
    assert thumb != dlr.finger_specs[1]
    assert "thumb_distal" in repr(thumb)


def test_builtin_by_name(dlr: pg.Hand) -> None:
    assert "dlr2" in pg.Hand.builtin_names()
    assert pg.Hand.builtin("dlr2").joint_names == dlr.joint_names
    with pytest.raises(pg.UnknownNameError, match="dlr2"):
        pg.Hand.builtin("no_such_hand")


def test_link_poses_default_is_mid_configuration(dlr: pg.Hand) -> None:
    mid = dict(zip(dlr.dof_names, dlr.mid_configuration()))
    default = dlr.link_poses()
    explicit = dlr.link_poses(mid)
    assert default.keys() == explicit.keys()
    for link, pose in default.items():
        assert pose.shape == (4, 4) and pose.flags.c_contiguous
        np.testing.assert_array_equal(pose, explicit[link])


def test_link_poses_mimic_joint_sets_its_dof(dlr: pg.Hand) -> None:
    # The DLR distal joint follows the medial one 1:1: giving either moves both.
    by_mimic = dlr.link_poses({"index_distal_flexion": 0.7})
    by_dof = dlr.link_poses({"index_medial_flexion": 0.7})
    np.testing.assert_allclose(by_mimic["index_distal"], by_dof["index_distal"], atol=1e-12)
    mid = dlr.link_poses()
    assert not np.allclose(by_dof["index_distal"], mid["index_distal"])
    with pytest.raises(pg.JointValueError, match="index_distal_flexion"):
        dlr.link_poses({"index_medial_flexion": 0.7, "index_distal_flexion": 0.2})
    with pytest.raises(pg.UnknownNameError, match="nope"):
        dlr.link_poses({"nope": 0.0})
    with pytest.raises(pg.NonFiniteError):
        dlr.link_poses({"index_medial_flexion": math.nan})


def test_load_via_sidecar_beside_urdf(tmp_path: Path) -> None:
    urdf = tmp_path / "one.urdf"
    urdf.write_text(ONE_FINGER_URDF)
    # Without a sidecar the specs are inferred; this URDF has no geometry to infer from.
    with pytest.raises(pg.FingerSpecError, match="no usable collision geometry"):
        pg.Hand.from_urdf(urdf)
    (tmp_path / "one.hand.toml").write_text(ONE_FINGER_SIDECAR)
    hand = pg.Hand.from_urdf(urdf)
    assert hand.finger_names == ["f"]
    assert hand.urdf_path == str(urdf)
    by_str = pg.Hand.from_urdf(str(urdf))
    assert by_str.joint_names == ["j"]
    spec = pg.FingerSpec(
        name="g", link="tip", segment=((0, 0, 0), (0, 0, 0.02)), pad=(1, 0, 0), radius=0.005
    )
    explicit = pg.Hand.from_urdf(urdf, [spec])
    assert explicit.finger_names == ["g"] and explicit.finger_specs == [spec]
    assert pg.Hand.from_urdf_string(ONE_FINGER_URDF, [spec]).urdf_path is None
    via_sidecar = pg.Hand.from_sidecar(tmp_path / "one.hand.toml", urdf=urdf)
    assert via_sidecar.finger_specs == hand.finger_specs
    (tmp_path / "keyed.hand.toml").write_text('urdf = "one.urdf"\n' + ONE_FINGER_SIDECAR)
    assert pg.Hand.from_sidecar(os.fspath(tmp_path / "keyed.hand.toml")).finger_names == ["f"]


@pytest.mark.parametrize("spec", THIRD_PARTY, ids=lambda s: s.key)
def test_third_party_hand_loads(shared_hands: Path, spec: ThirdPartyHand) -> None:
    key = spec.key
    hand = load_third_party(shared_hands, key)
    n_fingers, n_joints, n_dofs = COUNTS[key]
    assert len(hand.finger_names) == n_fingers
    assert len(hand.joint_names) == n_joints
    assert hand.n_dofs == n_dofs
    assert hand.urdf_path is not None and hand.urdf_path.endswith(".urdf")
    poses = hand.link_poses()
    for spec_f in hand.finger_specs:
        assert spec_f.link in poses
    for link, pose in poses.items():
        assert np.all(np.isfinite(pose)), link
        np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-9)
    # The same hand through from_sidecar.
    other = pg.Hand.from_sidecar(DATA / "hands" / spec.sidecar, urdf=shared_hands / spec.urdf)
    assert other.joint_names == hand.joint_names


def test_ability_mimic_joints(shared_hands: Path) -> None:
    hand = load_third_party(shared_hands, "ability")
    assert set(hand.joint_names) - set(hand.dof_names) == {
        f"{f}_q2" for f in ("index", "middle", "ring", "pinky")
    }
    a = hand.link_poses({"index_q1": 0.5})
    b = hand.link_poses({"index_q2": 0.5 * 1.05851325})
    np.testing.assert_allclose(a["index_anchor"], b["index_anchor"], atol=1e-12)


@pytest.mark.parametrize("key", sorted(TIPS_AT_ZERO))
def test_fk_regression_tips_at_zero(shared_hands: Path, key: str) -> None:
    hand = load_third_party(shared_hands, key)
    poses = hand.link_poses({name: 0.0 for name in hand.joint_names})
    for link, expected in TIPS_AT_ZERO[key].items():
        np.testing.assert_allclose(poses[link][:3, 3], expected, atol=1e-4, err_msg=link)


def test_shadow_root_is_world(shared_hands: Path) -> None:
    hand = load_third_party(shared_hands, "shadow")
    np.testing.assert_array_equal(hand.link_poses()["world"], np.eye(4))


ONE_FINGER_URDF = """<robot name="one">
  <link name="palm"/><link name="tip"/>
  <joint name="j" type="revolute"><parent link="palm"/><child link="tip"/>
    <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""

ONE_FINGER_SIDECAR = """[[finger]]
name = "f"
link = "tip"
segment_start = [0.0, 0.0, 0.0]
segment_end = [0.0, 0.0, 0.03]
pad = [1.0, 0.0, 0.0]
radius = 0.01
"""


def test_builtin_hand_exposes_its_urdf_text(dlr: pg.Hand) -> None:
    assert dlr.urdf_path is None
    text = dlr.urdf_text
    assert text.lstrip().startswith("<?xml") and "index_distal_flexion" in text
    spec_list = list(dlr.finger_specs)
    again = pg.Hand.from_urdf_string(text, spec_list)
    assert again.joint_names == dlr.joint_names
    np.testing.assert_array_equal(
        again.link_poses()["index_distal"], dlr.link_poses()["index_distal"]
    )
