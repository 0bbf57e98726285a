"""The Rust Ferrari-Canny epsilon held to SciPy's Qhull on the same contact sets.

SciPy is a test dependency only: the package computes hulls in the Rust core
(``grasp_core::planning``, Qhull's C sources through the ``qhull`` crate). The
reference below is the former NumPy/SciPy implementation, kept here as an
independent check of both the wrench model and the hull distance.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from pinchgrasp.mesh import Mesh
from pinchgrasp.planning._mesh import triangles
from pinchgrasp.planning.contacts import ContactSets, contact_sets_on
from pinchgrasp.planning.quality import contact_wrenches, ferrari_canny, hull_epsilon

from conftest import shared_dir

spatial = pytest.importorskip("scipy.spatial")

FRICTION, RADIUS, EDGES = 0.5, 0.005, 8


def reference_wrenches(
    p: NDArray[np.float64], n: NDArray[np.float64], center: NDArray[np.float64], length: float
) -> NDArray[np.float64]:
    """Soft-contact wrenches with linearised cones, in NumPy (the former implementation)."""
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    helper = np.where((np.abs(n[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(n, t1)
    angles = 2.0 * np.pi * np.arange(EDGES) / EDGES
    forces = -n[:, None, :] + FRICTION * (
        np.cos(angles)[None, :, None] * t1[:, None, :]
        + np.sin(angles)[None, :, None] * t2[:, None, :]
    )
    torques = np.cross((p - center)[:, None, :], forces) / length
    twist = FRICTION * RADIUS / length * n
    normal_torque = np.cross(p - center, -n) / length
    plus = np.concatenate([-n, normal_torque + twist], axis=1)[:, None, :]
    minus = np.concatenate([-n, normal_torque - twist], axis=1)[:, None, :]
    blocks = [np.concatenate([forces, torques], axis=2), plus, minus]
    return np.concatenate(blocks, axis=1).reshape(-1, 6)


def reference_epsilon(w: NDArray[np.float64]) -> float:
    """Distance from the origin to the nearest facet of SciPy's hull, 0 outside or flat."""
    singular = np.linalg.svd(w - w.mean(axis=0), compute_uv=False)
    if singular[-1] <= 1e-9 * max(float(singular[0]), 1.0):
        return 0.0
    try:
        hull = spatial.ConvexHull(w)
    except spatial.QhullError:
        return 0.0
    epsilon = float(-hull.equations[:, -1].max())
    return epsilon if epsilon > 1e-12 else 0.0


def box_mesh() -> Mesh:
    half = np.array([0.02, 0.03, 0.01])
    corners = np.array(list(itertools.product([-1, 1], repeat=3)), dtype=float) * half
    faces = []
    for axis in range(3):
        for sign in (-1, 1):
            a, b, c, d = [i for i, x in enumerate(corners) if np.sign(x[axis]) == sign]
            for tri in ((a, b, d), (a, d, c)):
                normal = np.cross(
                    corners[tri[1]] - corners[tri[0]], corners[tri[2]] - corners[tri[0]]
                )
                faces.append(tri if normal[axis] * sign > 0 else tri[::-1])
    return Mesh(corners, faces, name="box")


def meshes() -> list[Mesh]:
    out = [box_mesh()]
    mug = Path(shared_dir()) / "assets" / "objects" / "ycb" / "025_mug" / "textured.obj"
    if mug.is_file():
        out.append(Mesh.load(mug))
    return out


@pytest.mark.parametrize("n_contacts", [2, 3, 4, 5])
@pytest.mark.parametrize("mesh", meshes(), ids=lambda m: m.name)
def test_rust_epsilon_matches_scipy_qhull(mesh: Mesh, n_contacts: int) -> None:
    tris = triangles(mesh)
    sets: ContactSets = contact_sets_on(
        tris,
        n_contacts,
        8,
        seed=5,
        friction=FRICTION,
        samples=800,
        edges=EDGES,
        contact_radius=RADIUS,
    )
    assert len(sets) > 0
    center, length = tris.centroid, tris.radius
    closure = 0
    for p, n, q in zip(sets.points, sets.normals, sets.quality):
        w = contact_wrenches(p, n, friction=FRICTION, center=center, length=length)
        ref_w = reference_wrenches(p, n, center, length)
        np.testing.assert_allclose(w, ref_w, rtol=0.0, atol=1e-14)
        expected = reference_epsilon(ref_w)
        assert hull_epsilon(w) == pytest.approx(expected, rel=1e-9, abs=1e-15)
        assert q == pytest.approx(expected, rel=1e-9, abs=1e-15)
        got = ferrari_canny(p, n, friction=FRICTION, center=center, length=length)
        assert got == pytest.approx(expected, rel=1e-9, abs=1e-15)
        closure += expected > 0.0
    assert closure > 0  # the comparison covers positive epsilons, not only zeros


def test_rust_epsilon_matches_scipy_on_random_wrench_clouds() -> None:
    rng = np.random.default_rng(0)
    for k in (7, 12, 40, 120):
        for shift in (0.0, 0.3, 1.5):
            w = rng.normal(size=(k, 6)) + shift * rng.normal(size=6)
            assert hull_epsilon(w) == pytest.approx(reference_epsilon(w), rel=1e-9, abs=1e-15)
