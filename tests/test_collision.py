"""Collisions: meshes in, the check after a solve, avoidance during it.

Known answers on simple shapes (a box far away, a box through a fingertip, a
plate touched by the intended contact), the URDF geometry of the third-party
hands, and thumb-index pinches on YCB scans, where every answer called
collision-free is re-checked with trimesh's signed distance.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh

import pinchgrasp as pg
from pinchgrasp.planning.contacts import ContactSets, candidate_contact_sets

from conftest import (
    THIRD_PARTY_KEYS,
    check_solution,
    load_third_party,
    require_shared,
    shared_dir,
)
from recheck import assert_clear


def box(half: tuple[float, float, float], name: str = "box") -> pg.Mesh:
    b = trimesh.creation.box(extents=2 * np.asarray(half))
    return pg.Mesh(b.vertices, b.faces, name=name)


def at(p: np.ndarray) -> np.ndarray:
    x = np.eye(4)
    x[:3, 3] = p
    return x


def index_tip(hand: pg.Hand) -> np.ndarray:
    spec = next(f for f in hand.finger_specs if f.name == "index")
    pose = hand.link_poses()[spec.link]
    return (pose @ np.append(spec.segment[1], 1.0))[:3]


@pytest.fixture(scope="module")
def ycb() -> Path:
    return require_shared(shared_dir() / "assets" / "objects" / "ycb", "YCB meshes")


# Meshes ---------------------------------------------------------------------------------------


def test_every_ycb_scan_loads_with_its_16k_triangles(ycb: Path) -> None:
    files = sorted(ycb.glob("*/textured.obj"))
    assert len(files) == 8
    for f in files:
        m = pg.Mesh.load(f)
        assert m.name == f.parent.name
        assert len(m) == 16384
        assert m.core.n_triangles == 16384
        extent = np.ptp(m.vertices, axis=0).max()
        assert 0.01 < extent < 0.4, (m.name, extent)


def test_mesh_scale_turns_millimetres_into_metres(tmp_path: Path) -> None:
    b = trimesh.creation.box(extents=[20.0, 20.0, 20.0])
    path = tmp_path / "cube_mm.stl"
    b.export(path)
    m = pg.Mesh.load(path, scale=0.001)
    np.testing.assert_allclose(np.ptp(m.vertices, axis=0), [0.02, 0.02, 0.02], atol=1e-12)


def test_bad_meshes_raise_the_package_errors(tmp_path: Path) -> None:
    with pytest.raises(pg.HandFileError, match="not found"):
        pg.Mesh.load(tmp_path / "missing.obj")
    garbage = tmp_path / "garbage.stl"
    garbage.write_bytes(b"\x00\x01not an stl")
    with pytest.raises(pg.PinchGraspError):
        pg.Mesh.load(garbage)
    with pytest.raises(pg.ShapeError):
        pg.Mesh(np.zeros((3, 2)), [[0, 1, 2]])
    with pytest.raises(pg.ShapeError, match="indices"):
        pg.Mesh(np.eye(3), [[0, 1, 3]])
    with pytest.raises(pg.NonFiniteError):
        pg.Mesh([[0, 0, 0], [1, 0, 0], [0, np.nan, 0]], [[0, 1, 2]])
    with pytest.raises(pg.ShapeError):
        pg.Mesh.load(garbage, scale=-1.0)


def test_obstacles_must_be_meshes(dlr: pg.Hand) -> None:
    p = pg.generate_problem(dlr, ["thumb", "index"], seed=0)
    with pytest.raises(pg.ShapeError, match="Mesh"):
        pg.solve(dlr, p["points"], p["normals"], fingers=p["fingers"], obstacles=["mug"])
    with pytest.raises(pg.OptionError, match="obstacles"):
        pg.solve(dlr, p["points"], p["normals"], fingers=p["fingers"], avoid_collisions=True)
    bad_pose = np.eye(4)
    bad_pose[0, 3] = np.nan
    with pytest.raises(pg.PinchGraspError):
        pg.solve(
            dlr,
            p["points"],
            p["normals"],
            fingers=p["fingers"],
            obstacles=[(box((1, 1, 1)), bad_pose)],
        )


# Hand geometry --------------------------------------------------------------------------------


def test_dlr_shapes_come_from_its_urdf(dlr: pg.Hand) -> None:
    shapes = dlr.link_shapes()
    assert shapes and not any(s["fallback"] for s in shapes)
    assert dlr.collision_notes == []
    assert {s["kind"] for s in shapes} <= {"box", "cylinder", "sphere"}


@pytest.mark.parametrize("key", THIRD_PARTY_KEYS)
def test_third_party_meshes_resolve_as_convex_hulls(shared_hands: Path, key: str) -> None:
    hand = load_third_party(shared_hands, key)
    shapes = hand.link_shapes()
    assert shapes, key
    assert not any(s["fallback"] for s in shapes), hand.collision_notes
    for s in shapes:
        if s["kind"] == "convex":
            v = s["vertices"]
            assert v.shape[1] == 3 and len(s["faces"]) >= 4
            # Metres after the URDF scale (Shadow's millimetre meshes included).
            assert np.ptp(v, axis=0).max() < 0.2, (key, s["link"])


def test_a_hand_from_urdf_text_with_meshes_falls_back_to_capsules_and_says_so(
    shared_hands: Path,
) -> None:
    allegro = load_third_party(shared_hands, "allegro")
    text_hand = pg.Hand.from_urdf_string(allegro.urdf_text, allegro.finger_specs)
    assert any(s["fallback"] for s in text_hand.link_shapes())
    assert any("fallback" in n for n in text_hand.collision_notes)


# Known answers --------------------------------------------------------------------------------


def test_a_box_through_the_fingertip_collides_and_one_far_away_does_not(dlr: pg.Hand) -> None:
    p = pg.generate_problem(dlr, ["thumb"], "precision", seed=0)
    far = [(box((0.01, 0.01, 0.01), "far"), at(np.array([2.0, 2.0, 2.0])))]
    sol = pg.solve(
        dlr, p["points"], p["normals"], fingers=["thumb"], grasp="precision", obstacles=far
    )
    assert sol.feasible and sol.collision_free is True and sol.collisions == []
    # Without obstacles nothing is checked.
    plain = pg.solve(dlr, p["points"], p["normals"], fingers=["thumb"], grasp="precision")
    assert plain.collision_free is None
    # A block around the index fingertip of the solved hand (index is unused, at rest).
    x_wh = sol.wrist
    tip_w = (x_wh @ np.append(index_tip_at(dlr, sol), 1.0))[:3]
    block = [(box((0.01, 0.01, 0.01), "block"), at(tip_w))]
    hit = pg.solve(
        dlr, p["points"], p["normals"], fingers=["thumb"], grasp="precision", obstacles=block
    )
    names = {(c.link, c.other, c.kind) for c in hit.collisions}
    assert hit.collision_free is False
    assert ("index_distal", "block", "object") in names, names
    assert all(c.depth > 1e-3 for c in hit.collisions)
    # Reports survive the JSON round trip.
    back = pg.Solution.from_dict(hit.to_dict())
    assert back.collision_free is False and len(back.collisions) == len(hit.collisions)


def index_tip_at(hand: pg.Hand, sol: pg.Solution) -> np.ndarray:
    spec = next(f for f in hand.finger_specs if f.name == "index")
    pose = hand.link_poses(sol.joints)[spec.link]
    return (pose @ np.append(spec.segment[1], 1.0))[:3]


def test_the_intended_contact_is_not_a_collision(dlr: pg.Hand) -> None:
    # A plate whose top face holds a precision contact: the fingertip touches it.
    for seed in range(5):
        p = pg.generate_problem(dlr, ["index"], "precision", seed=seed)
        point, normal = p["points"][0], p["normals"][0]
        plate = trimesh.creation.box(extents=[0.01, 0.01, 0.004])
        z = np.array([0.0, 0.0, 1.0])
        rot = trimesh.geometry.align_vectors(z, normal)
        rot[:3, 3] = point - 0.002 * normal
        sol = pg.solve(
            dlr,
            p["points"],
            p["normals"],
            fingers=["index"],
            grasp="precision",
            obstacles=[(pg.Mesh(plate.vertices, plate.faces, "plate"), rot)],
        )
        assert sol.feasible
        assert all(c.link != "index_distal" for c in sol.collisions), sol.collisions


# YCB pinches: avoidance, and an independent re-check ----------------------------------------


def assert_surfaces_clear(
    mesh: pg.Mesh, hand: pg.Hand, sol: pg.Solution, points: np.ndarray, what: object
) -> dict[str, float]:
    """Re-check a collision-free thumb-index pinch on the hand's sampled surfaces."""
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    fingers, grasp = ["thumb", "index"], ["pinch", "pinch"]
    return assert_clear(tm, np.eye(4), hand, sol.wrist, sol.joints, points, fingers, grasp, what)


