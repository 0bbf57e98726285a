"""Finger specs inferred from the URDF tree and collision geometry (no sidecar)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import pinchgrasp as pg

from conftest import DATA, THIRD_PARTY, ThirdPartyHand

#: Tolerances against the hand-written sidecars (issue 27).
END_TOLERANCE = 5e-3  # m
PAD_TOLERANCE = 20.0  # degrees
RADIUS_TOLERANCE = 3e-3  # m
#: Problems per hand for the verified share, and the share required.
N_PROBLEMS = 200
MIN_VERIFIED = 0.995


def pad_of(spec: pg.FingerSpec) -> np.ndarray:
    """The unit pad direction perpendicular to the segment (link frame)."""
    axis = np.subtract(spec.segment[1], spec.segment[0])
    axis /= np.linalg.norm(axis)
    pad = np.asarray(spec.pad) - axis * (axis @ np.asarray(spec.pad))
    return pad / np.linalg.norm(pad)


def inferred(shared_hands: Path, spec: ThirdPartyHand) -> pg.Hand:
    return pg.Hand.from_urdf(shared_hands / spec.urdf)


@pytest.mark.parametrize("spec", THIRD_PARTY, ids=[h.key for h in THIRD_PARTY])
def test_inferred_specs_match_sidecar(shared_hands: Path, spec: ThirdPartyHand) -> None:
    written = pg.Hand.from_urdf(shared_hands / spec.urdf, sidecar=DATA / "hands" / spec.sidecar)
    found = {s.link: s for s in inferred(shared_hands, spec).finger_specs}
    assert set(found) == {s.link for s in written.finger_specs}
    for ref in written.finger_specs:
        got = found[ref.link]
        end_error = np.linalg.norm(np.subtract(got.segment[1], ref.segment[1]))
        assert end_error <= END_TOLERANCE, (ref.name, end_error)
        angle = np.degrees(np.arccos(np.clip(pad_of(got) @ pad_of(ref), -1.0, 1.0)))
        assert angle <= PAD_TOLERANCE, (ref.name, angle)
        assert abs(got.radius - ref.radius) <= RADIUS_TOLERANCE, (ref.name, got.radius)


def test_finger_names_from_link_names(shared_hands: Path) -> None:
    by_key = {h.key: h for h in THIRD_PARTY}
    shadow = inferred(shared_hands, by_key["shadow"])
    assert shadow.finger_names == ["index", "middle", "ring", "little", "thumb"]
    ability = inferred(shared_hands, by_key["ability"])
    assert ability.finger_names == ["index", "middle", "ring", "pinky", "thumb"]
    # Allegro's links are numbered: no names to read.
    assert inferred(shared_hands, by_key["allegro"]).finger_names == [
        "finger0",
        "finger1",
        "finger2",
        "finger3",
    ]


@pytest.mark.parametrize("spec", THIRD_PARTY, ids=[h.key for h in THIRD_PARTY])
def test_inferred_specs_solve(shared_hands: Path, spec: ThirdPartyHand) -> None:
    hand = inferred(shared_hands, spec)
    fingers = hand.finger_names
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
    assert verified >= MIN_VERIFIED * N_PROBLEMS, f"{spec.key}: {verified}/{N_PROBLEMS}"


def test_tips_name_the_fingers(shared_hands: Path) -> None:
    urdf = shared_hands / "leap_hand/urdf/leap_hand_right.urdf"
    hand = pg.Hand.from_urdf(urdf, tips=["thumb_tip_head", "index_tip_head"])
    assert [s.link for s in hand.finger_specs] == ["thumb_fingertip", "fingertip"]
    assert hand.finger_names == ["thumb", "finger1"]
    with pytest.raises(pg.FingerSpecError, match="not in the hand"):
        pg.Hand.from_urdf(urdf, tips=["no_such_link"])
    with pytest.raises(pg.FingerSpecError, match="two tips"):
        pg.Hand.from_urdf(urdf, tips=["fingertip", "index_tip_head"])
    with pytest.raises(pg.OptionError, match="tips"):
        pg.Hand.from_urdf(urdf, [], tips=["index_tip_head"])


def test_sidecar_beside_urdf_takes_precedence(shared_hands: Path, tmp_path: Path) -> None:
    spec = next(h for h in THIRD_PARTY if h.key == "allegro")
    source = shared_hands / spec.urdf
    shutil.copytree(source.parent, tmp_path / "urdf")
    urdf = tmp_path / "urdf" / source.name
    assert pg.Hand.from_urdf(urdf).finger_names[0] == "finger0"
    shutil.copy(DATA / "hands" / spec.sidecar, urdf.with_name(f"{urdf.stem}.hand.toml"))
    assert pg.Hand.from_urdf(urdf).finger_names == ["index", "middle", "ring", "thumb"]


def test_hand_without_geometry_is_an_error(tmp_path: Path) -> None:
    urdf = tmp_path / "bare.urdf"
    urdf.write_text(
        '<robot name="bare"><link name="palm"/><link name="tip"/>'
        '<joint name="j" type="revolute"><parent link="palm"/><child link="tip"/>'
        '<axis xyz="0 0 1"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>'
        "</robot>"
    )
    with pytest.raises(pg.FingerSpecError, match="no usable collision geometry"):
        pg.Hand.from_urdf(urdf)


def test_cli_describe_prints_a_sidecar_that_loads(
    shared_hands: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pinchgrasp.cli import main

    urdf = shared_hands / "barrett_hand/urdf/bhand_model.urdf"
    assert main(["hands", "describe", str(urdf)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("# pinchgrasp hand sidecar for bhand_model.urdf")
    sidecar = tmp_path / "barrett.hand.toml"
    sidecar.write_text(text)
    again = pg.Hand.from_urdf(urdf, sidecar=sidecar)
    for got, want in zip(again.finger_specs, pg.Hand.from_urdf(urdf).finger_specs):
        assert (got.name, got.link) == (want.name, want.link)
        np.testing.assert_allclose(got.segment, want.segment, atol=1e-7)
        np.testing.assert_allclose(got.radius, want.radius, atol=1e-7)
    assert main(["hands", "describe", str(tmp_path / "missing.urdf")]) == 2
    assert "error" in capsys.readouterr().err
