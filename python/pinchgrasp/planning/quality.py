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
the primitive wrenches (6-D, qhull); the Ferrari-Canny epsilon (L1 measure: total
normal force at most 1) is the distance from the origin to the nearest facet of
that hull, 0 when not force closure or when the hull is degenerate.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import ConvexHull, QhullError

from pinchgrasp._core import OptionError, ShapeError

#: Default number of friction-cone edges; 8 keeps the inner approximation of the
#: circular cone within cos(pi / 8) = 92 % of its radius.
DEFAULT_EDGES = 8

#: Default soft-contact patch radius, metres (torsional friction = mu * radius per
#: unit normal force); a few millimetres, as for a finger pad pressed on an object.
DEFAULT_CONTACT_RADIUS = 0.005

#: Dimension of the wrench space (force, torque).
WRENCH_DIM = 6

#: Relative singular-value threshold below which the wrench set does not span 6-D.
_RANK_TOLERANCE = 1e-9

#: An epsilon at most this is reported as 0 (origin on the hull boundary, rounding).
_EPSILON_FLOOR = 1e-12


def _tangent_basis(normals: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """Two unit tangents ``t1, t2`` per normal (right-handed with it), shape (n, 3) each."""
    helper = np.where(
        (np.abs(normals[:, 0]) < 0.9)[:, None],
        np.array([1.0, 0.0, 0.0]),
        np.array([0.0, 1.0, 0.0]),
    )
    t1 = np.cross(normals, helper)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(normals, t1)
    return t1, t2


def _check_contacts(
    points: ArrayLike, normals: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    p = np.asarray(points, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or p.shape != n.shape:
        raise ShapeError(
            f"points and normals must both have shape (n, 3), got {p.shape} and {n.shape}"
        )
    norms = np.linalg.norm(n, axis=1, keepdims=True)
    if (norms <= 0.0).any() or not np.isfinite(norms).all():
        raise ShapeError("every normal must be a finite non-zero vector")
    return p, n / norms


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
        Mismatched or zero normals.
    OptionError
        Negative friction or contact radius, fewer than 3 edges, non-positive length.
    """
    p, n = _check_contacts(points, normals)
    if friction < 0.0 or contact_radius < 0.0:
        raise OptionError(
            f"friction and contact_radius must be >= 0, got {friction} and {contact_radius}"
        )
    if edges < 3:
        raise OptionError(f"a friction cone needs at least 3 edges, got {edges}")
    if not length > 0.0:
        raise OptionError(f"the characteristic length must be > 0 m, got {length}")
    c = np.asarray(center, dtype=np.float64).reshape(3)
    t1, t2 = _tangent_basis(n)
    angles = 2.0 * np.pi * np.arange(edges) / edges
    # (n, edges, 3): inward normal plus mu times a unit tangent direction.
    forces = -n[:, None, :] + friction * (
        np.cos(angles)[None, :, None] * t1[:, None, :]
        + np.sin(angles)[None, :, None] * t2[:, None, :]
    )
    torques = np.cross((p - c)[:, None, :], forces) / length
    blocks = [np.concatenate([forces, torques], axis=2)]
    torsion = friction * contact_radius / length
    if torsion > 0.0:
        normal_torque = np.cross(p - c, -n) / length
        twist = torsion * n
        plus = np.concatenate([-n, normal_torque + twist], axis=1)[:, None, :]
        minus = np.concatenate([-n, normal_torque - twist], axis=1)[:, None, :]
        blocks += [plus, minus]
    return np.concatenate(blocks, axis=1).reshape(-1, WRENCH_DIM)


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
    """
    w = np.asarray(wrenches, dtype=np.float64)
    if w.ndim != 2 or w.shape[1] != WRENCH_DIM:
        raise ShapeError(f"wrenches must have shape (k, {WRENCH_DIM}), got {w.shape}")
    if len(w) <= WRENCH_DIM or not np.isfinite(w).all():
        return 0.0
    singular = np.linalg.svd(w - w.mean(axis=0), compute_uv=False)
    if singular[-1] <= _RANK_TOLERANCE * max(float(singular[0]), 1.0):
        return 0.0
    try:
        hull = ConvexHull(w)
    except QhullError:
        return 0.0
    # Facets: unit normal . x + offset <= 0 inside; the origin's distance is -offset.
    epsilon = float(-hull.equations[:, -1].max())
    return epsilon if epsilon > _EPSILON_FLOOR else 0.0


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
    return hull_epsilon(
        contact_wrenches(
            points,
            normals,
            friction=friction,
            center=center,
            length=length,
            edges=edges,
            contact_radius=contact_radius,
        )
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
