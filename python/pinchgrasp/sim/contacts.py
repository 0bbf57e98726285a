"""The contacts of a solution, for its squeeze: each finger's contact point and surface normal."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from pinchgrasp._core import Hand, Solution
from pinchgrasp.mesh import Mesh

__all__ = ["Contacts", "contacts_of"]

#: ``(points (n, 3) m, outward normals (n, 3), finger names)``, world frame.
Contacts = tuple[NDArray[np.float64], NDArray[np.float64], Sequence[str]]

#: Central-difference step of the signed-distance gradient, metres.
GRADIENT_STEP = 1e-5


def contacts_of(
    hand: Hand, mesh: Mesh, solution: Solution, object_pose: NDArray[np.float64]
) -> Contacts:
    """Return the contacts a solution realises, read off its configuration.

    Each contact's finger point is the point of its distal segment the solver
    placed on the contact (pinch: the segment point at its slide; precision:
    the fingertip-sphere centre), world frame. Its outward normal is the
    gradient of the object's distance there (central differences of
    :meth:`CollisionMesh.signed_distance`), and its contact point the finger
    point moved the finger radius against it: what :func:`pinchgrasp.sim.squeeze`
    presses.

    Parameters
    ----------
    hand : Hand
        The hand the solution is of.
    mesh : Mesh
        The object, object frame.
    solution : Solution
        A solution (its wrist ``X_WH``, joints, fingers, slides).
    object_pose : ndarray, shape (4, 4)
        ``X_WO``.
    """
    specs = {s.name: s for s in hand.finger_specs}
    poses = hand.link_poses(solution.joints)
    slides = solution.slides
    points, normals = [], []
    for report in solution.contacts:
        spec = specs[report.finger]
        start, end = np.asarray(spec.segment[0]), np.asarray(spec.segment[1])
        if report.grasp == "pinch":
            axis = (end - start) / np.linalg.norm(end - start)
            local = start + axis * slides[report.finger]
        else:
            local = end
        x_wl = solution.wrist @ poses[spec.link]
        p = x_wl[:3, :3] @ local + x_wl[:3, 3]
        n = _distance_gradient(mesh, p, object_pose)
        points.append(p - spec.radius * n)
        normals.append(n)
    return np.array(points), np.array(normals), list(solution.fingers)


def _distance_gradient(
    mesh: Mesh, p: NDArray[np.float64], pose: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Return the unit gradient of the object's distance at world point `p` (outward outside)."""
    g = np.zeros(3)
    for k in range(3):
        e = np.zeros(3)
        e[k] = GRADIENT_STEP
        g[k] = mesh.core.signed_distance(list(p + e), pose) - mesh.core.signed_distance(
            list(p - e), pose
        )
    norm = float(np.linalg.norm(g))
    return g / norm if norm > 0.0 else np.array([0.0, 0.0, 1.0])
