"""From an object mesh to ranked, verified grasps: sample, solve, check collisions, rank.

Steps of :func:`plan`:

1. candidate contact sets on the mesh (:func:`~pinchgrasp.planning.contacts.contact_sets_on`,
   object frame ``O``), scored by the Ferrari-Canny epsilon; for three or more
   fingers each set is also tried with its side-by-side contacts in reverse order;
2. placed in the world with ``object_pose`` ``X_WO``;
3. solved in one :func:`pinchgrasp.solve_batch` (all cores, candidate ``i`` with
   seed ``seed + i``), with the object as an obstacle when the build checks
   collisions;
4. the verified solutions (``Solution.feasible``) ranked: collision free first
   (then unknown, then colliding), then higher quality, then larger smallest
   joint margin; the first ``top`` are returned.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinchgrasp._core import (
    Hand,
    OptionError,
    RepeatedFingerError,
    Solution,
    SolveOptions,
    UnknownNameError,
    solve_batch,
)
from pinchgrasp.planning._mesh import SurfaceMesh, triangles
from pinchgrasp.planning.contacts import (
    DEFAULT_MIN_SEPARATION,
    MAX_CONTACTS,
    MIN_CONTACTS,
    ContactSets,
    contact_sets_on,
)
from pinchgrasp.planning.transforms import rigid_transform, transform_directions, transform_points

#: Default number of candidate contact sets solved.
DEFAULT_CANDIDATES = 32

#: Grasp types the solver knows.
GRASP_TYPES = ("pinch", "precision")

#: Order of the collision verdicts in the ranking: free, unknown (no check), colliding.
_COLLISION_RANK = {True: 0, None: 1, False: 2}

Progress = Callable[[int, int], object]


@dataclass(frozen=True)
class Collision:
    """One contact between a hand link and something else, world frame.

    Attributes
    ----------
    link : str
        The hand link.
    other : str
        The other link or the object's name.
    depth : float
        Penetration depth, metres.
    point : tuple of float
        A point of the contact, world frame, metres.
    """

    link: str
    other: str
    depth: float
    point: tuple[float, float, float]


@dataclass(frozen=True)
class PlannedGrasp:
    """One verified grasp of a plan.

    Attributes
    ----------
    rank : int
        0 for the best.
    candidate : int
        Index of its contact set among the candidates solved (its solve seed is
        ``seed + candidate``).
    fingers : list of str
        Finger of each contact.
    grasp : list of str
        ``"pinch"`` or ``"precision"`` per contact.
    points, normals : ndarray, shape (n, 3)
        Contacts and outward normals, world frame, metres.
    points_object, normals_object : ndarray, shape (n, 3)
        The same in the object frame.
    quality : float
        Ferrari-Canny epsilon of the contact set (0: not force closure).
    solution : Solution
        The solver's answer (``feasible`` is True).
    collision_free : bool or None
        Whether the hand in this configuration is free of collisions with the
        object and itself; None when the build does not check collisions.
    collisions : list of Collision
        The collisions found (empty when free or not checked).
    """

    rank: int
    candidate: int
    fingers: list[str]
    grasp: list[str]
    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    points_object: NDArray[np.float64]
    normals_object: NDArray[np.float64]
    quality: float
    solution: Solution
    collision_free: bool | None
    collisions: list[Collision] = field(default_factory=list)


@dataclass(frozen=True)
class PlanResult:
    """The outcome of :func:`plan`.

    Attributes
    ----------
    grasps : list of PlannedGrasp
        At most ``top`` verified grasps, best first (may be empty).
    hand : Hand
        The hand.
    mesh : SurfaceMesh
        The object, object frame.
    object_pose : ndarray, shape (4, 4)
        ``X_WO``, world <- object.
    fingers, grasp : list of str
        The fingers and grasp type of each contact.
    seed : int
        Seed of sampling and solving.
    friction : float
        Friction coefficient of the quality.
    candidates : int
        Contact sets solved.
    force_closure : int
        How many of them are force closure.
    feasible : int
        How many solved to a verified configuration.
    collision_checked : bool
        Whether collisions were checked.
    collision_free : int
        How many verified configurations are collision free (0 if not checked).
    timings : dict of str to float
        Seconds spent: ``"contacts"``, ``"solve"``, ``"total"``.
    """

    grasps: list[PlannedGrasp]
    hand: Hand
    mesh: SurfaceMesh
    object_pose: NDArray[np.float64]
    fingers: list[str]
    grasp: list[str]
    seed: int
    friction: float
    candidates: int
    force_closure: int
    feasible: int
    collision_checked: bool
    collision_free: int
    timings: dict[str, float]


def _check_fingers(hand: Hand, fingers: Sequence[str]) -> list[str]:
    names = list(fingers)
    if not MIN_CONTACTS <= len(names) <= MAX_CONTACTS:
        raise OptionError(
            f"plan needs {MIN_CONTACTS} to {MAX_CONTACTS} fingers, got {len(names)}: {names}"
        )
    unknown = [f for f in names if f not in hand.finger_names]
    if unknown:
        raise UnknownNameError(
            f"unknown finger(s) {unknown} for hand {hand.name!r}; "
            f"its fingers are {hand.finger_names}"
        )
    if len(set(names)) != len(names):
        raise RepeatedFingerError(f"a finger is named twice in {names}")
    return names


def _check_grasp(grasp: str | Sequence[str], n: int) -> list[str]:
    kinds = [grasp] * n if isinstance(grasp, str) else list(grasp)
    if len(kinds) != n:
        raise OptionError(f"{len(kinds)} grasp types given for {n} fingers")
    bad = [k for k in kinds if k not in GRASP_TYPES]
    if bad:
        raise UnknownNameError(f"unknown grasp type(s) {bad}; known: {list(GRASP_TYPES)}")
    return kinds


def _with_reversed_rows(sets: ContactSets) -> tuple[NDArray[np.float64], ...]:
    """Interleave each set with its contacts 1..n-1 reversed (the fingers' order is unknown)."""
    order = [0, *range(sets.points.shape[1] - 1, 0, -1)]
    points = np.stack([sets.points, sets.points[:, order]], axis=1).reshape(
        -1, *sets.points.shape[1:]
    )
    normals = np.stack([sets.normals, sets.normals[:, order]], axis=1).reshape(
        -1, *sets.normals.shape[1:]
    )
    return points, normals, np.repeat(sets.quality, 2)


def solution_collisions(sol: Solution) -> tuple[bool | None, list[Collision]]:
    """Return a solution's collision verdict (None: not checked) and its collisions."""
    verdict = sol.collision_free
    found = [
        Collision(
            link=str(c.link),
            other=str(c.other),
            depth=float(c.depth),
            point=(float(c.point[0]), float(c.point[1]), float(c.point[2])),
        )
        for c in sol.collisions
    ]
    return verdict, found


def plan(
    mesh: SurfaceMesh,
    hand: Hand,
    fingers: Sequence[str],
    grasp: str | Sequence[str] = "pinch",
    *,
    top: int = 5,
    seed: int = 0,
    object_pose: ArrayLike | None = None,
    candidates: int = DEFAULT_CANDIDATES,
    friction: float = 0.5,
    samples: int = 2000,
    options: SolveOptions | None = None,
    avoid_collisions: bool = False,
    collision_depth: str = "first",
    threads: int | None = None,
    progress: Progress | None = None,
) -> PlanResult:
    """Plan grasps of an object: ranked, verified hand configurations.

    Parameters
    ----------
    mesh : pinchgrasp.Mesh
        The object, object frame ``O``, metres.
    hand : Hand
        The hand.
    fingers : sequence of str
        The fingers that touch the object, 2 to 5; the first one opposes the
        others (the thumb).
    grasp : str or sequence of str
        ``"pinch"`` or ``"precision"``, for all contacts or one per finger.
    top : int
        Grasps returned at most.
    seed : int
        Seed of the contact sampling and of the solves; the same inputs and seed
        give the same result.
    object_pose : array_like, shape (4, 4), optional
        ``X_WO``, the object in the world; the identity if None.
    candidates : int
        Contact sets sampled and solved (times two for three or more fingers:
        both orders of the side-by-side contacts).
    friction : float
        Friction coefficient of the contact sampling and the quality.
    samples : int
        Surface points sampled to form contact sets from.
    options : SolveOptions, optional
        Solver settings.
    avoid_collisions : bool
        Ask the solver to push the hand out of the object (slower: on the YCB
        scans, a median 1-6 times the check-only solve for the DLR Hand II's
        thumb-index pinches, up to 18 times for the URDF hands' meshes; see
        docs/collisions.md). Without it collisions are only checked, and the verdict ranks
        the grasps; either way a collision-free grasp ranks first.
    collision_depth : str
        ``"first"`` or ``"deepest"``: the depth (m) each grasp's collisions
        report, as in ``pinchgrasp.solve`` (the first penetration found in each
        link shape, a lower bound, or the deepest, dearer). The grasps found and
        their ranking do not depend on it.
    threads : int, optional
        Solver threads; None uses every core. The result does not depend on it.
    progress : callable, optional
        ``progress(done, total)`` during the solves.

    Returns
    -------
    PlanResult
        The best `top` verified grasps and the counts of each stage.

    Raises
    ------
    OptionError
        Fewer than 2 or more than 5 fingers, ``top`` or ``candidates`` < 1, bad
        friction or sample count.
    UnknownNameError, RepeatedFingerError
        Bad finger names or grasp types.
    ShapeError, NonFiniteError, TransformError
        A malformed mesh or object pose.
    """
    t0 = time.perf_counter()
    names = _check_fingers(hand, fingers)
    kinds = _check_grasp(grasp, len(names))
    if top < 1 or candidates < 1:
        raise OptionError(f"top and candidates must be >= 1, got {top} and {candidates}")
    x_wo = rigid_transform(object_pose)
    tris = triangles(mesh)
    radii = {s.name: s.radius for s in hand.finger_specs}
    side_by_side = 2.0 * max(radii[f] for f in names[1:])
    sets = contact_sets_on(
        tris,
        len(names),
        candidates,
        seed=seed,
        friction=friction,
        samples=samples,
        min_separation=DEFAULT_MIN_SEPARATION,
        side_spacing=side_by_side,
    )
    if len(names) > MIN_CONTACTS:
        points_o, normals_o, quality = _with_reversed_rows(sets)
    else:
        points_o, normals_o, quality = sets.points, sets.normals, sets.quality
    t_contacts = time.perf_counter()
    points_w = transform_points(x_wo, points_o)
    normals_w = transform_directions(x_wo, normals_o)
    extra: dict[str, Any] = {
        "obstacles": [(mesh, x_wo)],
        "avoid_collisions": avoid_collisions,
        "collision_depth": collision_depth,
    }
    batch = solve_batch(
        hand,
        points_w,
        normals_w,
        fingers=names,
        grasp=kinds,
        seed=seed,
        threads=threads,
        options=options,
        progress=progress,
        **extra,
    )
    t_solve = time.perf_counter()
    found: list[tuple[tuple[int, float, float, int], int, bool | None, list[Collision]]] = []
    for i, sol in enumerate(batch.solutions):
        if sol is None or not sol.feasible:
            continue
        verdict, hits = solution_collisions(sol)
        margin = float(sol.criteria.get("min_joint_margin", 0.0))
        key = (_COLLISION_RANK[verdict], -float(quality[i]), -margin, i)
        found.append((key, i, verdict, hits))
    found.sort(key=lambda item: item[0])
    grasps = []
    for rank, (_, i, verdict, hits) in enumerate(found[:top]):
        sol = batch.solutions[i]
        assert sol is not None  # filtered above
        grasps.append(
            PlannedGrasp(
                rank=rank,
                candidate=i,
                fingers=names,
                grasp=kinds,
                points=points_w[i],
                normals=normals_w[i],
                points_object=points_o[i],
                normals_object=normals_o[i],
                quality=float(quality[i]),
                solution=sol,
                collision_free=verdict,
                collisions=hits,
            )
        )
    t_end = time.perf_counter()
    return PlanResult(
        grasps=grasps,
        hand=hand,
        mesh=mesh,
        object_pose=x_wo,
        fingers=names,
        grasp=kinds,
        seed=seed,
        friction=friction,
        candidates=len(quality),
        force_closure=int((quality > 0.0).sum()),
        feasible=len(found),
        collision_checked=True,
        collision_free=sum(1 for item in found if item[2] is True),
        timings={
            "contacts": t_contacts - t0,
            "solve": t_solve - t_contacts,
            "total": t_end - t0,
        },
    )
