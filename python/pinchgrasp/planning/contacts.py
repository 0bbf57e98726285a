"""Candidate contact sets on a mesh for 2 to 5 fingers, ranked by Ferrari-Canny epsilon.

The work is done in the Rust core (``grasp_core::planning``, parallel on all
cores, seeded): surface points are sampled by area, then sets are formed with a
bias towards force closure:

* two contacts: *antipodal* pairs by ray casts. From an anchor ``a`` a ray is
  cast into the object along a direction drawn in its friction cone (around the
  inward normal); where the ray leaves the object is the partner ``j``, kept
  when the line ``a -> j`` lies in ``j``'s friction cone too
  (``n_j . u >= cos(atan mu)``, ``u`` the unit direction from ``a`` to ``j``);
* three to five contacts: contact 0 (the thumb's, by convention the first finger)
  is the anchor; the others are drawn one after the other among samples on the
  opposite side whose inward normal points back towards the anchor (within
  :data:`OPPOSITION_ANGLE`), at least a minimum separation apart, and ordered
  along the line they span (as the fingers of a hand lie side by side).

More sets than asked for are formed (:data:`OVERSAMPLE` times), scored with the
Ferrari-Canny epsilon of :mod:`pinchgrasp.planning.quality` (torque reference:
the surface centroid; characteristic length: the object radius) and the best
kept. The answer depends on the seed only, not on the number of threads.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import NDArray

from pinchgrasp import _core
from pinchgrasp.planning._mesh import SurfaceMesh, Triangles, triangles
from pinchgrasp.planning.quality import DEFAULT_CONTACT_RADIUS, DEFAULT_EDGES

#: Fewest and most contacts per set (the core's).
MIN_CONTACTS: Final[int] = _core.MIN_CONTACTS
MAX_CONTACTS: Final[int] = _core.MAX_CONTACTS

#: Raw sets formed per requested set; the best `count` of them are returned.
OVERSAMPLE: Final[int] = _core.OVERSAMPLE

#: Default smallest distance between two contacts of a set, metres (two fingers
#: cannot touch the same spot).
DEFAULT_MIN_SEPARATION: Final[float] = _core.DEFAULT_MIN_SEPARATION

#: Largest angle (rad) between a non-anchor contact's inward normal and the
#: direction back to the anchor (three or more contacts): 60 degrees.
OPPOSITION_ANGLE: Final[float] = _core.OPPOSITION_ANGLE


@dataclass(frozen=True)
class ContactSets:
    """Candidate contact sets, best first.

    Attributes
    ----------
    points : ndarray, shape (K, n, 3)
        Contact points on the surface, object frame, metres, float64.
    normals : ndarray, shape (K, n, 3)
        Outward unit surface normals at the points, object frame, float64.
    quality : ndarray, shape (K,)
        Ferrari-Canny epsilon (dimensionless, see :mod:`pinchgrasp.planning.quality`),
        0 when the set is not force closure; non-increasing.
    """

    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    quality: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.quality)


def candidate_contact_sets(
    mesh: SurfaceMesh,
    n_contacts: int,
    count: int,
    *,
    seed: int = 0,
    friction: float = 0.5,
    samples: int = 2000,
) -> ContactSets:
    """Sample contact sets on a mesh and rank them by grasp quality.

    Parameters
    ----------
    mesh : pinchgrasp.Mesh
        The object (or anything with ``vertices`` (V, 3) in metres and ``faces``
        (F, 3)); object frame.
    n_contacts : int
        Contacts per set, 2 to 5 (one per finger; contact 0 is the opposing one,
        the thumb's).
    count : int
        Sets wanted; fewer are returned when the surface does not offer enough.
    seed : int
        Seed of every random draw; the same inputs and seed give identical sets
        (whatever the number of threads).
    friction : float
        Coulomb friction coefficient for sampling and quality.
    samples : int
        Surface points sampled by area to form sets from (two contacts: the
        anchors; three or more: the anchors and their partners).

    Returns
    -------
    ContactSets
        At most `count` sets sorted best first (force closure ones before the
        rest, whose quality is 0).

    Raises
    ------
    OptionError
        `n_contacts` outside 2..5, `count` or `samples` < 1, negative or NaN
        friction.
    ShapeError, MeshError, NonFiniteError
        A malformed mesh (wrong shapes; indices out of range or no face of positive
        area; NaN coordinates).
    """
    return contact_sets_on(
        triangles(mesh), n_contacts, count, seed=seed, friction=friction, samples=samples
    )


def contact_sets_on(
    tris: Triangles,
    n_contacts: int,
    count: int,
    *,
    seed: int = 0,
    friction: float = 0.5,
    samples: int = 2000,
    min_separation: float = DEFAULT_MIN_SEPARATION,
    max_span: float | None = None,
    side_spacing: float | None = None,
    edges: int = DEFAULT_EDGES,
    contact_radius: float = DEFAULT_CONTACT_RADIUS,
) -> ContactSets:
    """:func:`candidate_contact_sets` on a validated mesh, with the sampling knobs exposed.

    Parameters
    ----------
    tris : Triangles
        The validated mesh.
    n_contacts, count, seed, friction, samples
        As in :func:`candidate_contact_sets`.
    min_separation : float
        Smallest distance between two contacts of a set, metres.
    max_span : float, optional
        Largest distance between the anchor contact and any other, metres (for
        example what the hand can span); None for no bound.
    side_spacing : float, optional
        Three or more contacts: smallest distance between the side-by-side
        contacts 1..n-1 (fingers next to each other, e.g. two fingertip radii),
        metres; None: `min_separation`.
    edges, contact_radius
        Friction-cone edges and soft-contact radius (metres) of the quality.

    Returns
    -------
    ContactSets

    Raises
    ------
    OptionError
        An argument out of range or NaN (see :func:`candidate_contact_sets`).
    """
    points, normals, quality = _core.contact_sets(
        tris.vertices,
        tris.faces,
        n_contacts,
        count,
        seed=seed,
        friction=friction,
        samples=samples,
        min_separation=min_separation,
        max_span=max_span,
        side_spacing=side_spacing,
        edges=edges,
        contact_radius=contact_radius,
    )
    return ContactSets(points=points, normals=normals, quality=quality)
