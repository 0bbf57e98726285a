"""Small object meshes after the paper's figures 11-13: a pen, a cocktail glass, a phone.

Each is built with numpy from a few dimensions (metres), in its own object frame
``O``: the symmetry axis or the long side along ``z`` (pen, glass) or ``y``
(phone), resting on or centred at the origin as documented per shape. The meshes
are closed, outward-wound and a few hundred triangles each.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from pinchgrasp.mesh import Mesh

#: Segments around each surface of revolution (and each rounded corner x 4).
SECTIONS = 32


def _outward(vertices: NDArray[np.float64], faces: NDArray[np.int64], name: str) -> Mesh:
    """Return the mesh, its faces flipped if they enclose a negative volume (inside out)."""
    corners = vertices[faces]
    signed = float(np.einsum("ij,ij->", corners[:, 0], np.cross(corners[:, 1], corners[:, 2])))
    if signed < 0.0:
        faces = faces[:, ::-1]
    return Mesh(vertices, np.ascontiguousarray(faces), name=name)


def _revolve(profile: list[tuple[float, float]], name: str) -> Mesh:
    """Sweep a profile ``(radius, z)`` (metres) about ``z`` into a closed mesh.

    The profile runs from the axis back to the axis (first and last radius 0); a point
    on the axis is one vertex, every other point a ring of :data:`SECTIONS` vertices.
    """
    angles = 2.0 * np.pi * np.arange(SECTIONS) / SECTIONS
    ring_xy = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    vertices: list[NDArray[np.float64]] = []
    starts = []
    for radius, z in profile:
        starts.append(sum(len(v) for v in vertices))
        if radius == 0.0:
            vertices.append(np.array([[0.0, 0.0, z]]))
        else:
            vertices.append(np.column_stack([radius * ring_xy, np.full(SECTIONS, z)]))
    j = np.arange(SECTIONS)
    k = (j + 1) % SECTIONS
    faces = []
    for (r0, _), (r1, _), a, b in zip(profile, profile[1:], starts, starts[1:]):
        if r0 == 0.0 and r1 != 0.0:
            faces.append(np.column_stack([np.full(SECTIONS, a), b + k, b + j]))
        elif r0 != 0.0 and r1 == 0.0:
            faces.append(np.column_stack([a + j, a + k, np.full(SECTIONS, b)]))
        elif r0 != 0.0:
            faces.append(np.column_stack([a + j, a + k, b + k]))
            faces.append(np.column_stack([a + j, b + k, b + j]))
    return _outward(np.concatenate(vertices), np.concatenate(faces).astype(np.int64), name)


def _prism(outline: NDArray[np.float64], z0: float, z1: float, name: str) -> Mesh:
    """Extrude a convex counter-clockwise outline ``(k, 2)`` from ``z0`` to ``z1`` (metres)."""
    n = len(outline)
    vertices = np.concatenate(
        [np.column_stack([outline, np.full(n, z)]) for z in (z0, z1)]
        + [np.array([[*outline.mean(axis=0), z0], [*outline.mean(axis=0), z1]])]
    )
    j = np.arange(n)
    k = (j + 1) % n
    bottom, top = 2 * n, 2 * n + 1
    faces = np.concatenate(
        [
            np.column_stack([j, k, n + k]),
            np.column_stack([j, n + k, n + j]),
            np.column_stack([np.full(n, bottom), k, j]),
            np.column_stack([np.full(n, top), n + j, n + k]),
        ]
    )
    return _outward(vertices, faces.astype(np.int64), name)


def pen(
    radius: float = 0.005,
    length: float = 0.14,
    tip_length: float = 0.018,
    tip_radius: float = 0.0008,
) -> Mesh:
    """Return a pen: a thin cylinder ending in a cone tip (paper figure 11).

    Parameters
    ----------
    radius : float
        Barrel radius, metres.
    length : float
        Overall length, tip included, metres.
    tip_length : float
        Length of the cone, metres.
    tip_radius : float
        Radius of the blunt tip, metres.

    Returns
    -------
    Mesh
        Axis along ``+z``: the flat end at ``z = 0``, the tip at ``z = length``.
    """
    barrel = length - tip_length
    profile = [
        (0.0, 0.0),
        (radius, 0.0),
        (radius, barrel),
        (tip_radius, length),
        (0.0, length),
    ]
    return _revolve(profile, "pen")


def cocktail_glass(
    foot_radius: float = 0.035,
    foot_height: float = 0.004,
    stem_radius: float = 0.0045,
    stem_height: float = 0.085,
    bowl_radius: float = 0.055,
    bowl_height: float = 0.065,
    wall: float = 0.002,
) -> Mesh:
    """Return a cocktail glass: foot, stem and a conical bowl, revolved (paper figure 12).

    Parameters
    ----------
    foot_radius, foot_height : float
        The foot disc, metres.
    stem_radius, stem_height : float
        The stem, from the top of the foot to the bottom of the bowl, metres.
    bowl_radius, bowl_height : float
        Rim radius and depth of the open cone bowl, metres.
    wall : float
        Wall thickness of the bowl, metres.

    Returns
    -------
    Mesh
        Axis along ``+z``, standing on ``z = 0``.
    """
    stem_top = foot_height + stem_height
    rim = stem_top + bowl_height
    profile = [
        (0.0, 0.0),
        (foot_radius, 0.0),
        (foot_radius, foot_height),
        (stem_radius, foot_height + 0.25 * foot_height),
        (stem_radius, stem_top),
        (bowl_radius, rim),
        (bowl_radius - wall, rim),
        (wall, stem_top + wall),
        (0.0, stem_top + wall),
    ]
    return _revolve(profile, "cocktail_glass")


def mobile_phone(
    width: float = 0.06,
    height: float = 0.12,
    depth: float = 0.012,
    corner_radius: float = 0.009,
) -> Mesh:
    """Return a mobile phone: a flat box with rounded corners (paper figure 13).

    Parameters
    ----------
    width, height, depth : float
        Extent along ``x``, ``y`` and ``z``, metres.
    corner_radius : float
        Radius of the four rounded vertical edges, metres.

    Returns
    -------
    Mesh
        Centred at the origin, the screen facing ``+z``.
    """
    quarter = np.linspace(0.0, 0.5 * np.pi, SECTIONS // 4 + 1)
    half = np.array([width / 2 - corner_radius, height / 2 - corner_radius])
    arcs = []
    for q, sign in enumerate(((1, 1), (-1, 1), (-1, -1), (1, -1))):
        angles = quarter + 0.5 * np.pi * q
        centre = np.asarray(sign) * half
        arcs.append(centre + corner_radius * np.stack([np.cos(angles), np.sin(angles)], axis=1))
    return _prism(np.concatenate(arcs), -depth / 2, depth / 2, "mobile_phone")