@pytest.mark.parametrize("obj", ["025_mug", "040_large_marker", "026_sponge"])
def test_ycb_pinches_avoidance_raises_the_collision_free_share(
    dlr: pg.Hand, ycb: Path, obj: str
) -> None:
    mesh = pg.Mesh.load(ycb / obj / "textured.obj")
    sets = candidate_contact_sets(mesh, 2, 8, seed=1)
    kwargs = dict(fingers=["thumb", "index"], grasp="pinch", seed=3, threads=2)
    plain = pg.solve_batch(dlr, sets.points, sets.normals, obstacles=[mesh], **kwargs)
    avoid = pg.solve_batch(
        dlr, sets.points, sets.normals, obstacles=[mesh], avoid_collisions=True, **kwargs
    )
    free = lambda r: sum(1 for s in r if s is not None and s.feasible and s.collision_free)  # noqa: E731
    verified = lambda r: sum(1 for s in r if s is not None and s.feasible)  # noqa: E731
    assert verified(avoid) >= verified(plain) - 2
    # Collision-free answers of these 8 sets, measured: plain 0 (all three);
    # with avoidance 5 (mug), 8 (marker) and 8 (sponge).
    assert free(plain) == 0, (obj, free(plain))
    assert free(avoid) >= {"025_mug": 5, "040_large_marker": 8, "026_sponge": 8}[obj], (
        obj,
        free(avoid),
    )
    # The same answers, bit for bit, on one thread.
    one = pg.solve_batch(
        dlr,
        sets.points,
        sets.normals,
        obstacles=[mesh],
        avoid_collisions=True,
        **{**kwargs, "threads": 1},
    )
    for a, b in zip(avoid, one, strict=True):
        assert (a is None) == (b is None)
        if a is not None and b is not None:
            assert np.array_equal(a.wrist, b.wrist) and np.array_equal(a.dofs, b.dofs)
            assert a.collision_free == b.collision_free
    for i, s in enumerate(avoid):
        if s is not None and s.collision_free:
            assert_surfaces_clear(mesh, dlr, s, sets.points[i], (obj, i))


