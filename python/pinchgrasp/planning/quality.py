"""Grasp quality: force closure and the Ferrari-Canny epsilon with linearised friction cones.

Model
-----
Each contact ``i`` at ``p_i`` with outward unit normal ``n_i`` (object frame,
metres) is a *soft-finger* contact: Coulomb friction ``mu`` and a torsional
moment about the normal of up to ``mu * contact_radius`` per unit normal force
(the finger pad touches a patch, not a point; ``contact_radius = 0`` gives plain
point contacts with friction, for which two contacts are never force closure).

The friction cone is linearised by ``edges`` forces ``f_ij = -n_i + mu (cos a_j t1
+ sin a_j t2)`` (unit normal component, pressing into the object), plus the two
torsion generators ``(-n_i, +-mu * contact_radius * (-n_i))``. Each primitive wrench
is ``w = (f, (p_i - c) x f / L)`` plus the torsional moment divided by ``L``, where
``c`` is the torque reference (the object's area-weighted surface centroid) and ``L``
the characteristic length (the object's radius, the largest distance from ``c``
to a vertex), which makes torques and forces commensurate and the measure
independent of the object's scale.

The grasp is force closure when the origin lies strictly inside the convex hull of
the primitive wrenches (6-D, Qhull); the Ferrari-Canny epsilon (L1 measure: total
normal force at most 1) is the distance from the origin to the nearest facet of
that hull, 0 when not force closure or when the hull is degenerate.

The computation is the Rust core's (``grasp_core::planning``, Qhull built from
its C sources by the ``qhull`` crate); these functions check and convert.
"""

from __future__ import annotations

from typing import Final

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinchgrasp import _core

#: Default number of friction-cone edges (the core's); 8 keeps the inner
#: approximation of the circular cone within cos(pi / 8) = 92 % of its radius.
DEFAULT_EDGES: Final[int] = _core.DEFAULT_EDGES

#: Default soft-contact patch radius, metres (torsional friction = mu * radius per
#: unit normal force); a few millimetres, as for a finger pad pressed on an object.
DEFAULT_CONTACT_RADIUS: Final[float] = _core.DEFAULT_CONTACT_RADIUS

#: Dimension of the wrench space (force, torque).
WRENCH_DIM: Final[int] = _core.WRENCH_DIM


def contact_wrenches(
    points: ArrayLike,
    normals: ArrayLike,
    *,
    friction: float,
    center: ArrayLike,
    length: float,
    edges: int = DEFAULT_EDGES,
    contact_radius: float = DEFAULT_CONTACT_RADIUS,
) -> NDArray[np.float64]:
    """Primitive wrenches of soft-finger contacts with linearised friction cones.

    Parameters
    ----------
    points : array_like, shape (n, 3)
        Contact points, object frame, metres.
    normals : array_like, shape (n, 3)
        Outward surface normals (normalised here).
    friction : float
        Coulomb friction coefficient ``mu`` >= 0.
    center : array_like, shape (3,)
        Torque reference point, object frame, metres.
    length : float
        Characteristic length ``L`` > 0 (metres) dividing the torques.
    edges : int
        Friction-cone edges per contact, at least 3.
    contact_radius : float
        Soft-contact patch radius (metres) giving the torsional friction; 0 for
        point contacts.

    Returns
    -------
    ndarray, shape (n * (edges + 2), 6)
        Rows ``(f, tau / L)``, force with unit normal component; the last two rows
        of each contact are its torsion generators (absent when ``contact_radius``
        or ``friction`` is 0: shape (n * edges, 6) then).

    Raises
    ------
    ShapeError
        Mismatched shapes.
    NormalError
        A zero normal.
    NonFiniteError
        A NaN or infinite coordinate.
    OptionError
        Negative or NaN friction or contact radius, fewer than 3 edges,
        non-positive length.
    """
    return _core.contact_wrenches(
        points,
        normals,
        friction=friction,
        center=center,
        length=length,
        edges=edges,
        contact_radius=contact_radius,
    )


def hull_epsilon(wrenches: ArrayLike) -> float:
    """Distance from the origin to the boundary of the convex hull of `wrenches`.

    Parameters
    ----------
    wrenches : array_like, shape (k, 6)
        Primitive wrenches.

    Returns
    -------
    float
        The Ferrari-Canny epsilon: > 0 when the origin is strictly inside the hull
        (force closure), 0 otherwise, also when the points do not span 6-D or qhull
        fails on a degenerate set.

    Raises
    ------
    ShapeError
        If `wrenches` is not (k, 6).
    NonFiniteError
        A NaN or infinite value.
    """
    return _core.hull_epsilon(wrenches)


def ferrari_canny(
    points: ArrayLike,
    normals: ArrayLike,
    *,
    friction: float,
    center: ArrayLike,
    length: float,
    edges: int = DEFAULT_EDGES,
    contact_radius: float = DEFAULT_CONTACT_RADIUS,
) -> float:
    """Ferrari-Canny epsilon of one contact set (0 when not force closure).

    Parameters
    ----------
    points, normals : array_like, shape (n, 3)
        Contacts (object frame, metres) and outward normals.
    friction, center, length, edges, contact_radius
        As in :func:`contact_wrenches`.

    Returns
    -------
    float
        Epsilon, dimensionless (wrench units of unit total normal force, torques
        divided by `length`).
    """
    return _core.ferrari_canny(
        points,
        normals,
        friction=friction,
        center=center,
        length=length,
        edges=edges,
        contact_radius=contact_radius,
    )


def is_force_closure(
    points: ArrayLike,
    normals: ArrayLike,
    *,
    friction: float,
    center: ArrayLike,
    length: float,
    edges: int = DEFAULT_EDGES,
    contact_radius: float = DEFAULT_CONTACT_RADIUS,
) -> bool:
    """Whether the linearised contacts can resist every wrench (epsilon > 0).

    Parameters
    ----------
    points, normals, friction, center, length, edges, contact_radius
        As in :func:`ferrari_canny`.

    Returns
    -------
    bool
    """
    epsilon = ferrari_canny(
        points,
        normals,
        friction=friction,
        center=center,
        length=length,
        edges=edges,
        contact_radius=contact_radius,
    )
    return epsilon > 0.0
