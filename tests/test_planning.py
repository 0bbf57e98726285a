"""Planning from a mesh: grasp quality, contact-set sampling and the planner."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import pinchgrasp as pg
from pinchgrasp.mesh import Mesh
from pinchgrasp.planning import candidate_contact_sets, ferrari_canny, is_force_closure
from pinchgrasp.planning._mesh import triangles
from pinchgrasp.planning.quality import contact_wrenches, hull_epsilon


def box_mesh(size: tuple[float, float, float] = (0.04, 0.06, 0.02)) -> Mesh:
    """An axis-aligned box centred on the origin, outward-wound (12 triangles)."""
    half = np.asarray(size) / 2.0
    corners = np.array(list(itertools.product([-1, 1], repeat=3)), dtype=float) * half
    faces = []
    for axis in range(3):
        for sign in (-1, 1):
            quad = [i for i, c in enumerate(corners) if np.sign(c[axis]) == sign]
            a, b, c, d = quad  # corners with this face's coordinate fixed, lexicographic
            for tri in ((a, b, d), (a, d, c)):
                normal = np.cross(
                    corners[tri[1]] - corners[tri[0]], corners[tri[2]] - corners[tri[0]]
                )
                faces.append(tri if normal[axis] * sign > 0 else tri[::-1])
    return Mesh(corners, faces, name="box")


SPHERE_R = 0.03


def antipodal(axis: int = 0) -> tuple[np.ndarray, np.ndarray]:
    n = np.zeros((2, 3))
    n[0, axis], n[1, axis] = 1.0, -1.0
    return SPHERE_R * n, n.copy()


# Quality ----------------------------------------------------------------------------------------


def test_epsilon_of_the_cross_polytope_is_one_over_sqrt6() -> None:
    w = np.vstack([np.eye(6), -np.eye(6)])
    assert hull_epsilon(w) == pytest.approx(1.0 / np.sqrt(6.0), rel=1e-12)


def test_epsilon_of_a_hypercube_is_its_half_width() -> None:
    w = 0.3 * np.array(list(itertools.product([-1.0, 1.0], repeat=6)))
    assert hull_epsilon(w) == pytest.approx(0.3, rel=1e-12)


def test_epsilon_is_zero_when_the_origin_is_outside_or_the_hull_is_flat() -> None:
    w = np.vstack([np.eye(6), -np.eye(6)]) + np.array([2.0, 0, 0, 0, 0, 0])
    assert hull_epsilon(w) == 0.0
    flat = np.vstack([np.eye(6), -np.eye(6)])
    flat[:, 5] = 0.0  # spans only 5-D: qhull would fail; quality 0
    assert hull_epsilon(flat) == 0.0
    assert hull_epsilon(np.eye(6)) == 0.0  # too few points


def test_antipodal_pair_with_friction_is_force_closure() -> None:
    p, n = antipodal()
    kw = {"center": np.zeros(3), "length": SPHERE_R}
    assert is_force_closure(p, n, friction=0.5, **kw)  # type: ignore[arg-type]
    # Frictionless, or point contacts without torsional friction: not force closure.
    assert not is_force_closure(p, n, friction=0.0, **kw)  # type: ignore[arg-type]
    assert ferrari_canny(p, n, friction=0.5, contact_radius=0.0, **kw) == 0.0  # type: ignore[arg-type]


def test_same_side_pair_is_not_force_closure() -> None:
    p = np.array([[SPHERE_R, 0.0, 0.01], [SPHERE_R, 0.0, -0.01]])
    n = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    assert not is_force_closure(p, n, friction=0.5, center=np.zeros(3), length=SPHERE_R)


def test_epsilon_ball_lies_inside_the_wrench_hull() -> None:
    """Independent check of the facet distance: every direction's support is >= epsilon."""
    p, n = antipodal()
    w = contact_wrenches(p, n, friction=0.5, center=np.zeros(3), length=SPHERE_R)
    eps = hull_epsilon(w)
    assert eps > 0.0
    u = np.random.default_rng(0).normal(size=(20000, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    support = (u @ w.T).max(axis=1)
    assert support.min() >= eps - 1e-12
    # ... and epsilon is attained: a support within a few percent of it exists along some u.
    assert support.min() <= 3.0 * eps


def test_epsilon_is_invariant_under_rigid_motion_and_scale() -> None:
    rng = np.random.default_rng(3)
    angles = np.radians([0.0, 120.0, 240.0]) + 0.1
    n = np.stack([np.cos(angles), np.sin(angles), [0.2, -0.1, 0.0]], axis=1)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    p = SPHERE_R * n  # three contacts around a sphere, outward normals
    c = np.zeros(3)
    base = ferrari_canny(p, n, friction=0.6, center=c, length=0.03, contact_radius=0.005)
    assert base > 0.0
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.linalg.det(q))
    t = np.array([0.1, -0.2, 0.3])
    moved = ferrari_canny(p @ q.T + t, n @ q.T, friction=0.6, center=c + t, length=0.03)
    scaled = ferrari_canny(4.0 * p, n, friction=0.6, center=c, length=0.12, contact_radius=0.02)
    shifted = ferrari_canny(p + t, n, friction=0.6, center=c + t, length=0.03)
    assert shifted == pytest.approx(base, rel=1e-9)
    assert scaled == pytest.approx(base, rel=1e-9)
    # The polygonal cones turn with their tangent basis, not with the object: equal
    # only up to the linearisation (8 edges: within cos(pi / 8)).
    assert moved == pytest.approx(base, rel=1.0 - np.cos(np.pi / 8))


def test_more_friction_is_better() -> None:
    p, n = antipodal()
    eps = [
        ferrari_canny(p, n, friction=mu, center=np.zeros(3), length=SPHERE_R)
        for mu in (0.2, 0.5, 1.0)
    ]
    assert eps[0] < eps[1] < eps[2]


def test_quality_rejects_bad_input() -> None:
    p, n = antipodal()
    with pytest.raises(pg.ShapeError):
        ferrari_canny(p[:1], n, friction=0.5, center=np.zeros(3), length=0.03)
    with pytest.raises(pg.OptionError):
        ferrari_canny(p, n, friction=-0.1, center=np.zeros(3), length=0.03)
    with pytest.raises(pg.OptionError):
        ferrari_canny(p, n, friction=0.5, center=np.zeros(3), length=0.0)


# Contact sets -----------------------------------------------------------------------------------


def test_the_quality_reference_is_the_area_weighted_centroid_and_the_farthest_vertex() -> None:
    # An irregular tetrahedron off the origin (faces of unequal areas, so that the
    # area-weighted centroid is not the vertices' mean), computed here by NumPy.
    vertices = np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.05, 0], [0, 0, 0.02]]) + [0.3, -0.2, 0.1]
    outward = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    corners = vertices[outward]
    areas = 0.5 * np.linalg.norm(
        np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1
    )
    centroid = (corners.mean(axis=1) * areas[:, None]).sum(axis=0) / areas.sum()
    radius = np.linalg.norm(vertices - centroid, axis=1).max()
    assert np.linalg.norm(centroid - vertices.mean(axis=0)) > 1e-3
    for faces in (outward, outward[:, ::-1]):  # either winding
        tris = triangles(Mesh(vertices, faces))
        np.testing.assert_allclose(tris.centroid, centroid, rtol=0, atol=1e-15)
        assert tris.radius == pytest.approx(radius, rel=1e-14)


