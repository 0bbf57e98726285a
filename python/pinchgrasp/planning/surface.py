"""Area-weighted sampling of surface points and outward normals on a mesh."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pinchgrasp._core import OptionError
from pinchgrasp.planning._mesh import Triangles


@dataclass(frozen=True)
class SurfaceSamples:
    """Points sampled on a mesh surface.

    Attributes
    ----------
    points : ndarray, shape (S, 3)
        Object frame, metres.
    normals : ndarray, shape (S, 3)
        Outward unit normals of the faces the points lie on.
    faces : ndarray, shape (S,)
        Index of the face of each point.
    """

    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    faces: NDArray[np.int64]


def sample_surface(tris: Triangles, count: int, rng: np.random.Generator) -> SurfaceSamples:
    """Sample `count` points uniformly by area on the surface.

    Parameters
    ----------
    tris : Triangles
        The validated mesh.
    count : int
        Number of points, at least 1.
    rng : numpy.random.Generator
        The only source of randomness (reproducible for a given seed).

    Returns
    -------
    SurfaceSamples
        Points (metres, object frame) with the outward normals of their faces.

    Raises
    ------
    OptionError
        If `count` < 1.
    """
    if count < 1:
        raise OptionError(f"samples must be at least 1, got {count}")
    weights = tris.areas / tris.areas.sum()
    faces = rng.choice(len(weights), size=count, p=weights).astype(np.int64)
    # Uniform barycentric coordinates: fold the unit square onto the triangle.
    u, v = rng.random(count), rng.random(count)
    outside = u + v > 1.0
    u[outside], v[outside] = 1.0 - u[outside], 1.0 - v[outside]
    a, b, c = (tris.corners[faces, k] for k in range(3))
    points = a + u[:, None] * (b - a) + v[:, None] * (c - a)
    return SurfaceSamples(points=points, normals=tris.normals[faces].copy(), faces=faces)
