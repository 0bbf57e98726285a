"""Rigid transforms of contact sets (object frame ``O`` -> world ``W``) and their checks."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinchgrasp._core import Solution, check_rigid_transform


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
        Last row not ``0 0 0 1``, rotation not orthonormal or a reflection (the core's
        rule, :func:`pinchgrasp._core.check_rigid_transform`).
    """
    if x is None:
        return np.eye(4)
    m = np.array(x, dtype=np.float64)
    check_rigid_transform(m, name)
    return m


def transform_points(x_ab: NDArray[np.float64], p_b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Map points ``(..., 3)`` from frame ``B`` to frame ``A`` (metres)."""
    return np.asarray(p_b @ x_ab[:3, :3].T + x_ab[:3, 3], dtype=np.float64)


def transform_directions(
    x_ab: NDArray[np.float64], d_b: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Rotate directions ``(..., 3)`` (e.g. normals) from frame ``B`` to frame ``A``."""
    return np.asarray(d_b @ x_ab[:3, :3].T, dtype=np.float64)


def wrist_quaternion(sol: Solution) -> list[float]:
    """Return the unit quaternion ``(x, y, z, w)``, ``w >= 0``, of a solution's wrist rotation.

    The solver's own rotation (exact, as ``Solution.to_dict`` stores it), with its sign
    chosen so that ``w >= 0``: the one form of the wrist quaternion in the JSON results
    and the dataset rows.
    """
    q = [float(v) for v in sol.to_dict()["wrist_quaternion"]]
    return q if q[3] >= 0.0 else [-v for v in q]
