"""The hand's link geometry as triangles in the world, for drawing.

Shapes come from ``Hand.link_shapes()``, the core's collision geometry: dicts
with ``link``, ``kind`` in box / cylinder / sphere / capsule / convex, ``origin``
``X_LS`` (4, 4), sizes in metres, link frame (fallback capsules included). Each
finger's distal segment is also drawn as a capsule of the finger radius: the pad
the pinch lies on.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pinchgrasp._core import Hand

#: Segments around cylinders and capsules.
SEGMENTS = 16


@dataclass(frozen=True)
class LinkMesh:
    """Triangles of one shape of a link, world frame.

    Attributes
    ----------
    link : str
        The link.
    vertices : ndarray, shape (V, 3)
        World frame, metres.
    faces : ndarray, shape (F, 3)
        Vertex indices.
    pad : bool
        True for a finger's distal segment (the contact pad).
    """

    link: str
    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    pad: bool = False


def _rotation_from_z(z: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return a rotation taking ``(0, 0, 1)`` onto the unit vector `z` (Rodrigues)."""
    axis = np.cross([0.0, 0.0, 1.0], z)
    s, c = float(np.linalg.norm(axis)), float(z[2])
    if s < 1e-12:
        return np.eye(3) if c > 0.0 else np.diag([1.0, -1.0, -1.0])
    k = axis / s
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.asarray(np.eye(3) + s * kx + (1.0 - c) * (kx @ kx), dtype=np.float64)


def _shape_triangles(shape: Mapping[str, Any]) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Return the triangles of one shape in its shape frame (capsules: in the link frame)."""
    import trimesh

    kind = shape["kind"]
    if kind == "box":
        tm = trimesh.creation.box(extents=np.asarray(shape["size"], dtype=float))
    elif kind == "cylinder":
        tm = trimesh.creation.cylinder(
            radius=float(shape["radius"]), height=float(shape["length"]), sections=SEGMENTS
        )
    elif kind == "sphere":
        tm = trimesh.creation.icosphere(subdivisions=2, radius=float(shape["radius"]))
    elif kind == "capsule":
        radius = float(shape["radius"])
        a, b = np.asarray(shape["a"], dtype=float), np.asarray(shape["b"], dtype=float)
        length = float(np.linalg.norm(b - a))
        tm = trimesh.creation.capsule(height=length, radius=radius, count=[SEGMENTS, SEGMENTS])
        # trimesh's capsule runs along z, centred, cap centres +-height/2: onto a -> b.
        z = (b - a) / length if length > 0.0 else np.array([0.0, 0.0, 1.0])
        x = np.eye(4)
        x[:3, :3], x[:3, 3] = _rotation_from_z(z), 0.5 * (a + b)
        tm.apply_transform(x)
    elif kind == "convex":
        tm = trimesh.Trimesh(np.asarray(shape["vertices"], dtype=float), np.asarray(shape["faces"]))
    else:
        return np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)
    return np.asarray(tm.vertices, dtype=np.float64), np.asarray(tm.faces, dtype=np.int64)


def hand_meshes(
    hand: Hand, joints: Mapping[str, float], x_wh: NDArray[np.float64]
) -> list[LinkMesh]:
    """Return the triangles of every link shape and finger pad, world frame.

    Parameters
    ----------
    hand : Hand
        The hand.
    joints : mapping of str to float
        Joint values (rad or m), e.g. ``Solution.joints``.
    x_wh : ndarray, shape (4, 4)
        The wrist ``X_WH`` (world <- URDF root link).

    Returns
    -------
    list of LinkMesh
    """
    poses = hand.link_poses(dict(joints))
    out = []
    shapes = hand.link_shapes()
    for spec in hand.finger_specs:
        a, b = (np.asarray(p, dtype=float) for p in spec.segment)
        pad = {"link": spec.link, "kind": "capsule", "a": a, "b": b, "radius": spec.radius}
        shapes.append({**pad, "origin": np.eye(4), "pad": True})
    for shape in shapes:
        link = str(shape["link"])
        if link not in poses:
            continue
        vertices, faces = _shape_triangles(shape)
        if len(faces) == 0:
            continue
        x_ws = x_wh @ poses[link] @ np.asarray(shape.get("origin", np.eye(4)), dtype=float)
        world = vertices @ x_ws[:3, :3].T + x_ws[:3, 3]
        out.append(LinkMesh(link=link, vertices=world, faces=faces, pad=bool(shape.get("pad"))))
    return out