@pytest.mark.parametrize("n_contacts", [2, 3, 4, 5])
def test_contact_sets_lie_on_the_surface_with_outward_normals(n_contacts: int) -> None:
    size = np.array([0.08, 0.12, 0.05])
    sets = candidate_contact_sets(box_mesh(tuple(size)), n_contacts, 20, seed=1, samples=500)
    assert 0 < len(sets) <= 20
    k = len(sets)
    assert sets.points.shape == (k, n_contacts, 3) and sets.normals.shape == (k, n_contacts, 3)
    assert sets.points.dtype == np.float64 and sets.quality.dtype == np.float64
    # On a box: one coordinate at +-half size, the normal along it, pointing away.
    half = size / 2.0
    on_face = np.isclose(np.abs(sets.points), half, atol=1e-12)
    assert (on_face.sum(axis=2) >= 1).all()
    np.testing.assert_allclose(np.linalg.norm(sets.normals, axis=2), 1.0)
    axis = np.argmax(np.abs(sets.normals), axis=2)
    coord = np.take_along_axis(sets.points, axis[..., None], axis=2)[..., 0]
    normal = np.take_along_axis(sets.normals, axis[..., None], axis=2)[..., 0]
    np.testing.assert_allclose(np.abs(coord), half[axis], atol=1e-12)
    assert (np.sign(coord) == np.sign(normal)).all()
    assert (np.diff(sets.quality) <= 0).all()
    assert (sets.quality > 0).any()


def test_two_contact_sets_are_antipodal_and_force_closure() -> None:
    sets = candidate_contact_sets(box_mesh(), 2, 30, seed=0, friction=0.5, samples=800)
    assert (sets.quality > 0).all()
    d = sets.points[:, 1] - sets.points[:, 0]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    cone = 1.0 / np.sqrt(1.0 + 0.5**2)
    assert (np.einsum("ij,ij->i", -sets.normals[:, 0], d) >= cone - 1e-12).all()
    assert (np.einsum("ij,ij->i", sets.normals[:, 1], d) >= cone - 1e-12).all()


def test_contact_sets_are_deterministic_by_seed() -> None:
    mesh = box_mesh()
    a = candidate_contact_sets(mesh, 3, 15, seed=7, samples=400)
    b = candidate_contact_sets(mesh, 3, 15, seed=7, samples=400)
    c = candidate_contact_sets(mesh, 3, 15, seed=8, samples=400)
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.quality, b.quality)
    assert not np.array_equal(a.points, c.points)


