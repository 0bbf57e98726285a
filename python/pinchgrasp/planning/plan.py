"""From an object mesh to ranked, verified grasps: sample, solve, rank.

:func:`plan` runs the pipeline of :mod:`pinchgrasp.planning.pipeline` (contact sets
on the mesh, placed in the world with ``object_pose`` ``X_WO``, solved in one batch
with the object as an obstacle, collisions avoided unless ``avoid_collisions`` is
False) and ranks the verified solutions (``Solution.feasible``): collision free
first, then higher quality, then larger smallest joint margin; the first ``top``
are returned. A colliding grasp never ranks above a collision-free one.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinchgrasp._core import (
    Collision,
    Hand,
    OptionError,
    RepeatedFingerError,
    Solution,
    SolveOptions,
    UnknownNameError,
)
from pinchgrasp.mesh import Mesh
from pinchgrasp.planning._mesh import triangles
from pinchgrasp.planning.contacts import MAX_CONTACTS, MIN_CONTACTS
from pinchgrasp.planning.pipeline import (
    COLLISION_DEPTHS,
    StageCounts,
    sample_candidates,
    solve_candidates,
    stage_counts,
)
from pinchgrasp.planning.transforms import rigid_transform, transform_directions, transform_points

if TYPE_CHECKING:
    from pinchgrasp.sim import GraspResult

#: Default number of candidate contact sets solved.
DEFAULT_CANDIDATES = 32

#: Grasp types the solver knows.
GRASP_TYPES = ("pinch", "precision")

#: Order of the collision verdicts in the ranking: free, unknown (no check), colliding.
_COLLISION_RANK = {True: 0, None: 1, False: 2}

#: The key a verified solution is ranked by (smallest first).
_RankKey = tuple[int, int, float, float, int]

Progress = Callable[[int, int], object]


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
    simulation : pinchgrasp.sim.GraspResult or None
        Whether the grasp held the object in MuJoCo (``plan(simulate=True)``); None when
        not simulated.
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
    simulation: GraspResult | None = None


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
        Whether collisions were checked (always, since the object is an obstacle).
    collision_free : int
        How many verified configurations are collision free.
    collisions_avoided : bool
        Whether the solver pushed the hand out of the object (``avoid_collisions``), or
        only checked its answers.
    timings : dict of str to float
        Seconds spent: ``"contacts"``, ``"solve"``, ``"total"``.
    """

    grasps: list[PlannedGrasp]
    hand: Hand
    mesh: Mesh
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
    collisions_avoided: bool
    timings: dict[str, float]

    @property
    def stages(self) -> StageCounts:
        """The counts of each stage (candidates, force closure, verified, collision free)."""
        return StageCounts(self.candidates, self.force_closure, self.feasible, self.collision_free)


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


def solution_collisions(sol: Solution) -> tuple[bool | None, list[Collision]]:
    """Return a solution's collision verdict (None: not checked) and its collisions."""
    return sol.collision_free, list(sol.collisions)


