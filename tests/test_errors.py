"""Every kind of bad input raises its own subclass of PinchGraspError (and ValueError)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pinchgrasp as pg

SPEC = pg.FingerSpec("f", "tip", ((0, 0, 0), (0, 0, 0.03)), (1, 0, 0), 0.01)


def urdf(body: str) -> str:
    return f'<robot name="r">{body}</robot>'


def joint(
    name: str, parent: str, child: str, extra: str = "", lower: float = -1.0, upper: float = 1.0
) -> str:
    return (
        f'<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>'
        f'<axis xyz="0 1 0"/><limit lower="{lower}" upper="{upper}" effort="1" velocity="1"/>'
        f"{extra}</joint>"
    )


GOOD = urdf('<link name="palm"/><link name="tip"/>' + joint("j", "palm", "tip"))


def raises(exc: type[pg.PinchGraspError], match: str | None = None) -> pytest.RaisesContext:  # type: ignore[type-arg]
    assert issubclass(exc, pg.PinchGraspError) and issubclass(exc, ValueError)
    return pytest.raises(exc, match=match)


@pytest.fixture(scope="module")
def problem(dlr: pg.Hand) -> dict:
    return pg.generate_problem(dlr, ["thumb", "index"], seed=0)


def solve(dlr: pg.Hand, problem: dict, **kw: object) -> pg.Solution:
    args = {
        "points": problem["points"],
        "normals": problem["normals"],
        "fingers": ["thumb", "index"],
    }
    args.update(kw)
    return pg.solve(dlr, **args)  # type: ignore[arg-type]


def test_hierarchy() -> None:
    subclasses = [
        pg.UrdfError,
        pg.HandTreeError,
        pg.JointLimitsError,
        pg.MimicError,
        pg.FingerSpecError,
        pg.SidecarError,
        pg.ShapeError,
        pg.NonFiniteError,
        pg.NormalError,
        pg.UnknownNameError,
        pg.RepeatedFingerError,
        pg.OptionError,
        pg.HandFileError,
        pg.TransformError,
        pg.JointValueError,
        pg.CancelledError,
        pg.InternalError,
    ]
    assert issubclass(pg.PinchGraspError, ValueError)
    for exc in subclasses:
        assert issubclass(exc, pg.PinchGraspError), exc
        assert exc.__doc__, exc
    assert len(set(subclasses)) == 17


def test_good_urdf_builds() -> None:
    # The fixture URDF itself is fine: every failure below comes from the one change made.
    assert pg.Hand.from_urdf_string(GOOD, [SPEC]).joint_names == ["j"]


# Contacts ------------------------------------------------------------------------------------


def test_nan_in_points(dlr: pg.Hand, problem: dict) -> None:
    points = problem["points"].copy()
    points[1, 2] = math.nan
    with raises(pg.NonFiniteError, "points"):
        solve(dlr, problem, points=points)


def test_inf_in_normals(dlr: pg.Hand, problem: dict) -> None:
    normals = problem["normals"].copy()
    normals[0, 0] = math.inf
    with raises(pg.NonFiniteError, "normals"):
        solve(dlr, problem, normals=normals)


def test_zero_normal(dlr: pg.Hand, problem: dict) -> None:
    normals = problem["normals"].copy()
    normals[1] = 0.0
    with raises(pg.NormalError, "contact 1"):
        solve(dlr, problem, normals=normals)


def test_points_with_two_columns(dlr: pg.Hand, problem: dict) -> None:
    with raises(pg.ShapeError, r"points.*\(2, 2\)"):
        solve(dlr, problem, points=problem["points"][:, :2])


def test_points_one_dimensional(dlr: pg.Hand, problem: dict) -> None:
    with raises(pg.ShapeError, r"\(3,\)"):
        solve(dlr, problem, points=[0.0, 0.0, 0.0])


def test_points_not_numbers(dlr: pg.Hand, problem: dict) -> None:
    with raises(pg.ShapeError, "points"):
        solve(dlr, problem, points=[["a", "b", "c"], ["d", "e", "f"]])


def test_mismatched_n(dlr: pg.Hand, problem: dict) -> None:
    with raises(pg.ShapeError, "normals"):
        solve(dlr, problem, normals=problem["normals"][:1])
    with raises(pg.ShapeError, "fingers"):
        solve(dlr, problem, fingers=["thumb"])


def test_fingers_none_needs_one_contact_per_finger(dlr: pg.Hand, problem: dict) -> None:
    with raises(pg.ShapeError, "fingers=None"):
        solve(dlr, problem, fingers=None)


def test_unknown_finger(dlr: pg.Hand, problem: dict) -> None:
    with raises(pg.UnknownNameError, "pinky"):
        solve(dlr, problem, fingers=["thumb", "pinky"])


def test_repeated_finger(dlr: pg.Hand, problem: dict) -> None:
    with raises(pg.RepeatedFingerError, "index"):
        solve(dlr, problem, fingers=["index", "index"])


def test_unknown_grasp_type(dlr: pg.Hand, problem: dict) -> None:
    with raises(pg.UnknownNameError, "power"):
        solve(dlr, problem, grasp="power")
    with raises(pg.UnknownNameError, "power"):
        solve(dlr, problem, grasp=["pinch", "power"])
    with raises(pg.ShapeError, "grasp"):
        solve(dlr, problem, grasp=["pinch", "pinch", "pinch"])


def test_initial_errors(dlr: pg.Hand, problem: dict) -> None:
    with raises(pg.UnknownNameError, "no_joint"):
        solve(dlr, problem, initial={"joints": {"no_joint": 0.1}})
    with raises(pg.UnknownNameError, "wirst"):
        solve(dlr, problem, initial={"wirst": np.eye(4)})
    with raises(pg.OptionError, "initial"):
        solve(dlr, problem, initial=42)
    with raises(pg.NonFiniteError):
        solve(dlr, problem, initial={"joints": {"index_abduction": math.inf}})


# Wrist transforms ----------------------------------------------------------------------------


def test_fixed_wrist_not_rigid(dlr: pg.Hand, problem: dict) -> None:
    scaled = np.diag([2.0, 1.0, 1.0, 1.0])
    with raises(pg.TransformError, "rigid"):
        solve(dlr, problem, fixed_wrist=scaled)
    mirrored = np.diag([-1.0, 1.0, 1.0, 1.0])
    with raises(pg.TransformError, "determinant"):
        solve(dlr, problem, fixed_wrist=mirrored)
    bad_row = np.eye(4)
    bad_row[3, 0] = 0.1
    with raises(pg.TransformError, "last row"):
        solve(dlr, problem, fixed_wrist=bad_row)
    with raises(pg.ShapeError, r"\(3, 3\)"):
        solve(dlr, problem, fixed_wrist=np.eye(3))
    nan = np.eye(4)
    nan[0, 3] = math.nan
    with raises(pg.NonFiniteError, "fixed_wrist"):
        solve(dlr, problem, fixed_wrist=nan)


def test_initial_wrist_not_rigid(dlr: pg.Hand, problem: dict) -> None:
    with raises(pg.TransformError, "initial wrist"):
        solve(dlr, problem, initial={"wrist": np.diag([1.0, 1.0, 1.1, 1.0])})


# Options -------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"position_tolerance": -1e-3}, "position_tolerance"),
        ({"orientation_tolerance": 0.0}, "orientation_tolerance"),
        ({"penalty_growth": 0.5}, "penalty_growth"),
        ({"pad_max_dot": 2.0}, "pad_max_dot"),
        ({"max_iterations": 0}, "max_iterations"),
        ({"lambda_initial": math.nan}, "lambda_initial"),
        ({"time_budget": -1.0}, "time_budget"),
    ],
)
def test_bad_options(kwargs: dict, name: str) -> None:
    with raises(pg.OptionError, name):
        pg.SolveOptions(**kwargs)


# Hand construction ---------------------------------------------------------------------------


def test_malformed_urdf_text() -> None:
    with raises(pg.UrdfError):
        pg.Hand.from_urdf_string("<robot name='r'><link name='a'>", [SPEC])
    with raises(pg.UrdfError):
        pg.Hand.from_urdf_string("<not_a_robot/>", [SPEC])


def test_joint_names_missing_child() -> None:
    text = urdf(
        '<link name="palm"/><link name="tip"/>'
        + joint("j", "palm", "tip")
        + joint("k", "tip", "ghost")
    )
    with raises(pg.HandTreeError, "ghost"):
        pg.Hand.from_urdf_string(text, [SPEC])


def test_cycle() -> None:
    text = urdf(
        '<link name="palm"/><link name="a"/><link name="tip"/>'
        + joint("j", "palm", "tip")
        + joint("k", "a", "a")
    )
    with raises(pg.HandTreeError):
        pg.Hand.from_urdf_string(text, [SPEC])
    loop = urdf(
        '<link name="palm"/><link name="a"/><link name="b"/><link name="tip"/>'
        + joint("j", "palm", "tip")
        + joint("k", "a", "b")
        + joint("l", "b", "a")
    )
    with raises(pg.HandTreeError):
        pg.Hand.from_urdf_string(loop, [SPEC])


def test_mimic_naming_missing_joint() -> None:
    text = urdf(
        '<link name="palm"/><link name="mid"/><link name="tip"/>'
        + joint("j", "palm", "mid")
        + joint("k", "mid", "tip", '<mimic joint="nobody" multiplier="1"/>')
    )
    with raises(pg.MimicError, "nobody"):
        pg.Hand.from_urdf_string(text, [SPEC])


def test_limits_lower_above_upper() -> None:
    text = urdf(
        '<link name="palm"/><link name="tip"/>' + joint("j", "palm", "tip", lower=1.0, upper=-1.0)
    )
    with raises(pg.JointLimitsError, "'j'"):
        pg.Hand.from_urdf_string(text, [SPEC])


def test_finger_spec_missing_link() -> None:
    spec = pg.FingerSpec("f", "no_link", ((0, 0, 0), (0, 0, 0.03)), (1, 0, 0), 0.01)
    with raises(pg.FingerSpecError, "no_link"):
        pg.Hand.from_urdf_string(GOOD, [spec])


def test_zero_length_segment() -> None:
    spec = pg.FingerSpec(
        "f", "tip", segment=((0, 0, 0.01), (0, 0, 0.01)), pad=(1, 0, 0), radius=0.01
    )
    with raises(pg.FingerSpecError, "segment"):
        pg.Hand.from_urdf_string(GOOD, [spec])


def test_bad_sidecar_keys(tmp_path: Path) -> None:
    (tmp_path / "h.urdf").write_text(GOOD)
    sidecar = tmp_path / "h.hand.toml"
    sidecar.write_text(
        '[[finger]]\nname = "f"\nlink = "tip"\nsegment_start = [0, 0, 0]\n'
        "segment_end = [0, 0, 0.03]\npad = [1, 0, 0]\nradios = 0.01\n"
    )
    with raises(pg.SidecarError, "radios"):
        pg.Hand.from_sidecar(sidecar, urdf=tmp_path / "h.urdf")
    with raises(pg.SidecarError):
        pg.Hand.from_urdf(tmp_path / "h.urdf")


def test_missing_files(tmp_path: Path) -> None:
    with raises(pg.HandFileError, "missing.urdf"):
        pg.Hand.from_urdf(tmp_path / "missing.urdf", [SPEC])
    with raises(pg.HandFileError, "missing.hand.toml"):
        pg.Hand.from_sidecar(tmp_path / "missing.hand.toml")
    with raises(pg.HandFileError, "missing2.urdf"):
        pg.Hand.from_urdf(tmp_path / "missing2.urdf")


def test_generate_problem_errors(dlr: pg.Hand) -> None:
    with raises(pg.UnknownNameError, "pinky"):
        pg.generate_problem(dlr, ["pinky"])
    with raises(pg.RepeatedFingerError):
        pg.generate_problem(dlr, ["thumb", "thumb"])
    with raises(pg.ShapeError, "at least 2"):
        pg.generate_problem(dlr, ["thumb"], reachable=False)


# Fuzzing the array checks --------------------------------------------------------------------


@settings(max_examples=60, deadline=None)
@given(
    rows=st.integers(min_value=0, max_value=4),
    cols=st.integers(min_value=0, max_value=5),
    extra_dim=st.booleans(),
)
def test_fuzz_point_shapes(dlr: pg.Hand, rows: int, cols: int, extra_dim: bool) -> None:
    shape = (rows, cols, 1) if extra_dim else (rows, cols)
    points = np.zeros(shape)
    normals = np.tile([0.0, 0.0, 1.0], (max(rows, 1), 1))
    try:
        pg.solve(
            dlr,
            points,
            normals[:rows],
            fingers=dlr.finger_names[:rows],
            options=pg.SolveOptions(max_restarts=0, max_iterations=3),
        )
    except pg.ShapeError:
        assert extra_dim or cols != 3 or rows == 0
    else:
        assert not extra_dim and cols == 3 and rows >= 1
