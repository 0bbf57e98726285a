"""Shared fixtures: the built-in hand, the third-party hands in the shared assets, and checks."""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import pinchgrasp as pg

from independent import IndependentKinematics

REPO = Path(__file__).resolve().parent.parent
DATA = REPO / "tests" / "data"


@dataclass(frozen=True)
class ThirdPartyHand:
    """A third-party URDF in the shared assets and its sidecar in tests/data/hands."""

    key: str
    urdf: str  # relative to <shared>/assets/hands
    sidecar: str  # file name in tests/data/hands


THIRD_PARTY = [
    ThirdPartyHand("allegro", "allegro_hand/urdf/allegro_hand_right.urdf", "allegro.hand.toml"),
    ThirdPartyHand("leap", "leap_hand/urdf/leap_hand_right.urdf", "leap.hand.toml"),
    ThirdPartyHand(
        "ability", "ability_hand/urdf/ability_hand_right_large.urdf", "ability.hand.toml"
    ),
    ThirdPartyHand("shadow", "shadow_hand/urdf/shadow_hand_right.urdf", "shadow.hand.toml"),
    ThirdPartyHand("barrett", "barrett_hand/urdf/bhand_model.urdf", "barrett.hand.toml"),
]
THIRD_PARTY_KEYS = [h.key for h in THIRD_PARTY]


def shared_dir() -> Path:
    """`PINCHGRASP_SHARED`, else `<repo>/../shared`."""
    env = os.environ.get("PINCHGRASP_SHARED")
    return Path(env) if env else REPO.parent / "shared"


def shared_required() -> bool:
    """True when `PINCHGRASP_REQUIRE_SHARED=1` (CI): missing shared assets fail, not skip."""
    return os.environ.get("PINCHGRASP_REQUIRE_SHARED", "") == "1"


def require_shared(path: Path, what: str) -> Path:
    """Return `path` if it exists; else skip the test, or fail it when `shared_required()`."""
    if path.exists():
        return path
    message = (
        f"{what} not found at {path} (set PINCHGRASP_SHARED to the folder holding assets/; "
        "CI provides it)"
    )
    if shared_required():
        pytest.fail(f"PINCHGRASP_REQUIRE_SHARED=1: {message}", pytrace=False)
    pytest.skip(message)


def pytest_sessionstart(session: pytest.Session) -> None:
    """With `PINCHGRASP_REQUIRE_SHARED=1`, stop before any test when the assets are absent.

    Tests that check for their own shared files (and skip without them) then cannot pass
    silently in CI either.
    """
    assets = shared_dir() / "assets"
    for folder in (assets / "hands", assets / "objects" / "ycb"):
        if shared_required() and not folder.is_dir():
            raise pytest.UsageError(f"PINCHGRASP_REQUIRE_SHARED=1 but {folder} is missing")


@pytest.fixture(scope="session")
def shared_hands() -> Path:
    """`<shared>/assets/hands`; skips the test when absent (fails with REQUIRE_SHARED)."""
    return require_shared(shared_dir() / "assets" / "hands", "shared hands")


@pytest.fixture(scope="session")
def dlr() -> pg.Hand:
    return pg.Hand.dlr_hand2()


def load_third_party(shared_hands: Path, key: str) -> pg.Hand:
    spec = next(h for h in THIRD_PARTY if h.key == key)
    return pg.Hand.from_urdf(shared_hands / spec.urdf, sidecar=DATA / "hands" / spec.sidecar)


# Independent numpy re-verification of a solution ---------------------------------------------

#: Slack on top of the solver's tolerances, for rounding between the two computations.
SLACK = 1e-7


def homogeneous(p: np.ndarray) -> np.ndarray:
    return np.append(np.asarray(p, dtype=float), 1.0)


