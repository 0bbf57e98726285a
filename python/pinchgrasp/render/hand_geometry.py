"""The hand's link geometry as triangles in the world, for drawing.

Shapes come from ``Hand.link_shapes()`` when the build has it (the collision
geometry of the core: dicts with ``link``, ``kind`` in box / cylinder / sphere /
capsule / convex, ``origin`` ``X_LS`` (4, 4), sizes in metres, link frame).
Without it they are read here from the URDF's ``<collision>`` boxes, cylinders and
spheres; a link without usable geometry gets capsules from its origin to each
child joint (as the core's fallback does). Each finger's distal segment is also
drawn as a capsule of the finger radius: the pad the pinch lies on.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pinchgrasp._core import Hand

#: Radius of fallback capsules on links without geometry, share of the mean finger radius.
FALLBACK_RADIUS_SHARE = 0.8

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


def _pose(xyz: str | None, rpy: str | None) -> NDArray[np.float64]:
    """``X_LS`` from URDF ``origin`` attributes (roll-pitch-yaw about fixed x, y, z)."""
    t = np.array([float(v) for v in (xyz or "0 0 0").split()])
    r, p, y = (float(v) for v in (rpy or "0 0 0").split())
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rot = np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )
    x = np.eye(4)
    x[:3, :3], x[:3, 3] = rot, t
    return x


def _capsule(a: Any, b: Any, radius: float, link: str) -> dict[str, Any]:
    """Return a capsule shape dict from ``a`` to ``b`` (link frame, metres)."""
    return {
        "link": link,
        "kind": "capsule",
        "origin": np.eye(4),
        "a": np.asarray(a, dtype=float),
        "b": np.asarray(b, dtype=float),
        "radius": float(radius),
    }


def urdf_link_shapes(hand: Hand) -> list[dict[str, Any]]:
    """Read the link shapes from the URDF text (boxes, cylinders, spheres; fallbacks).

    Parameters
    ----------
    hand : Hand
        The hand.

    Returns
    -------
    list of dict
        In the format of ``Hand.link_shapes()``; capsules carry their ends ``a``
        and ``b`` (link frame, metres).
    """
    root = ET.fromstring(hand.urdf_text)
    shapes: list[dict[str, Any]] = []
    children: dict[str, list[NDArray[np.float64]]] = {}
    for joint in root.iter("joint"):
        parent, origin = joint.find("parent"), joint.find("origin")
        if parent is None:
            continue
        offset = _pose(None, None) if origin is None else _pose(origin.get("xyz"), None)
        children.setdefault(parent.get("link", ""), []).append(offset[:3, 3])
    mean_radius = float(np.mean([s.radius for s in hand.finger_specs]))
    for link in root.iter("link"):
        name = link.get("name", "")
        found = False
        for coll in link.iter("collision"):
            origin, geom = coll.find("origin"), coll.find("geometry")
            if geom is None:
                continue
            x_ls = (
                _pose(None, None) if origin is None else _pose(origin.get("xyz"), origin.get("rpy"))
            )
            box, cyl, sph = geom.find("box"), geom.find("cylinder"), geom.find("sphere")
            if box is not None:
                size = [float(v) for v in box.get("size", "0 0 0").split()]
                shapes.append({"link": name, "kind": "box", "origin": x_ls, "size": size})
            elif cyl is not None:
                shapes.append(
                    {
                        "link": name,
                        "kind": "cylinder",
                        "origin": x_ls,
                        "radius": float(cyl.get("radius", "0")),
                        "length": float(cyl.get("length", "0")),
                    }
                )
            elif sph is not None:
                radius = float(sph.get("radius", "0"))
                shapes.append({"link": name, "kind": "sphere", "origin": x_ls, "radius": radius})
            else:
                continue
            found = True
        if not found:
            for end in children.get(name, []):
                if np.linalg.norm(end) > 1e-9:
                    shapes.append(
                        _capsule(np.zeros(3), end, FALLBACK_RADIUS_SHARE * mean_radius, name)
                    )
    return shapes


def link_shapes(hand: Hand) -> list[dict[str, Any]]:
    """Return the hand's link shapes: the core's when it has them, else the URDF's."""
    core = getattr(hand, "link_shapes", None)
    if callable(core):
        shapes: list[dict[str, Any]] = list(core())
        return shapes
    return urdf_link_shapes(hand)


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
        if "a" in shape and "b" in shape:
            a, b = np.asarray(shape["a"], dtype=float), np.asarray(shape["b"], dtype=float)
        else:  # along the shape's z, centred
            half = 0.5 * float(shape.get("length", 0.0))
            a, b = np.array([0.0, 0.0, -half]), np.array([0.0, 0.0, half])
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
    shapes = link_shapes(hand)
    for spec in hand.finger_specs:
        shapes.append({**_capsule(*spec.segment, spec.radius, spec.link), "pad": True})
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
