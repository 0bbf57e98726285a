"""Coarse mesh decimation by vertex clustering (for drawing large scans quickly)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def cluster_decimate(
    vertices: NDArray[np.float64], faces: NDArray[np.int64], max_faces: int
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Merge vertices on a grid until at most about `max_faces` triangles remain.

    Parameters
    ----------
    vertices : ndarray, shape (V, 3)
        Metres.
    faces : ndarray, shape (F, 3)
        Vertex indices.
    max_faces : int
        Target triangle count; meshes already below it are returned unchanged.

    Returns
    -------
    vertices, faces
        Cell-averaged vertices and the triangles that stay non-degenerate.
    """
    if len(faces) <= max_faces:
        return vertices, faces
    extent = float(np.ptp(vertices, axis=0).max())
    cells = max(4, int(np.sqrt(max_faces / 2.0)))
    for _ in range(8):
        size = extent / cells
        keys = np.floor((vertices - vertices.min(axis=0)) / size).astype(np.int64)
        _, cluster, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
        cluster = cluster.reshape(-1)
        merged = np.zeros((len(counts), 3))
        np.add.at(merged, cluster, vertices)
        merged /= counts[:, None]
        f = cluster[faces]
        keep = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
        f = np.unique(f[keep], axis=0)
        if len(f) <= max_faces:
            return merged, f.astype(np.int64)
        cells = int(cells * 0.8)
    return merged, f.astype(np.int64)
