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

from pinchgrasp._core import NonFiniteError, ShapeError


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
    """A validated triangle soup with the per-face quantities sampling needs.

    Attributes
    ----------
    vertices : ndarray, shape (V, 3)
        Object frame, metres.
    faces : ndarray, shape (F, 3)
        int64 vertex indices.
    corners : ndarray, shape (F, 3, 3)
        The three corners of every face, metres.
    normals : ndarray, shape (F, 3)
        Outward unit face normals (zero for degenerate faces). A mesh wound
        inside out (negative enclosed volume) has its normals flipped.
    areas : ndarray, shape (F,)
        Face areas, square metres.
    """

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    corners: NDArray[np.float64]
    normals: NDArray[np.float64]
    areas: NDArray[np.float64]

    @property
    def centroid(self) -> NDArray[np.float64]:
        """Area-weighted centroid of the surface, shape (3,), metres.

        Used as the torque reference point (a stand-in for the centre of mass that
        also works for open scans).
        """
        centres = self.corners.mean(axis=1)
        total = float(self.areas.sum())
        return np.asarray((centres * self.areas[:, None]).sum(axis=0) / total, dtype=np.float64)

    @property
    def radius(self) -> float:
        """Largest distance from :attr:`centroid` to a vertex, metres (the object's size)."""
        return float(np.linalg.norm(self.vertices - self.centroid, axis=1).max())


def triangles(mesh: SurfaceMesh) -> Triangles:
    """Validate a mesh and compute its face normals and areas.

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
        Wrong array shapes, face indices out of range, or no face of positive area.
    NonFiniteError
        A NaN or infinite vertex coordinate.
    """
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces_raw = np.asarray(mesh.faces)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) < 3:
        raise ShapeError(f"mesh vertices must have shape (V >= 3, 3), got {vertices.shape}")
    if faces_raw.ndim != 2 or faces_raw.shape[1] != 3 or len(faces_raw) == 0:
        raise ShapeError(f"mesh faces must have shape (F >= 1, 3), got {faces_raw.shape}")
    if not np.issubdtype(faces_raw.dtype, np.integer):
        raise ShapeError(f"mesh faces must be integer indices, got dtype {faces_raw.dtype}")
    faces = faces_raw.astype(np.int64)
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise ShapeError(
            f"mesh face indices must lie in [0, {len(vertices) - 1}], "
            f"got [{faces.min()}, {faces.max()}]"
        )
    if not np.isfinite(vertices).all():
        raise NonFiniteError("mesh vertices contain NaN or infinite coordinates")
    corners = vertices[faces]
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    double_area = np.linalg.norm(cross, axis=1)
    if not (double_area > 0.0).any():
        raise ShapeError("mesh has no face of positive area")
    safe = np.where(double_area > 0.0, double_area, 1.0)
    normals = cross / safe[:, None]
    normals[double_area <= 0.0] = 0.0
    # Six times the enclosed signed volume (divergence theorem); negative when the
    # faces are wound inside out. For an open scan it is still dominated by the
    # winding of most faces, so the sign is a robust orientation vote.
    signed = float(np.einsum("ij,ij->", corners[:, 0], np.cross(corners[:, 1], corners[:, 2])))
    if signed < 0.0:
        normals = -normals
    return Triangles(
        vertices=vertices,
        faces=faces,
        corners=corners,
        normals=normals,
        areas=0.5 * double_area,
    )