def check_solution(
    hand: pg.Hand,
    sol: pg.Solution,
    points: np.ndarray,
    normals: np.ndarray,
    fingers: list[str],
    grasp: list[str],
    options: pg.SolveOptions | None = None,
) -> None:
    """Re-verify a feasible solution: positions, directions, pad side, limits, mimic joints.

    The link poses come from the independent kinematics (`independent.py`, yourdfpy) at the
    solution's independent joints; each mimic joint must equal its coupling.
    """
    assert sol.feasible, sol.reason
    assert sol.fingers == fingers
    figures = check_configuration(
        hand, sol.wrist, sol.joints, points, normals, fingers, grasp, options
    )
    for i, (name, (error, slide)) in enumerate(zip(fingers, figures)):
        if slide is not None:
            assert sol.slides[name] == pytest.approx(slide, abs=1e-6)
        assert sol.errors[i] == pytest.approx(error, abs=1e-7)


def check_configuration(
    hand: pg.Hand,
    wrist: np.ndarray,
    joints: Mapping[str, float],
    points: np.ndarray,
    normals: np.ndarray,
    fingers: list[str],
    grasp: list[str],
    options: pg.SolveOptions | None = None,
) -> list[tuple[float, float | None]]:
    """Re-verify a hand configuration against its contacts, from the independent kinematics.

    `wrist` is ``X_WH`` (4, 4), `joints` every movable joint (rad or m), `points` and
    `normals` (n, 3) in the world. Returns, per contact, the position error (m) and, for a
    pinch, the slide along the segment (m; None for precision).
    """
    opts = options or pg.SolveOptions()
    wrist = np.asarray(wrist, dtype=float)
    assert wrist.shape == (4, 4)
    np.testing.assert_allclose(wrist[:3, :3].T @ wrist[:3, :3], np.eye(3), atol=1e-9)
    np.testing.assert_array_equal(wrist[3], [0.0, 0.0, 0.0, 1.0])
    kinematics = IndependentKinematics.of(hand)
    poses = kinematics.link_poses(joints)
    for joint, (source, multiplier, offset) in kinematics.mimics.items():
        expect = multiplier * joints[source] + offset
        assert abs(joints[joint] - expect) <= 1e-9, (joint, joints[joint], expect)
    specs = {s.name: s for s in hand.finger_specs}
    out: list[tuple[float, float | None]] = []
    for i, (name, kind) in enumerate(zip(fingers, grasp)):
        spec = specs[name]
        x_wl = wrist @ poses[spec.link]
        start = (x_wl @ homogeneous(spec.segment[0]))[:3]
        end = (x_wl @ homogeneous(spec.segment[1]))[:3]
        length = np.linalg.norm(end - start)
        axis = (end - start) / length
        axis_l = np.subtract(spec.segment[1], spec.segment[0]) / length
        pad_l = np.asarray(spec.pad) - axis_l * (axis_l @ np.asarray(spec.pad))
        pad = x_wl[:3, :3] @ (pad_l / np.linalg.norm(pad_l))
        n = np.asarray(normals[i], dtype=float)
        n = n / np.linalg.norm(n)
        target = np.asarray(points[i], dtype=float) + spec.radius * n
        slide: float | None = None
        if kind == "pinch":
            slide = float(np.clip((target - start) @ axis, 0.0, length))
            error = float(np.linalg.norm(start + slide * axis - target))
            assert abs(axis @ n) <= opts.orientation_tolerance + SLACK, (i, axis @ n)
            assert pad @ n < opts.pad_max_dot, (i, pad @ n)
        else:
            error = float(np.linalg.norm(end - target))
            assert axis @ n <= opts.precision_max_axis_dot + SLACK, (i, axis @ n)
        assert error <= opts.position_tolerance + SLACK, (i, error)
        out.append((error, slide))
    limits = hand.joint_limits
    assert set(joints) == set(hand.joint_names)
    for joint, value in joints.items():
        lower, upper = limits[joint]
        assert lower - 1e-9 <= value <= upper + 1e-9, (joint, value, lower, upper)
    return out


def solve_generated(hand: pg.Hand, problem: dict, seed: int, **kwargs: object) -> pg.Solution:
    """Solve a problem dict of `pg.generate_problem` with its fingers and grasp types."""
    return pg.solve(
        hand,
        problem["points"],
        problem["normals"],
        fingers=problem["fingers"],
        grasp=problem["grasp"],
        seed=seed,
        **kwargs,  # type: ignore[arg-type]
    )
