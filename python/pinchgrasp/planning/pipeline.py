"""The one pipeline from an object mesh to solved grasps, shared by ``plan`` and ``dataset``.

Steps, each a function:

1. :func:`sample_candidates`: contact sets on the mesh (object frame ``O``), scored
   by the Ferrari-Canny epsilon; for three or more fingers each set is also tried
   with its side-by-side contacts in reverse order (which finger lands on which of
   them is not known), and those contacts are at least two fingertip radii apart;
2. :func:`solve_candidates`: the sets placed in the world by ``X_WO`` and solved in
   one :func:`pinchgrasp.solve_batch` (all cores, candidate ``i`` with seed
   ``seed + i``), the object an obstacle: collisions avoided by default, or only
   checked;
3. :func:`stage_counts`: how many candidates pass each stage (force closure,
   verified, collision free).

Ranking (``plan``) and rows (``dataset``) are their callers' business.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from pinchgrasp._core import BatchResult, Hand, OptionError, SolveOptions, solve_batch
from pinchgrasp.mesh import Mesh
from pinchgrasp.planning._mesh import Triangles
from pinchgrasp.planning.contacts import DEFAULT_MIN_SEPARATION, MIN_CONTACTS, contact_sets_on
from pinchgrasp.planning.transforms import transform_directions, transform_points

__all__ = [
    "COLLISION_DEPTHS",
    "PIPELINE_RESTARTS",
    "Candidates",
    "StageCounts",
    "pipeline_options",
    "sample_candidates",
    "solve_candidates",
    "stage_counts",
]

#: The depths a colliding link reports (``collision_depth`` of :func:`pinchgrasp.solve`).
COLLISION_DEPTHS = ("first", "deepest")

#: Restarts per contact set when the caller gives no options (the solver's own default
#: is 40). A set that needs more rarely becomes collision free, and the pipeline has more
#: sets to try: fewer restarts trade a point of yield for about twice the rate
#: (docs/planning.md).
PIPELINE_RESTARTS = 16

Progress = Callable[[int, int], object]


@dataclass(frozen=True)
class Candidates:
    """Contact sets to solve, object frame ``O``.

    Attributes
    ----------
    points : ndarray, shape (K, n, 3)
        Contact points on the surface, metres.
    normals : ndarray, shape (K, n, 3)
        Outward unit normals at the points.
    quality : ndarray, shape (K,)
        Ferrari-Canny epsilon of each set (0: not force closure).
    """

    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    quality: NDArray[np.float64]

    def __len__(self) -> int:
        return len(self.quality)


@dataclass(frozen=True)
class StageCounts:
    """How many candidates pass each stage of the pipeline.

    Attributes
    ----------
    candidates : int
        Contact sets solved.
    force_closure : int
        Of those, force closure (epsilon > 0).
    verified : int
        Solved to a verified configuration (``Solution.feasible``).
    collision_free : int
        Verified and free of collisions with the object and itself.
    """

    candidates: int
    force_closure: int
    verified: int
    collision_free: int

    def summary(self) -> str:
        """One line: ``32 contact sets, 32 force closure, 30 verified, 29 collision free``."""
        return (
            f"{self.candidates} contact sets, {self.force_closure} force closure, "
            f"{self.verified} verified, {self.collision_free} collision free"
        )


def pipeline_options(options: SolveOptions | None) -> SolveOptions:
    """Return the solver settings of a pipeline run: `options`, or the pipeline's defaults.

    The defaults are :class:`~pinchgrasp.SolveOptions` with
    ``max_restarts=PIPELINE_RESTARTS``; given options are used as they are.
    """
    return SolveOptions(max_restarts=PIPELINE_RESTARTS) if options is None else options


def side_spacing(hand: Hand, fingers: Sequence[str]) -> float:
    """Return the side-by-side contacts' smallest distance: two fingertip radii, metres."""
    radii = {s.name: s.radius for s in hand.finger_specs}
    return 2.0 * max(radii[f] for f in fingers[1:])


