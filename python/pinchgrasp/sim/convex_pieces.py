"""Convex pieces of an object mesh, for MuJoCo (which collides with a mesh's convex hull).

A convex object (its volume within 1 % of its hull's) is one piece: its hull.
Any other is cut into convex pieces by CoACD (Wei et al., SIGGRAPH 2022), the
approximate convex decomposition DexGraspBench's MeshProcess and BODex use, with
a fixed seed so the pieces are reproducible. CoACD's defaults take tens of
seconds on a YCB scan, so its fast settings are used (``FAST_SETTINGS``,
measured in docs/simulation.md) and the pieces are cached on disk, keyed by a
SHA-256 of the vertices and faces and of the settings, under
``$PINCHGRASP_CACHE`` (default ``~/.cache/pinchgrasp``) ``/convex_pieces``.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from pinchgrasp.mesh import Mesh
from pinchgrasp.sim._deps import require_coacd

__all__ = ["FAST_SETTINGS", "cache_dir", "convex_pieces", "is_convex"]

#: CoACD settings: concavity threshold 0.1 (of the object's size), at most 16
#: pieces, no manifold preprocessing, a coarse search (see docs/simulation.md).
FAST_SETTINGS: dict[str, object] = {
    "threshold": 0.1,
    "max_convex_hull": 16,
    "preprocess_mode": "off",
    "resolution": 1000,
    "mcts_iterations": 30,
    "mcts_max_depth": 2,
    "mcts_nodes": 10,
    "seed": 0,
}

#: A mesh whose volume is at least this share of its hull's is treated as convex.
CONVEX_VOLUME_SHARE = 0.99

Piece = tuple[NDArray[np.float64], NDArray[np.int64]]


def cache_dir() -> Path:
    """Return the cache directory: ``$PINCHGRASP_CACHE/convex_pieces`` (or ``~/.cache/...``)."""
    base = os.environ.get("PINCHGRASP_CACHE") or os.path.join(
        os.path.expanduser("~"), ".cache", "pinchgrasp"
    )
    return Path(base) / "convex_pieces"


def convex_pieces(mesh: Mesh, *, decompose: str = "auto") -> list[Piece]:
    """Return convex pieces covering `mesh`: ``(vertices (V, 3) m, faces (F, 3))``, frame ``O``.

    Parameters
    ----------
    mesh : Mesh
        The object, object frame, metres.
    decompose : {"auto", "hull", "coacd"}
        ``"hull"``: one piece, the whole mesh (MuJoCo takes its hull).
        ``"coacd"``: CoACD pieces. ``"auto"``: the hull when the mesh is convex
        (:func:`is_convex`), CoACD pieces otherwise.
    """
    if decompose == "hull" or (decompose == "auto" and is_convex(mesh)):
        return [(mesh.vertices, mesh.faces)]
    key = _key(mesh)
    path = cache_dir() / f"{key}.npz"
    if path.is_file():
        return _read(path)
    coacd = require_coacd()
    coacd.set_log_level("error")
    parts = coacd.run_coacd(coacd.Mesh(mesh.vertices, mesh.faces), **FAST_SETTINGS)
    pieces = [(np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)) for v, f in parts]
    _write(path, pieces)
    return pieces


def is_convex(mesh: Mesh) -> bool:
    """Return True when the closed `mesh` fills at least 99 % of its convex hull's volume."""
    from scipy.spatial import ConvexHull

    hull = ConvexHull(mesh.vertices).volume
    v = mesh.vertices[mesh.faces]
    volume = float(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum()) / 6.0
    return bool(
        hull > 0.0 and abs(volume) >= CONVEX_VOLUME_SHARE * hull and abs(volume) <= 1.01 * hull
    )


def _key(mesh: Mesh) -> str:
    """SHA-256 of the vertices, faces and CoACD settings."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(mesh.vertices, dtype="<f8").tobytes())
    h.update(np.ascontiguousarray(mesh.faces, dtype="<i8").tobytes())
    h.update(json.dumps(FAST_SETTINGS, sort_keys=True).encode())
    return h.hexdigest()


def _write(path: Path, pieces: list[Piece]) -> None:
    """Store pieces atomically (a temporary file renamed), so parallel writers do not clash."""
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays: dict[str, NDArray[np.float64] | NDArray[np.int64]] = {
        f"v{i}": v for i, (v, _) in enumerate(pieces)
    }
    arrays.update({f"f{i}": f for i, (_, f) in enumerate(pieces)})
    tmp = path.with_suffix(f".{os.getpid()}.tmp.npz")
    np.savez(tmp, **arrays)  # type: ignore[arg-type]
    os.replace(tmp, path)


def _read(path: Path) -> list[Piece]:
    """Pieces stored by :func:`_write`."""
    with np.load(path) as data:
        n = sum(1 for k in data.files if k.startswith("v"))
        return [(data[f"v{i}"], data[f"f{i}"].astype(np.int64)) for i in range(n)]
