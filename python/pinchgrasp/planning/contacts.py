"""Candidate contact sets on a mesh for 2 to 5 fingers, ranked by Ferrari-Canny epsilon.

Surface points are sampled by area (:mod:`pinchgrasp.planning.surface`), then
sets are formed with a bias towards force closure:

* two contacts: *antipodal* sampling. For an anchor point ``a``, partner ``j`` is
  drawn among the samples for which the segment ``a -> j`` lies inside both
  friction cones (``-n_a . u >= cos(atan mu)`` and ``n_j . u >= cos(atan mu)``,
  ``u`` the unit direction from ``a`` to ``j``), weighted by how well it aligns;
* three to five contacts: contact 0 (the thumb's, by convention the first finger)
  is the anchor; the others are drawn one after the other among samples on the
  opposite side whose inward normal points back towards the anchor (within
  :data:`OPPOSITION_ANGLE`), at least a minimum separation apart, and ordered
  along the line they span (as the fingers of a hand lie side by side).

More sets than asked for are formed (:data:`OVERSAMPLE` times), scored with
:func:`pinchgrasp.planning.quality.ferrari_canny` (torque reference: the surface
centroid; characteristic length: the object radius) and the best kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pinchgrasp._core import OptionError
from pinchgrasp.planning._mesh import SurfaceMesh, Triangles, triangles
from pinchgrasp.planning.quality import DEFAULT_CONTACT_RADIUS, DEFAULT_EDGES, ferrari_canny
from pinchgrasp.planning.surface import SurfaceSamples, sample_surface

#: Fewest and most contacts per set.
MIN_CONTACTS, MAX_CONTACTS = 2, 5

#: Raw sets formed per requested set; the best `count` of them are returned.
OVERSAMPLE = 4

#: Default smallest distance between two contacts of a set, metres (two fingers
#: cannot touch the same spot).
DEFAULT_MIN_SEPARATION = 0.01

#: Largest angle (rad) between a non-anchor contact's inward normal and the
#: direction back to the anchor (three or more contacts).
OPPOSITION_ANGLE = np.radians(60.0)

#: Anchors processed at once in the vectorised antipodal search (bounds memory to
#: chunk x samples x 3 floats).
_CHUNK = 256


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
        Seed of the numpy Generator; the same inputs and seed give identical sets.
    friction : float
        Coulomb friction coefficient for sampling and quality.
    samples : int
        Surface points sampled to form sets from.

    Returns
    -------
    ContactSets
        At most `count` sets sorted best first (force closure ones before the
        rest, whose quality is 0).

    Raises
    ------
    OptionError
        `n_contacts` outside 2..5, `count` or `samples` < 1, negative friction.
    ShapeError, NonFiniteError
        A malformed mesh.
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
    """
    if not MIN_CONTACTS <= n_contacts <= MAX_CONTACTS:
        raise OptionError(
            f"n_contacts must be between {MIN_CONTACTS} and {MAX_CONTACTS}, got {n_contacts}"
        )
    if count < 1:
        raise OptionError(f"count must be at least 1, got {count}")
    if friction < 0.0:
        raise OptionError(f"friction must be >= 0, got {friction}")
    rng = np.random.default_rng(seed)
    surf = sample_surface(tris, samples, rng)
    span = np.inf if max_span is None else float(max_span)
    anchors = rng.choice(samples, size=OVERSAMPLE * count, replace=OVERSAMPLE * count > samples)
    if n_contacts == MIN_CONTACTS:
        index_sets = _antipodal_pairs(surf, anchors, friction, min_separation, span, rng)
    else:
        spacing = min_separation if side_spacing is None else max(side_spacing, min_separation)
        index_sets = _opposed_sets(surf, anchors, n_contacts, min_separation, spacing, span, rng)
    index_sets = _unique_rows(index_sets)
    points = surf.points[index_sets]
    normals = surf.normals[index_sets]
    center, length = tris.centroid, tris.radius
    quality = np.array(
        [
            ferrari_canny(
                p,
                n,
                friction=friction,
                center=center,
                length=length,
                edges=edges,
                contact_radius=contact_radius,
            )
            for p, n in zip(points, normals)
        ],
        dtype=np.float64,
    )
    order = np.argsort(-quality, kind="stable")[:count]
    return ContactSets(
        points=np.ascontiguousarray(points[order]),
        normals=np.ascontiguousarray(normals[order]),
        quality=quality[order],
    )


