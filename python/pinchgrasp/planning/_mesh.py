"""The mesh interface the planning code reads, and its validation.

Planning takes a :class:`pinchgrasp.Mesh` (or anything with the same two
attributes, e.g. a ``trimesh.Trimesh``): ``vertices`` (V, 3) float64 in metres in
the object frame ``O``, and ``faces`` (F, 3) integer vertex indices, wound
counter-clockwise seen from outside (outward normals by the right-hand rule).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinchgrasp import _core


class SurfaceMesh(Protocol):
    """A triangle mesh: ``vertices`` (V, 3) in metres and ``faces`` (F, 3) indices."""

    @property
    def vertices(self) -> ArrayLike:
        """Vertex positions, shape (V, 3), object frame, metres."""
        ...

    @property
    def faces(self) -> ArrayLike:
        """Vertex indices of each triangle, shape (F, 3)."""
        ...


@dataclass(frozen=True)
class Triangles:
    """A mesh the core has checked, with the reference of its grasp quality.

    The core (``grasp_core::planning::Surface``) checks the mesh and computes its
    face normals, areas and reference; its surface is kept for the contact-set
    calls that follow on the same arrays.

    Attributes
    ----------
    vertices : ndarray, shape (V, 3)
        Object frame, metres, float64.
    faces : ndarray, shape (F, 3)
        int64 vertex indices.
    centroid : ndarray, shape (3,)
        Area-weighted centroid of the surface, object frame, metres: the torque
        reference of the grasp quality (a stand-in for the centre of mass that also
        works for open scans).
    radius : float
        Largest distance from :attr:`centroid` to a vertex, metres (the object's size,
        the quality's characteristic length).
    """

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    centroid: NDArray[np.float64]
    radius: float


def triangles(mesh: SurfaceMesh) -> Triangles:
    """Check a mesh in the core and return it with its quality reference.

    Parameters
    ----------
    mesh : SurfaceMesh
        ``vertices`` (V, 3) metres and ``faces`` (F, 3) indices.

    Returns
    -------
    Triangles

    Raises
    ------
    ShapeError
        Wrong array shapes or non-integer face indices.
    MeshError
        No triangle, face indices out of range, or no face of positive area.
    NonFiniteError
        A NaN or infinite vertex coordinate.
    """
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces)
    centroid, radius = _core.surface_reference(vertices, faces)
    return Triangles(
        vertices=vertices,
        faces=faces.astype(np.int64, copy=False),
        centroid=centroid,
        radius=radius,
    )