def avoiding_thumb_index_pinches(
    hand: pg.Hand, mesh: pg.Mesh, sets: ContactSets
) -> tuple[pg.BatchResult, list[int]]:
    """Thumb-index pinches of ``sets`` solved avoiding ``mesh`` (seed 1, two threads); the
    answers and the indices of the verified collision-free ones."""
    avoid = pg.solve_batch(
        hand,
        sets.points,
        sets.normals,
        fingers=["thumb", "index"],
        grasp="pinch",
        seed=1,
        threads=2,
        obstacles=[mesh],
        avoid_collisions=True,
    )
    free = [i for i, s in enumerate(avoid) if s is not None and s.feasible and s.collision_free]
    return avoid, free


def test_allegro_fingertip_links_carry_the_intended_contact(shared_hands: Path, ycb: Path) -> None:
    # The Allegro's fingertip meshes hang from fixed links (link_3.0_tip, link_15.0_tip) below
    # the fingers' distal links: the contact region there is the intended contact, not a
    # collision, and avoidance need not push the pad off the sponge.
    allegro = load_third_party(shared_hands, "allegro")
    mesh = pg.Mesh.load(ycb / "026_sponge" / "textured.obj")
    sets = candidate_contact_sets(mesh, 2, 8, seed=1)
    avoid, free = avoiding_thumb_index_pinches(allegro, mesh, sets)
    # Measured: 8 of 8 (5 of 8 when only the distal links' regions were excluded).
    assert len(free) >= 7, free
    for i in free:
        assert_surfaces_clear(mesh, allegro, avoid[i], sets.points[i], i)


