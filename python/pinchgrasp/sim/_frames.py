"""Rotations as MJCF wants them: URDF roll-pitch-yaw and matrices to ``w x y z`` quaternions."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["fmt", "mesh_asset", "quat_from_matrix", "rpy_matrix"]


def rpy_matrix(roll: float, pitch: float, yaw: float) -> NDArray[np.float64]:
    """URDF's fixed-axis rotation ``Rz(yaw) Ry(pitch) Rx(roll)``, (3, 3)."""
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def quat_from_matrix(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """Return the unit quaternion ``(w, x, y, z)`` of a rotation matrix (3, 3), ``w >= 0``."""
    m = np.asarray(r, dtype=np.float64)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(1.0 + trace)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    out = np.array(q)
    out /= np.linalg.norm(out)
    return out if out[0] >= 0.0 else -out


#: Most vertices MuJoCo keeps of a mesh's convex hull (``maxhullvert``): its convex
#: collisions search the hull's vertices, and a 16 384-triangle scan's hull has thousands.
MAX_HULL_VERTICES = 128


def mesh_asset(name: str, vertices: NDArray[np.float64], faces: NDArray[np.int64]) -> str:
    """Return an MJCF ``<mesh>`` asset of vertices (V, 3) m and triangles (F, 3)."""
    face = " ".join(str(int(k)) for k in np.ravel(faces))
    return (
        f'<mesh name="{name}" vertex="{fmt(vertices)}" face="{face}" '
        f'maxhullvert="{MAX_HULL_VERTICES}"/>'
    )


def fmt(values: object) -> str:
    """Numbers as an MJCF attribute: space separated, full precision."""
    return " ".join(repr(float(v)) for v in np.ravel(np.asarray(values, dtype=np.float64)))
