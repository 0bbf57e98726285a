"""The package's forward kinematics against an independent implementation (yourdfpy).

Every shipped and third-party hand, at random configurations within the joint limits: only
the independent DOFs are set, each side computes the mimic joints itself, and every link's
pose in the root frame must agree to 1e-9 (metres for positions, plain entries of the
rotation matrix). The only other outside reference is the tip positions at q = 0, where a
wrong axis sign, origin rpy or mimic offset does not show.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pinchgrasp as pg

from conftest import THIRD_PARTY_KEYS, load_third_party
from independent import IndependentKinematics

#: Random configurations per hand.
CONFIGURATIONS = 1000
#: Largest accepted difference of any pose entry (m for positions, unitless for rotations).
TOLERANCE = 1e-9


def random_dofs(hand: pg.Hand, rng: np.random.Generator) -> dict[str, float]:
    """Uniform values within each DOF's limits ([-pi, pi] for a continuous joint)."""
    out = {}
    for name in hand.dof_names:
        lower, upper = hand.joint_limits[name]
        lower, upper = max(lower, -np.pi), min(upper, np.pi)
        out[name] = float(rng.uniform(lower, upper))
    return out


def worst_difference(hand: pg.Hand, seed: int, count: int) -> tuple[float, str, dict]:
    """Largest pose-entry difference over ``count`` random configurations, where, and at what."""
    ref = IndependentKinematics.of(hand)
    assert sorted(ref.dof_names) == sorted(hand.dof_names)
    rng = np.random.default_rng(seed)
    worst: tuple[float, str, dict] = (0.0, "", {})
    for _ in range(count):
        dofs = random_dofs(hand, rng)
        ours = hand.link_poses(dofs)
        theirs = ref.link_poses(dofs)
        assert set(ours) == set(theirs), set(ours) ^ set(theirs)
        for link, pose in ours.items():
            diff = float(np.max(np.abs(pose - theirs[link])))
            if diff > worst[0]:
                worst = (diff, link, dofs)
    return worst


def check_hand(hand: pg.Hand, seed: int) -> None:
    diff, link, dofs = worst_difference(hand, seed, CONFIGURATIONS)
    assert diff <= TOLERANCE, (hand.name, link, diff, dofs)


def test_dlr_hand2_matches_yourdfpy(dlr: pg.Hand) -> None:
    check_hand(dlr, seed=0)


@pytest.mark.parametrize("key", THIRD_PARTY_KEYS)
def test_third_party_hand_matches_yourdfpy(shared_hands: Path, key: str) -> None:
    check_hand(load_third_party(shared_hands, key), seed=THIRD_PARTY_KEYS.index(key) + 1)


def test_mimic_joints_follow_their_sources_on_both_sides(shared_hands: Path) -> None:
    # The Ability hand's four <mimic> joints: neither side is told their values.
    hand = load_third_party(shared_hands, "ability")
    ref = IndependentKinematics.of(hand)
    assert len(ref.mimics) == 4
    assert not set(ref.mimics) & set(hand.dof_names)
    dofs = {name: 1.0 for name in hand.dof_names}
    moved = ref.link_poses(dofs)
    dofs_bent = dict(dofs)
    source = next(iter(ref.mimics.values()))[0]
    dofs_bent[source] = 0.5
    # Moving a source alone moves the mimic joint's child link on both sides.
    for poses in (hand.link_poses(dofs_bent), ref.link_poses(dofs_bent)):
        assert any(np.max(np.abs(poses[k] - moved[k])) > 1e-3 for k in moved)


def test_the_comparison_sees_a_wrong_axis_sign(dlr: pg.Hand) -> None:
    # A negated joint axis is the kind of error the q = 0 tip checks cannot see.
    text = dlr.urdf_text
    flipped = text.replace('<axis xyz="0 0 1"', '<axis xyz="0 0 -1"', 1)
    assert flipped != text
    ours = pg.Hand.from_urdf_string(flipped, dlr.finger_specs)
    rng = np.random.default_rng(0)
    dofs = random_dofs(dlr, rng)
    ref = IndependentKinematics.of(dlr).link_poses(dofs)
    wrong = ours.link_poses(dofs)
    assert max(float(np.max(np.abs(wrong[k] - ref[k]))) for k in ref) > 1e-3