def sample_candidates(
    tris: Triangles,
    hand: Hand,
    fingers: Sequence[str],
    count: int,
    *,
    seed: int,
    friction: float,
    samples: int,
) -> Candidates:
    """Return contact sets for `fingers` on the mesh, best first, object frame.

    Parameters
    ----------
    tris : Triangles
        The validated mesh (:func:`pinchgrasp.planning._mesh.triangles`).
    hand : Hand
        The hand (its fingertip radii space side-by-side contacts).
    fingers : sequence of str
        One finger per contact, 2 to 5; the first opposes the others.
    count : int
        Contact sets sampled (three or more fingers: each is tried in both orders of
        its side-by-side contacts, so up to ``2 * count`` candidates).
    seed : int
        Seed of the sampling.
    friction : float
        Coulomb friction coefficient of the sampling and the quality.
    samples : int
        Surface points sampled to form sets from.

    Returns
    -------
    Candidates
    """
    sets = contact_sets_on(
        tris,
        len(fingers),
        count,
        seed=seed,
        friction=friction,
        samples=samples,
        min_separation=DEFAULT_MIN_SEPARATION,
        side_spacing=side_spacing(hand, fingers),
    )
    candidates = Candidates(sets.points, sets.normals, sets.quality)
    if len(fingers) > MIN_CONTACTS:
        return _with_reversed_rows(candidates)
    return candidates


def _with_reversed_rows(sets: Candidates) -> Candidates:
    """Interleave each set with its contacts 1..n-1 reversed."""
    order = [0, *range(sets.points.shape[1] - 1, 0, -1)]

    def interleave(a: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.stack([a, a[:, order]], axis=1).reshape(-1, *a.shape[1:])

    return Candidates(interleave(sets.points), interleave(sets.normals), np.repeat(sets.quality, 2))


def solve_candidates(
    hand: Hand,
    candidates: Candidates,
    mesh: Mesh | None,
    x_wo: NDArray[np.float64],
    fingers: Sequence[str],
    grasp: Sequence[str],
    *,
    seed: int,
    options: SolveOptions | None,
    avoid_collisions: bool,
    collision_depth: str = "first",
    threads: int | None = None,
    progress: Progress | None = None,
) -> BatchResult:
    """Solve the candidates with the object as an obstacle.

    Parameters
    ----------
    hand : Hand
        The hand.
    candidates : Candidates
        Contact sets, object frame ``O``.
    mesh : pinchgrasp.Mesh or None
        The object, object frame, an obstacle of every solve; None: no obstacle, no
        collision check (``Solution.collision_free`` is None).
    x_wo : ndarray, shape (4, 4)
        The object in the world (``X_WO``); the solutions' wrists are ``X_WH``.
    fingers, grasp : sequence of str
        Finger and grasp type of each contact.
    seed : int
        Candidate ``i`` is solved with seed ``seed + i``.
    options : SolveOptions, optional
        Solver settings; None: :func:`pipeline_options`'s defaults.
    avoid_collisions : bool
        Push the hand out of the object (and its links apart) while solving; else only
        check the answers. Needs `mesh`.
    collision_depth : {"first", "deepest"}
        The depth (m) colliding links report (see :func:`pinchgrasp.solve`).
    threads : int, optional
        Solver threads; None uses every core. The answers do not depend on it.
    progress : callable, optional
        ``progress(done, total)`` during the solves.

    Returns
    -------
    BatchResult
        One solution per candidate, in order.
    """
    if mesh is None and avoid_collisions:
        raise OptionError("avoiding collisions needs the object")
    return solve_batch(
        hand,
        transform_points(x_wo, candidates.points),
        transform_directions(x_wo, candidates.normals),
        fingers=list(fingers),
        grasp=list(grasp),
        seed=seed,
        threads=threads,
        options=pipeline_options(options),
        progress=progress,
        obstacles=None if mesh is None else [(mesh, x_wo)],
        avoid_collisions=avoid_collisions,
        collision_depth="deepest" if collision_depth == "deepest" else "first",
    )


def stage_counts(candidates: Candidates, batch: BatchResult) -> StageCounts:
    """Return how many candidates pass each stage."""
    verified = [s for s in batch.solutions if s is not None and s.feasible]
    return StageCounts(
        candidates=len(candidates),
        force_closure=int((candidates.quality > 0.0).sum()),
        verified=len(verified),
        collision_free=sum(1 for s in verified if s.collision_free is True),
    )