def test_a_kept_surface_is_never_used_for_a_changed_mesh() -> None:
    # The binding keeps the surfaces of the last few meshes; a mesh changed by one
    # coordinate must get its own, before and after the kept one is evicted.
    mesh = box_mesh()
    moved = Mesh(mesh.vertices * np.array([1.0, 1.0, 1.25]), mesh.faces, name="moved")
    a = candidate_contact_sets(mesh, 2, 8, seed=3, samples=300)
    b = candidate_contact_sets(moved, 2, 8, seed=3, samples=300)
    assert not np.array_equal(a.points, b.points)
    for k in range(6):  # more meshes than are kept
        candidate_contact_sets(box_mesh((0.03 + 0.01 * k, 0.05, 0.02)), 2, 2, seed=0, samples=50)
    b_again = candidate_contact_sets(moved, 2, 8, seed=3, samples=300)
    a_again = candidate_contact_sets(mesh, 2, 8, seed=3, samples=300)
    np.testing.assert_array_equal(b.points, b_again.points)
    np.testing.assert_array_equal(a.points, a_again.points)
    np.testing.assert_array_equal(a.quality, a_again.quality)


def test_contact_sets_reject_bad_arguments() -> None:
    mesh = box_mesh()
    with pytest.raises(pg.OptionError, match="n_contacts"):
        candidate_contact_sets(mesh, 6, 10)
    with pytest.raises(pg.OptionError, match="count"):
        candidate_contact_sets(mesh, 2, 0)
    with pytest.raises(pg.MeshError, match="positive area"):
        candidate_contact_sets(Mesh(np.zeros((3, 3)), [[0, 1, 2]]), 2, 10)


# The planner ------------------------------------------------------------------------------------


def test_plan_places_contacts_with_the_object_pose_and_is_deterministic() -> None:
    from pinchgrasp.examples import example_mesh
    from pinchgrasp.planning import plan

    hand = pg.Hand.dlr_hand2()
    mesh = example_mesh("phone")
    x_wo = np.eye(4)
    x_wo[:3, :3] = [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    x_wo[:3, 3] = [0.3, -0.1, 0.05]
    a = plan(mesh, hand, ["thumb", "index"], candidates=6, seed=2, object_pose=x_wo)
    b = plan(mesh, hand, ["thumb", "index"], candidates=6, seed=2, object_pose=x_wo)
    assert a.grasps and len(a.grasps) <= 5
    for g, h in zip(a.grasps, b.grasps):
        np.testing.assert_array_equal(g.points, h.points)
        np.testing.assert_array_equal(g.solution.wrist, h.solution.wrist)
        np.testing.assert_allclose(g.points, g.points_object @ x_wo[:3, :3].T + x_wo[:3, 3])
        np.testing.assert_allclose(g.normals, g.normals_object @ x_wo[:3, :3].T)
        assert g.solution.feasible
    keys = [({True: 0, None: 1, False: 2}[g.collision_free], -g.quality) for g in a.grasps]
    assert keys == sorted(keys)


def test_plan_reports_the_deepest_collision_depths_when_asked() -> None:
    """``collision_depth="deepest"``: the same grasps in the same order, each collision no
    shallower than the default's (check only, so that some collide); an unknown mode is an
    OptionError."""
    from pinchgrasp.examples import example_mesh
    from pinchgrasp.planning import plan

    hand, mesh = pg.Hand.dlr_hand2(), example_mesh("phone")
    kw: dict = {"candidates": 8, "seed": 3, "top": 8, "avoid_collisions": False}
    a = plan(mesh, hand, ["thumb", "index"], **kw)
    b = plan(mesh, hand, ["thumb", "index"], **kw, collision_depth="deepest")
    assert len(a.grasps) == len(b.grasps) > 0
    hits = 0
    for g, h in zip(a.grasps, b.grasps):
        np.testing.assert_array_equal(g.solution.wrist, h.solution.wrist)
        names = [(c.link, c.other) for c in g.collisions]
        assert names == [(c.link, c.other) for c in h.collisions]
        assert all(d.depth >= c.depth for c, d in zip(g.collisions, h.collisions))
        hits += len(g.collisions)
    assert hits > 0, "no grasp collides: nothing was compared"
    with pytest.raises(pg.OptionError, match="collision_depth"):
        plan(mesh, hand, ["thumb", "index"], candidates=2, collision_depth="max")


def test_plan_rejects_bad_input() -> None:
    from pinchgrasp.examples import example_mesh
    from pinchgrasp.planning import plan

    hand, mesh = pg.Hand.dlr_hand2(), example_mesh("pen")
    with pytest.raises(pg.UnknownNameError, match="pinky"):
        plan(mesh, hand, ["thumb", "pinky"])
    with pytest.raises(pg.RepeatedFingerError):
        plan(mesh, hand, ["thumb", "thumb"])
    with pytest.raises(pg.TransformError):
        plan(mesh, hand, ["thumb", "index"], object_pose=2.0 * np.eye(4))
    with pytest.raises(pg.UnknownNameError, match="teapot"):
        example_mesh("teapot")
