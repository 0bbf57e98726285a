"""What a picture shows: a hand in a configuration, the object, the contacts."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinchgrasp._core import Hand, OptionError
from pinchgrasp.planning._mesh import SurfaceMesh
from pinchgrasp.planning.plan import PlanResult
from pinchgrasp.planning.transforms import rigid_transform, transform_points

#: Colours of the contacts, by finger order (colour-blind-safe Okabe-Ito palette).
FINGER_COLOURS = ("#D55E00", "#0072B2", "#009E73", "#CC79A7", "#E69F00")
OBJECT_COLOUR = "#6f8fb0"
HAND_COLOUR = "#c8b49a"
PAD_COLOUR = "#8c6d4f"


@dataclass(frozen=True)
class Scene:
    """A hand configuration with its object and contacts, world frame ``W``, metres.

    Attributes
    ----------
    hand : Hand
        The hand.
    joints : dict of str to float
        Joint values, rad or m.
    wrist : ndarray, shape (4, 4)
        ``X_WH``.
    mesh : SurfaceMesh
        The object, object frame ``O``.
    object_pose : ndarray, shape (4, 4)
        ``X_WO``.
    points, normals : ndarray, shape (n, 3)
        Contacts and outward normals, world frame.
    fingers : list of str
        Finger of each contact.
    title : str
        First line of the picture's title.
    subtitle : str
        Second line (figures of the grasp).
    """

    hand: Hand
    joints: dict[str, float]
    wrist: NDArray[np.float64]
    mesh: SurfaceMesh
    object_pose: NDArray[np.float64]
    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    fingers: list[str]
    title: str = ""
    subtitle: str = ""
    object_name: str = field(default="object")

    def object_vertices(self) -> NDArray[np.float64]:
        """Return the object vertices in the world frame, shape (V, 3), metres."""
        return transform_points(self.object_pose, np.asarray(self.mesh.vertices, dtype=float))


def make_scene(
    hand: Hand,
    joints: Mapping[str, float],
    wrist: ArrayLike,
    mesh: SurfaceMesh,
    points: ArrayLike,
    normals: ArrayLike,
    fingers: list[str],
    *,
    object_pose: ArrayLike | None = None,
    title: str = "",
    subtitle: str = "",
) -> Scene:
    """Build a :class:`Scene` from plain values (world frame, metres)."""
    return Scene(
        hand=hand,
        joints=dict(joints),
        wrist=rigid_transform(wrist, "wrist"),
        mesh=mesh,
        object_pose=rigid_transform(object_pose),
        points=np.asarray(points, dtype=float).reshape(-1, 3),
        normals=np.asarray(normals, dtype=float).reshape(-1, 3),
        fingers=list(fingers),
        title=title,
        subtitle=subtitle,
        object_name=str(getattr(mesh, "name", "") or "object"),
    )


def scene_from_plan(result: PlanResult, rank: int = 0) -> Scene:
    """Return the scene of one planned grasp.

    Parameters
    ----------
    result : PlanResult
        A plan with at least ``rank + 1`` grasps.
    rank : int
        Which grasp (0: the best).

    Returns
    -------
    Scene

    Raises
    ------
    OptionError
        When the plan has no grasp of that rank.
    """
    if not 0 <= rank < len(result.grasps):
        raise OptionError(f"the plan has {len(result.grasps)} grasps; no rank {rank}")
    g = result.grasps[rank]
    sol = g.solution
    name = str(getattr(result.mesh, "name", "") or "object")
    collision = {True: "collision free", False: "in collision", None: "collisions not checked"}
    title = f"{result.hand.name}: {'-'.join(g.fingers)} {'/'.join(sorted(set(g.grasp)))} on {name}"
    subtitle = (
        f"grasp {rank + 1} of {len(result.grasps)}; quality {g.quality:.4f}; "
        f"max contact error {sol.max_position_error * 1e3:.2f} mm; "
        f"{'verified' if sol.feasible else 'not verified'}; {collision[g.collision_free]}"
    )
    return make_scene(
        result.hand,
        sol.joints,
        sol.wrist,
        result.mesh,
        g.points,
        g.normals,
        g.fingers,
        object_pose=result.object_pose,
        title=title,
        subtitle=subtitle,
    )
