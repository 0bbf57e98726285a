"""Triangle meshes of objects: loading, validation and the core's collision mesh.

A :class:`Mesh` holds vertices in its own object frame ``O`` (metres) and
triangles as vertex indices. STL, OBJ and PLY files are read by the Rust core
(``stl_io``, ``tobj``, ``ply-rs-bw``); other formats that trimesh reads are
loaded with trimesh when it is installed (the ``mesh`` extra). The arrays go
into the Rust core, which builds a bounding-volume hierarchy over the
triangles for collision queries.

Real scans have quirks that :meth:`Mesh.load` copes with: OBJ files naming a
missing ``.mtl`` library, several ``o`` objects in one OBJ (merged into one
mesh), polygon faces with more than three corners (triangulated), and meshes
written in millimetres (pass ``scale=0.001``).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinchgrasp._core import HandFileError, MeshError, NonFiniteError, ShapeError, read_mesh
from pinchgrasp._extras import require

if TYPE_CHECKING:
    from pinchgrasp._core import CollisionMesh

__all__ = ["Mesh"]

#: File suffixes read by the Rust core (others go through trimesh).
CORE_FORMATS = frozenset({".stl", ".obj", ".ply"})


class Mesh:
    """A triangle mesh in its object frame ``O``, metres.

    Parameters
    ----------
    vertices : array_like, shape (V, 3)
        Vertex positions, object frame, metres. Finite.
    faces : array_like of int, shape (F, 3)
        Triangles as indices into ``vertices`` (counter-clockwise seen from
        outside, so that normals point outwards).
    name : str
        A label used in reports (collisions name the object by it).

    Raises
    ------
    ShapeError
        Wrong array shapes, no triangle, or an index out of range.
    NonFiniteError
        A NaN or infinite vertex coordinate.

    Examples
    --------
    >>> import numpy as np
    >>> from pinchgrasp import Mesh
    >>> tetra = Mesh(np.eye(4, 3), [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], name="tetra")
    >>> tetra.faces.shape
    (4, 3)
    """

    __slots__ = ("_core", "faces", "name", "vertices")

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    name: str

    def __init__(self, vertices: ArrayLike, faces: ArrayLike, name: str = "") -> None:
        v = np.array(vertices, dtype=np.float64, copy=True)
        try:
            f_raw = np.asarray(faces)
        except ValueError as exc:
            raise ShapeError(f"mesh {name!r}: faces are not a rectangular array: {exc}") from exc
        if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] == 0:
            raise ShapeError(f"mesh {name!r}: vertices must have shape (V, 3), got {v.shape}")
        if f_raw.ndim != 2 or f_raw.shape[1] != 3 or f_raw.shape[0] == 0:
            raise ShapeError(f"mesh {name!r}: faces must have shape (F, 3), got {f_raw.shape}")
        if f_raw.dtype.kind not in "iu":
            raise ShapeError(f"mesh {name!r}: faces must be integers, got dtype {f_raw.dtype}")
        if not np.isfinite(v).all():
            raise NonFiniteError(f"mesh {name!r}: a vertex coordinate is NaN or infinite")
        f = f_raw.astype(np.int64, copy=True)
        if f.min() < 0 or f.max() >= v.shape[0]:
            raise ShapeError(
                f"mesh {name!r}: face indices must lie in [0, {v.shape[0] - 1}], "
                f"got [{f.min()}, {f.max()}]"
            )
        v.setflags(write=False)
        f.setflags(write=False)
        self.vertices = v
        self.faces = f
        self.name = str(name)
        self._core: CollisionMesh | None = None

    @classmethod
    def load(
        cls, path: str | os.PathLike[str], scale: float = 1.0, name: str | None = None
    ) -> Mesh:
        """Load a mesh file: STL, OBJ and PLY in the Rust core, others with trimesh.

        Parameters
        ----------
        path : str or os.PathLike
            The mesh file.
        scale : float
            Factor applied to every coordinate, e.g. ``0.001`` for a file in
            millimetres. Positive and finite.
        name : str, optional
            Label; defaults to the file name, or to the parent folder's name for
            files named ``textured.obj`` (the YCB layout ``<id>/textured.obj``).

        Returns
        -------
        Mesh
            Vertices scaled into metres (file frame); several objects in one file
            are merged, polygons triangulated.

        Raises
        ------
        HandFileError
            The file is missing or cannot be opened.
        MeshError
            Malformed contents; or a format other than STL, OBJ and PLY when
            trimesh (``pip install 'pinchgrasp[mesh]'``) is missing or cannot
            read it.
        ShapeError
            A scale that is not positive and finite, or a file with no triangle.
        """
        p = Path(path)
        if not (np.isfinite(scale) and scale > 0.0):
            raise ShapeError(f"mesh scale must be positive and finite, got {scale!r}")
        if not p.is_file():
            raise HandFileError(f"mesh file not found: {p}")
        label = name if name is not None else (p.parent.name if p.stem == "textured" else p.stem)
        if p.suffix.lower() in CORE_FORMATS:
            vertices, faces = read_mesh(p, scale)
            return cls(vertices, faces, name=label)
        return cls._load_with_trimesh(p, scale, label)

    @classmethod
    def _load_with_trimesh(cls, p: Path, scale: float, label: str) -> Mesh:
        """Load a format the core does not read through trimesh (the ``mesh`` extra)."""
        trimesh = require("trimesh", "mesh", f"reading {p.suffix or 'this'} mesh files")
        try:
            loaded: Any = trimesh.load(p, force="mesh", process=False, skip_materials=True)
        except Exception as exc:  # trimesh raises many types for malformed files
            raise MeshError(f"cannot read mesh {p}: {exc}") from exc
        faces = np.asarray(getattr(loaded, "faces", np.zeros((0, 3))))
        if faces.ndim != 2 or faces.shape[0] == 0:
            raise ShapeError(f"mesh file {p} holds no triangle")
        return cls(np.asarray(loaded.vertices, dtype=np.float64) * scale, faces, name=label)

    @property
    def core(self) -> CollisionMesh:
        """The core's collision mesh (a BVH over the triangles), built on first use."""
        if self._core is None:
            from pinchgrasp._core import CollisionMesh

            self._core = CollisionMesh(self.vertices, self.faces, self.name)
        return self._core

    @property
    def bounds(self) -> NDArray[np.float64]:
        """Axis-aligned bounds, shape (2, 3): minimum and maximum corner, object frame, m."""
        return np.stack([self.vertices.min(axis=0), self.vertices.max(axis=0)])

    def __len__(self) -> int:
        """Return the number of triangles."""
        return int(self.faces.shape[0])

    def __repr__(self) -> str:
        """Return the name and sizes."""
        return f"Mesh({self.name!r}, {self.vertices.shape[0]} vertices, {len(self)} triangles)"

    def __getstate__(self) -> dict[str, Any]:
        """Pickle the arrays and the name, not the core BVH (rebuilt on first use)."""
        return {"vertices": self.vertices, "faces": self.faces, "name": self.name}

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Restore from :meth:`__getstate__`."""
        self.vertices = state["vertices"]
        self.faces = state["faces"]
        self.name = state["name"]
        self._core = None
