"""Rigid transforms of contact sets (object frame ``O`` -> world ``W``) and their checks."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinchgrasp._core import NonFiniteError, ShapeError, TransformError

#: Largest deviation of ``R^T R`` from the identity (and of the last row from
#: ``0 0 0 1``) accepted for a rigid transform.
RIGID_TOLERANCE = 1e-6


def rigid_transform(x: ArrayLike | None, name: str = "object_pose") -> NDArray[np.float64]:
    """Validate a (4, 4) rigid transform; None gives the identity.

    Parameters
    ----------
    x : array_like, shape (4, 4), optional
        Homogeneous matrix, translation in metres.
    name : str
        What it is, for error messages.

    Returns
    -------
    ndarray, shape (4, 4)
        A float64 copy.

    Raises
    ------
    ShapeError
        Not (4, 4).
    NonFiniteError
        NaN or infinite entries.
    TransformError
        Last row not ``0 0 0 1``, rotation not orthonormal or a reflection.
    """
    if x is None:
        return np.eye(4)
    m = np.array(x, dtype=np.float64)
    if m.shape != (4, 4):
        raise ShapeError(f"{name} must be a (4, 4) matrix, got shape {m.shape}")
    if not np.isfinite(m).all():
        raise NonFiniteError(f"{name} has NaN or infinite entries")
    rot = m[:3, :3]
    if (
        np.abs(m[3] - [0.0, 0.0, 0.0, 1.0]).max() > RIGID_TOLERANCE
        or np.abs(rot.T @ rot - np.eye(3)).max() > RIGID_TOLERANCE
        or np.linalg.det(rot) < 0.0
    ):
        raise TransformError(
            f"{name} is not a rigid transform (last row 0 0 0 1, orthonormal rotation, det +1)"
        )
    return m


def transform_points(x_ab: NDArray[np.float64], p_b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Map points ``(..., 3)`` from frame ``B`` to frame ``A`` (metres)."""
    return np.asarray(p_b @ x_ab[:3, :3].T + x_ab[:3, 3], dtype=np.float64)


def transform_directions(
    x_ab: NDArray[np.float64], d_b: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Rotate directions ``(..., 3)`` (e.g. normals) from frame ``B`` to frame ``A``."""
    return np.asarray(d_b @ x_ab[:3, :3].T, dtype=np.float64)


def quaternion_xyzw(rotation: ArrayLike) -> NDArray[np.float64]:
    """Return the unit quaternion ``(x, y, z, w)``, ``w >= 0``, of a (3, 3) rotation matrix.

    Parameters
    ----------
    rotation : array_like, shape (3, 3)
        Orthonormal, det +1.

    Returns
    -------
    ndarray, shape (4,)
    """
    r = np.asarray(rotation, dtype=np.float64)
    # Shepperd's method: branch on the largest of the four squared components.
    trace = float(np.trace(r))
    candidates = [trace, r[0, 0], r[1, 1], r[2, 2]]
    k = int(np.argmax(candidates))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + trace)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4]
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2])
        q = [s / 4, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s, (r[2, 1] - r[1, 2]) / s]
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2])
        q = [(r[0, 1] + r[1, 0]) / s, s / 4, (r[1, 2] + r[2, 1]) / s, (r[0, 2] - r[2, 0]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1])
        q = [(r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, s / 4, (r[1, 0] - r[0, 1]) / s]
    out = np.asarray(q, dtype=np.float64)
    out /= np.linalg.norm(out)
    return out if out[3] >= 0.0 else -out
