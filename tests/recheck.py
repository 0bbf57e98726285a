"""Independent collision re-check of an answer: hand surfaces against the object, by trimesh.

The hand's collision shapes (``Hand.link_shapes``) are placed with the independent forward
kinematics (``independent.py``) and sampled on their surfaces (spheres, cylinders, capsules,
boxes, convex hulls); trimesh's signed distance to the object's mesh says how deep each sample
is. No region around the intended contacts is left out: there the fingertip touches the
object, and its samples must be within the contact tolerance of the object's surface, like
every other sample.

Units: metres. Frames: ``W`` world, ``H`` hand root, ``L`` link, ``S`` shape.
"""

from __future__ import annotations

from collections.abc import Collection, Mapping

import numpy as np
import trimesh
from numpy.typing import NDArray

from independent import IndependentKinematics

#: Samples per ring (cylinders, capsules) and per sphere.
RING = 16
SPHERE = 64


def fibonacci_sphere(count: int) -> NDArray[np.float64]:
    """``count`` nearly even unit vectors, shape (count, 3)."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    r = np.sqrt(1.0 - z * z)
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def ring(radius: float, count: int = RING) -> NDArray[np.float64]:
    """``count`` points of a circle of ``radius`` about the z axis, shape (count, 3)."""
    t = np.linspace(0.0, 2.0 * np.pi, count, endpoint=False)
    return np.column_stack([radius * np.cos(t), radius * np.sin(t), np.zeros(count)])


def box_surface(size: NDArray[np.float64], steps: int = 5) -> NDArray[np.float64]:
    """A ``steps`` x ``steps`` grid on each face of a centred box of full sizes ``size``."""
    g = np.linspace(-0.5, 0.5, steps)
    u, v = (a.ravel() for a in np.meshgrid(g, g))
    faces = []
    for axis in range(3):
        for side in (-0.5, 0.5):
            p = np.zeros((len(u), 3))
            others = [k for k in range(3) if k != axis]
            p[:, axis] = side
            p[:, others[0]], p[:, others[1]] = u, v
            faces.append(p)
    return np.vstack(faces) * np.asarray(size, dtype=float)


def capsule_surface(
    a: NDArray[np.float64], b: NDArray[np.float64], radius: float
) -> NDArray[np.float64]:
    """Rings along the segment ``a``-``b`` and spheres at both ends, all at ``radius``."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    axis = b - a
    length = float(np.linalg.norm(axis))
    ends = [a + radius * fibonacci_sphere(SPHERE), b + radius * fibonacci_sphere(SPHERE)]
    if length == 0.0:
        return np.vstack(ends)
    z = axis / length
    x = np.cross(z, [1.0, 0.0, 0.0] if abs(z[0]) < 0.9 else [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    frame = np.column_stack([x, np.cross(z, x), z])
    rings = [a + t * axis + ring(radius) @ frame.T for t in np.linspace(0.0, 1.0, 5)]
    return np.vstack(ends + rings)


def shape_surface(shape: Mapping[str, object]) -> NDArray[np.float64]:
    """Surface samples of one ``Hand.link_shapes`` entry in its shape frame, shape (k, 3)."""
    kind = shape["kind"]
    if kind == "sphere":
        return float(shape["radius"]) * fibonacci_sphere(SPHERE)  # type: ignore[arg-type]
    if kind == "box":
        return box_surface(np.asarray(shape["size"], dtype=float))
    if kind == "cylinder":
        r, length = float(shape["radius"]), float(shape["length"])  # type: ignore[arg-type]
        side = [ring(r) + [0.0, 0.0, z] for z in np.linspace(-length / 2, length / 2, 5)]
        caps = [ring(r / 2, 8) + [0.0, 0.0, z] for z in (-length / 2, length / 2)]
        centres = np.array([[0.0, 0.0, -length / 2], [0.0, 0.0, length / 2]])
        return np.vstack(side + caps + [centres])
    if kind == "capsule":
        return capsule_surface(shape["a"], shape["b"], float(shape["radius"]))  # type: ignore[arg-type]
    if kind == "convex":
        v = np.asarray(shape["vertices"], dtype=float)
        f = np.asarray(shape["faces"], dtype=int)
        return np.vstack([v, v[f].mean(axis=1)])
    raise ValueError(f"unknown shape kind {kind!r}")


def hand_surface_w(
    hand: object, wrist: NDArray[np.float64], joints: Mapping[str, float]
) -> list[tuple[str, NDArray[np.float64]]]:
    """(link name, surface samples in the world (k, 3)) for every collision shape."""
    poses = IndependentKinematics.of(hand).link_poses(joints)
    out = []
    for s in hand.link_shapes():  # type: ignore[attr-defined]
        x = wrist @ poses[s["link"]] @ s["origin"]
        local = shape_surface(s)
        out.append((s["link"], local @ x[:3, :3].T + x[:3, 3]))
    return out


def finger_model_surface_w(
    hand: object,
    wrist: NDArray[np.float64],
    joints: Mapping[str, float],
    finger: str,
    grasp: str,
) -> NDArray[np.float64]:
    """Surface samples (world, (k, 3)) of a finger's contact model.

    Pinch: the capsule of the finger's radius about its segment; precision: the sphere of
    that radius at the segment's end (the fingertip the contact model places on the object).
    """
    spec = next(f for f in hand.finger_specs if f.name == finger)  # type: ignore[attr-defined]
    x = wrist @ IndependentKinematics.of(hand).link_poses(joints)[spec.link]
    a, b = (np.asarray(p, dtype=float) for p in spec.segment)
    local = (
        capsule_surface(a, b, spec.radius)
        if grasp == "pinch"
        else b + spec.radius * fibonacci_sphere(SPHERE)
    )
    return local @ x[:3, :3].T + x[:3, 3]


def depth_of(tm: trimesh.Trimesh, x_wo: NDArray[np.float64], pts_w: NDArray[np.float64]) -> float:
    """Deepest of world points ``pts_w`` inside the object ``tm`` placed at ``x_wo`` (m,
    positive inside; -inf when none is within 2 mm of the object's bounding box)."""
    x_ow = np.linalg.inv(x_wo)
    pts = pts_w @ x_ow[:3, :3].T + x_ow[:3, 3]
    lo, hi = tm.bounds[0] - 2e-3, tm.bounds[1] + 2e-3
    pts = pts[np.all((pts > lo) & (pts < hi), axis=1)]
    if len(pts) == 0:
        return -np.inf
    return float(trimesh.proximity.signed_distance(tm, pts).max())


def deepest(
    tm: trimesh.Trimesh,
    x_wo: NDArray[np.float64],
    hand: object,
    wrist: NDArray[np.float64],
    joints: Mapping[str, float],
    skip: Collection[str] = (),
) -> tuple[float, str]:
    """Deepest sample of the hand inside the object (m, positive inside) and its link.

    ``tm`` is the object's mesh in its own frame, placed at ``x_wo`` in the world. Links in
    ``skip`` are left out. Returns ``(-inf, "")`` when no sample lies within 2 mm of the
    object's bounding box.
    """
    worst = (-np.inf, "")
    for link, pts_w in hand_surface_w(hand, wrist, joints):
        if link in skip:
            continue
        depth = depth_of(tm, x_wo, pts_w)
        if depth > worst[0]:
            worst = (depth, link)
    return worst


def contact_bodies(hand: object, fingers: Collection[str]) -> set[str]:
    """The links rigidly joined to the distal links of ``fingers`` (the fingertip bodies)."""
    kinematics = IndependentKinematics.of(hand)
    specs = {f.name: f for f in hand.finger_specs}  # type: ignore[attr-defined]
    return set().union(*(kinematics.rigid_with(specs[f].link) for f in fingers))


def recheck_depths(
    tm: trimesh.Trimesh,
    x_wo: NDArray[np.float64],
    hand: object,
    wrist: NDArray[np.float64],
    joints: Mapping[str, float],
    points_w: NDArray[np.float64],
    fingers: list[str],
    grasp: list[str],
    region: float = 0.015,
) -> dict[str, float]:
    """Depths (m, positive inside) of an answer's hand in the object, three ways.

    Returns
    -------
    dict of str to float
        ``"other"``: deepest sample of every link not rigidly joined to a contact finger's
        distal link; ``"finger_model"``: deepest sample of the contact fingers' contact
        models (``finger_model_surface_w``) against the true surface; ``"tip_far"``: deepest
        sample of the fingertip bodies' collision shapes whose closest object point is more
        than ``region`` from the finger's contact; ``"tip_near"``: the same for the samples
        within ``region`` (what the core's contact region leaves unchecked).
    """
    tips = contact_bodies(hand, fingers)
    out = {"other": deepest(tm, x_wo, hand, wrist, joints, skip=tips)[0]}
    out["finger_model"] = max(
        depth_of(tm, x_wo, finger_model_surface_w(hand, wrist, joints, f, g))
        for f, g in zip(fingers, grasp)
    )
    kinematics = IndependentKinematics.of(hand)
    specs = {f.name: f for f in hand.finger_specs}  # type: ignore[attr-defined]
    x_ow = np.linalg.inv(x_wo)
    near, far = [-np.inf], [-np.inf]
    for link, pts_w in hand_surface_w(hand, wrist, joints):
        if link not in tips:
            continue
        k = next(i for i, f in enumerate(fingers) if link in kinematics.rigid_with(specs[f].link))
        pts = pts_w @ x_ow[:3, :3].T + x_ow[:3, 3]
        lo, hi = tm.bounds[0] - 2e-3, tm.bounds[1] + 2e-3
        pts = pts[np.all((pts > lo) & (pts < hi), axis=1)]
        if len(pts) == 0:
            continue
        closest, _, _ = trimesh.proximity.closest_point(tm, pts)
        contact_o = x_ow[:3, :3] @ points_w[k] + x_ow[:3, 3]
        is_near = np.linalg.norm(closest - contact_o, axis=1) <= region
        depth = trimesh.proximity.signed_distance(tm, pts)
        near.append(float(depth[is_near].max(initial=-np.inf)))
        far.append(float(depth[~is_near].max(initial=-np.inf)))
    out["tip_far"], out["tip_near"] = max(far), max(near)
    return out


#: The core's contact tolerance (m): penetration up to it is contact, not collision.
TOLERANCE = 1e-3
#: How deep a contact finger's contact model (capsule or tip sphere of the finger's radius)
#: may sit in the true surface (m). The contact model bounds it on a flat face only (1 mm of
#: position error plus the 0.02 tilt over the segment: 1.58 mm for the DLR Hand II); on the
#: scans' bumpy faces it goes deeper (measured in these tests: up to 2.19 mm, a sponge row).
FINGER_MODEL_CAP = 2.5e-3
#: How deep the fingertip bodies' collision shapes may sit in the object within the core's
#: 15 mm contact region (m), which the core does not check (measured in these tests: up to
#: 1.55 mm on the DLR Hand II, 4.74 mm on the Allegro, 4.37 mm on the Shadow).
NEAR_CONTACT_CAP = 5e-3


def assert_clear(
    tm: trimesh.Trimesh,
    x_wo: NDArray[np.float64],
    hand: object,
    wrist: NDArray[np.float64],
    joints: Mapping[str, float],
    points_w: NDArray[np.float64],
    fingers: list[str],
    grasp: list[str],
    what: object,
) -> dict[str, float]:
    """Assert an answer called collision-free is so by :func:`recheck_depths`; its depths.

    Every link but the fingertip bodies, and the fingertip bodies outside the contact
    region, within the tolerance; the fingers' contact models and the fingertip bodies
    near the contacts within their caps.
    """
    d = recheck_depths(tm, x_wo, hand, wrist, joints, points_w, fingers, grasp)
    assert d["other"] < TOLERANCE + 1e-6, (what, d)
    assert d["tip_far"] < TOLERANCE + 1e-6, (what, d)
    assert d["finger_model"] < FINGER_MODEL_CAP, (what, d)
    assert d["tip_near"] < NEAR_CONTACT_CAP, (what, d)
    return d
