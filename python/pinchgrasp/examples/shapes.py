"""Small object meshes after the paper's figures 11-13: a pen, a cocktail glass, a phone.

Each is built with trimesh from a few dimensions (metres), in its own object frame
``O``: the symmetry axis or the long side along ``z`` (pen, glass) or ``y``
(phone), resting on or centred at the origin as documented per shape. The meshes
are closed, outward-wound and a few hundred triangles each.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pinchgrasp.mesh import Mesh

#: Segments around each surface of revolution (and each rounded corner x 4).
SECTIONS = 32


def _mesh(tm: Any, name: str) -> Mesh:
    """Convert a trimesh to a :class:`pinchgrasp.Mesh`, outward-wound."""
    if tm.volume < 0.0:
        tm.invert()
    return Mesh(np.asarray(tm.vertices, dtype=np.float64), np.asarray(tm.faces), name=name)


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
    import trimesh

    barrel = length - tip_length
    profile = [
        (0.0, 0.0),
        (radius, 0.0),
        (radius, barrel),
        (tip_radius, length),
        (0.0, length),
    ]
    return _mesh(trimesh.creation.revolve(profile, sections=SECTIONS), "pen")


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
    import trimesh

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
    return _mesh(trimesh.creation.revolve(profile, sections=SECTIONS), "cocktail_glass")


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
    import trimesh

    angles = np.linspace(0.0, 0.5 * np.pi, SECTIONS // 4 + 1)
    arc = corner_radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    half = np.array([width / 2 - corner_radius, height / 2 - corner_radius])
    outline = []
    for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)):
        outline.append(np.array([sx, sy]) * (half + np.abs(arc)))
    ring = np.concatenate(outline)
    points = np.concatenate(
        [np.column_stack([ring, np.full(len(ring), z)]) for z in (-depth / 2, depth / 2)]
    )
    return _mesh(trimesh.convex.convex_hull(points), "mobile_phone")