def plan(
    mesh: Mesh,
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
    avoid_collisions: bool = True,
    collision_depth: str = "first",
    threads: int | None = None,
    progress: Progress | None = None,
    simulate: bool = False,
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
        Solver settings; None: ``SolveOptions(max_restarts=16)``
        (:data:`~pinchgrasp.planning.pipeline.PIPELINE_RESTARTS`).
    avoid_collisions : bool
        Push the hand out of the object (and its links apart) while solving, the
        default; False only checks the answers for collisions (faster, but on most
        objects every pinch then collides). Either way a collision-free grasp ranks
        above a colliding one (docs/collisions.md).
    collision_depth : str
        ``"first"`` or ``"deepest"``: the depth (m) each grasp's collisions
        report, as in ``pinchgrasp.solve`` (the first penetration found in each
        link shape, a lower bound, or the deepest, dearer). The grasps found and
        their ranking do not depend on it.
    threads : int, optional
        Solver threads; None uses every core. The result does not depend on it.
    progress : callable, optional
        ``progress(done, total)`` during the solves.
    simulate : bool
        Test every verified collision-free grasp in MuJoCo (:func:`pinchgrasp.sim.validate`,
        the ``sim`` extra, DexGraspBench's criteria) and rank the held ones first.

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
    ShapeError, MeshError, NonFiniteError, TransformError
        A malformed mesh or object pose.
    """
    t0 = time.perf_counter()
    names = _check_fingers(hand, fingers)
    kinds = _check_grasp(grasp, len(names))
    if top < 1 or candidates < 1:
        raise OptionError(f"top and candidates must be >= 1, got {top} and {candidates}")
    if collision_depth not in COLLISION_DEPTHS:
        raise OptionError(
            f"collision_depth must be one of {COLLISION_DEPTHS}, got {collision_depth!r}"
        )
    x_wo = rigid_transform(object_pose)
    sets = sample_candidates(
        triangles(mesh), hand, names, candidates, seed=seed, friction=friction, samples=samples
    )
    t_contacts = time.perf_counter()
    batch = solve_candidates(
        hand,
        sets,
        mesh,
        x_wo,
        names,
        kinds,
        seed=seed,
        options=options,
        avoid_collisions=avoid_collisions,
        collision_depth=collision_depth,
        threads=threads,
        progress=progress,
    )
    t_solve = time.perf_counter()
    held = _simulate(hand, mesh, x_wo, batch.solutions, threads) if simulate else {}
    ranked = _ranked(batch.solutions, sets.quality, held)
    points_w = transform_points(x_wo, sets.points)
    normals_w = transform_directions(x_wo, sets.normals)
    grasps = []
    for rank, (_, i) in enumerate(ranked[:top]):
        sol = batch.solutions[i]
        assert sol is not None  # _ranked keeps verified solutions only
        verdict, hits = solution_collisions(sol)
        grasps.append(
            PlannedGrasp(
                rank=rank,
                candidate=i,
                fingers=names,
                grasp=kinds,
                points=points_w[i],
                normals=normals_w[i],
                points_object=sets.points[i],
                normals_object=sets.normals[i],
                quality=float(sets.quality[i]),
                solution=sol,
                collision_free=verdict,
                collisions=hits,
                simulation=held.get(i),
            )
        )
    counts = stage_counts(sets, batch)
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
        candidates=counts.candidates,
        force_closure=counts.force_closure,
        feasible=counts.verified,
        collision_checked=True,
        collision_free=counts.collision_free,
        collisions_avoided=avoid_collisions,
        timings={
            "contacts": t_contacts - t0,
            "solve": t_solve - t_contacts,
            **({"simulate": t_end - t_solve} if simulate else {}),
            "total": t_end - t0,
        },
    )


def _simulate(
    hand: Hand,
    mesh: Mesh,
    x_wo: NDArray[np.float64],
    solutions: Sequence[Solution | None],
    threads: int | None,
) -> dict[int, GraspResult]:
    """Simulate the verified collision-free solutions; candidate index -> GraspResult."""
    from pinchgrasp._extras import require

    require("mujoco", "sim", "simulate")
    from pinchgrasp.sim import validate

    chosen = {
        i: s for i, s in enumerate(solutions) if s is not None and s.feasible and s.collision_free
    }
    results = validate(hand, mesh, list(chosen.values()), object_pose=x_wo, workers=threads)
    return dict(zip(chosen, results))


def _ranked(
    solutions: Sequence[Solution | None],
    quality: NDArray[np.float64],
    held: dict[int, GraspResult],
) -> list[tuple[_RankKey, int]]:
    """Return the verified solutions' rank keys and indices, best first.

    Collision free before unknown before colliding, then held in simulation before not
    simulated before dropped (`held`: candidate index -> GraspResult), then higher
    quality, then larger smallest joint margin, then lower candidate index.
    """
    found = []
    for i, sol in enumerate(solutions):
        if sol is None or not sol.feasible:
            continue
        margin = float(sol.criteria.get("min_joint_margin", 0.0))
        simulated = 1 if i not in held else (0 if held[i].held else 2)
        key = (_COLLISION_RANK[sol.collision_free], simulated, -float(quality[i]), -margin, i)
        found.append((key, i))
    found.sort()
    return found