def test_shadow_mug_repairs_pushed_off_their_contacts_get_back_on(
    shared_hands: Path, ycb: Path
) -> None:
    # A repair whose avoidance rows leave the hand collision-free but off its contacts goes on
    # with the contacts weighted more and the bounds sharper. Without the sharper bounds the
    # Shadow hand's short distal segments kept their slides past the segment ends, 1.5-2 mm off.
    shadow = load_third_party(shared_hands, "shadow")
    mesh = pg.Mesh.load(ycb / "025_mug" / "textured.obj")
    sets = candidate_contact_sets(mesh, 2, 32, seed=1)
    avoid, free = avoiding_thumb_index_pinches(shadow, mesh, sets)
    # Measured: 22 of 32 on the core's ray-cast sets (26 of 32 on the former NumPy sampler's
    # sets, 21 there with the contact weight raised alone).
    assert len(free) >= 21, free
    for i in free:
        check_solution(
            shadow, avoid[i], sets.points[i], sets.normals[i], ["thumb", "index"], ["pinch"] * 2
        )


def test_deepest_collision_depths_change_the_reports_and_nothing_else(
    dlr: pg.Hand, ycb: Path
) -> None:
    """``collision_depth="deepest"`` on check-only YCB mug pinches: the same answers and
    colliding links as the default, each depth at least the default's and some far deeper;
    the batch gives the same reports; an unknown mode is an OptionError."""
    mesh = pg.Mesh.load(ycb / "025_mug" / "textured.obj")
    sets = candidate_contact_sets(mesh, 2, 8, seed=1)
    kwargs = {"fingers": ["thumb", "index"], "grasp": "pinch", "seed": 1, "obstacles": [mesh]}
    first = pg.solve_batch(dlr, sets.points, sets.normals, **kwargs)
    deepest = pg.solve_batch(dlr, sets.points, sets.normals, collision_depth="deepest", **kwargs)
    ratios = []
    for i, (a, b) in enumerate(zip(first, deepest, strict=True)):
        assert np.array_equal(a.wrist, b.wrist) and np.array_equal(a.dofs, b.dofs)
        assert a.collision_free == b.collision_free
        hits = [(c.link, c.other) for c in a.collisions]
        assert hits == [(c.link, c.other) for c in b.collisions]
        ratios += [c.depth / d.depth for c, d in zip(a.collisions, b.collisions)]
        p, n = sets.points[i], sets.normals[i]
        one = pg.solve(dlr, p, n, collision_depth="deepest", **{**kwargs, "seed": 1 + i})
        assert [c.depth for c in one.collisions] == [c.depth for c in b.collisions]
    # Measured: 109 hits (self-collisions included, where both are equal), 18 with the
    # first depth under half the deepest.
    assert len(ratios) > 10 and max(ratios) <= 1.0 and min(ratios) < 0.5, ratios
    with pytest.raises(pg.OptionError, match="collision_depth"):
        pg.solve(dlr, sets.points[0], sets.normals[0], collision_depth="max", **kwargs)
    with pytest.raises(pg.OptionError, match="collision_depth"):
        pg.solve_batch(dlr, sets.points, sets.normals, collision_depth="Deepest")