def _gumbel_pick(weights: NDArray[np.float64], rng: np.random.Generator) -> NDArray[np.int64]:
    """One column per row drawn with probability proportional to `weights` (rows > 0)."""
    with np.errstate(divide="ignore"):
        keys = np.log(weights) - np.log(-np.log(rng.random(weights.shape)))
    return np.asarray(np.argmax(keys, axis=1), dtype=np.int64)


def _antipodal_pairs(
    surf: SurfaceSamples,
    anchors: NDArray[np.int64],
    friction: float,
    min_separation: float,
    span: float,
    rng: np.random.Generator,
) -> NDArray[np.int64]:
    """Index pairs ``(a, j)`` whose connecting line lies in both friction cones."""
    cone_cos = 1.0 / np.sqrt(1.0 + friction * friction)
    pairs = []
    for start in range(0, len(anchors), _CHUNK):
        a = anchors[start : start + _CHUNK]
        d = surf.points[None, :, :] - surf.points[a][:, None, :]
        dist = np.linalg.norm(d, axis=2)
        u = d / np.where(dist > 0.0, dist, 1.0)[:, :, None]
        c_anchor = np.einsum("ak,ajk->aj", -surf.normals[a], u)
        c_partner = np.einsum("jk,ajk->aj", surf.normals, u)
        ok = (
            (dist >= min_separation)
            & (dist <= span)
            & (c_anchor >= cone_cos)
            & (c_partner >= cone_cos)
        )
        weights = np.where(ok, c_anchor * c_partner, 0.0)
        has = ok.any(axis=1)
        if not has.any():
            continue
        partner = _gumbel_pick(weights[has], rng)
        pairs.append(np.stack([a[has], partner], axis=1))
    if not pairs:
        return np.zeros((0, 2), dtype=np.int64)
    return np.concatenate(pairs).astype(np.int64)


def _opposed_sets(
    surf: SurfaceSamples,
    anchors: NDArray[np.int64],
    n_contacts: int,
    min_separation: float,
    spacing: float,
    span: float,
    rng: np.random.Generator,
) -> NDArray[np.int64]:
    """Form sets ``(a, j1, ..., j_{n-1})``: the j contacts across from `a`, side by side."""
    opposition_cos = np.cos(OPPOSITION_ANGLE)
    sets = []
    for a in anchors:
        d = surf.points[a] - surf.points
        dist = np.linalg.norm(d, axis=1)
        toward = np.einsum("jk,jk->j", -surf.normals, d) / np.where(dist > 0.0, dist, 1.0)
        ok = (dist >= min_separation) & (dist <= span) & (toward >= opposition_cos)
        ok &= surf.normals @ surf.normals[a] < 0.0
        chosen: list[int] = []
        for _ in range(n_contacts - 1):
            if not ok.any():
                break
            weights = np.where(ok, toward, 0.0)
            j = int(_gumbel_pick(weights[None, :], rng)[0])
            chosen.append(j)
            ok &= np.linalg.norm(surf.points - surf.points[j], axis=1) >= spacing
        if len(chosen) == n_contacts - 1:
            sets.append([int(a), *_side_by_side(surf.points, chosen)])
    if not sets:
        return np.zeros((0, n_contacts), dtype=np.int64)
    return np.asarray(sets, dtype=np.int64)


def _side_by_side(points: NDArray[np.float64], chosen: list[int]) -> list[int]:
    """`chosen` ordered along the principal direction of their points.

    The direction's sign is fixed by its largest component being positive, so the
    order is deterministic; the planner also tries the reverse order.
    """
    p = points[chosen]
    centred = p - p.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    axis = vt[0] * np.sign(vt[0][np.argmax(np.abs(vt[0]))])
    return [chosen[k] for k in np.argsort(centred @ axis, kind="stable")]


def _unique_rows(rows: NDArray[np.int64]) -> NDArray[np.int64]:
    """`rows` without repeats, first occurrences kept in their order."""
    if len(rows) == 0:
        return rows
    _, first = np.unique(rows, axis=0, return_index=True)
    return rows[np.sort(first)]
