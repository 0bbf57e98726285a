"""``validate``: simulate many grasps of one hand on one object, in parallel over processes."""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pinchgrasp._core import Hand, OptionError, ShapeError, Solution
from pinchgrasp._core import squeeze as core_squeeze
from pinchgrasp.mesh import Mesh
from pinchgrasp.sim.contacts import Contacts, contacts_of
from pinchgrasp.sim.result import GraspResult
from pinchgrasp.sim.scene import Scene, build_scene
from pinchgrasp.sim.settings import Criteria, ObjectSettings, SimSettings
from pinchgrasp.sim.trial import Simulator, Trial, compile_scene

__all__ = ["validate"]

#: A grasp to validate: a Solution, or a wrist ``X_WH`` (4, 4) and joint values.
Grasp = Union[Solution, tuple[ArrayLike, Mapping[str, float]]]

#: Grasps sent to a worker at a time (and the granularity of progress reports).
CHUNK = 8


def validate(
    hand: Hand,
    mesh: Mesh,
    solutions: Sequence[Grasp],
    *,
    object_pose: ArrayLike | None = None,
    contacts: Sequence[Contacts | None] | None = None,
    workers: int | None = None,
    criteria: Criteria | None = None,
    obj: ObjectSettings | None = None,
    settings: SimSettings | None = None,
    decompose: str = "auto",
    progress: Callable[[int, int], object] | None = None,
) -> list[GraspResult]:
    """Simulate each grasp in MuJoCo and report whether it holds the object.

    Each grasp is squeezed (servo targets pressing every contact
    ``settings.squeeze_depth`` further in, from the core's finger Jacobians),
    then the object is pushed by ``force_acceleration * mass`` along +x, -x,
    +y, -y, +z, -z (world frame) in turn; see :mod:`pinchgrasp.sim.trial`.
    Results are deterministic: identical across runs and worker counts.

    Parameters
    ----------
    hand : Hand
        The hand.
    mesh : Mesh
        The object, object frame ``O``, metres.
    solutions : sequence of Solution or (wrist, joints)
        The grasps: Solutions (e.g. of ``solve_batch`` with the object as an
        obstacle at `object_pose`), or pairs of a wrist pose ``X_WH`` ((4, 4),
        metres) and a mapping of joint name -> value (rad or m).
    object_pose : array_like, shape (4, 4), optional
        ``X_WO``, the object in the world; identity if None.
    contacts : sequence, optional
        Per grasp, ``(points (n, 3), outward normals (n, 3), finger names)``
        (world frame, metres) to squeeze, or None to read them off the
        Solution (:func:`pinchgrasp.sim.contacts.contacts_of`). Required for
        (wrist, joints) pairs.
    workers : int, optional
        Worker processes (one compiled model each); None: ``os.cpu_count()``;
        1 runs in this process.
    criteria : Criteria, optional
        When a grasp holds; DexGraspBench's defaults if None.
    obj : ObjectSettings, optional
        Mass and friction; 0.1 kg, 0.6 and 0.02 if None.
    settings : SimSettings, optional
        Squeeze depth, force, schedule and servo gains.
    decompose : {"auto", "hull", "coacd"}
        The object's convex pieces (:func:`pinchgrasp.sim.convex_pieces.convex_pieces`).
    progress : callable, optional
        Called as ``progress(done, total)`` after each chunk of grasps.

    Returns
    -------
    list of GraspResult
        One per grasp, input order.

    Notes
    -----
    With ``workers > 1`` the workers are spawned: the calling program's ``__main__``
    must be importable and guarded by ``if __name__ == "__main__":``, as for any
    spawn pool; each worker compiles the scene once (seconds), so batch the grasps
    of one object into one call.

    Raises
    ------
    ShapeError
        For `contacts` of another length than `solutions`, or a bad pose.
    OptionError
        For ``workers < 1``, or a (wrist, joints) pair without contacts.
    SimDependencyError
        When MuJoCo (or, for a non-convex object, CoACD) is not installed.
    SimModelError
        When MuJoCo rejects the model built for the hand and the object.
    """
    criteria, obj, settings = (
        criteria or Criteria(),
        obj or ObjectSettings(),
        settings or SimSettings(),
    )
    x_wo = np.eye(4) if object_pose is None else _pose(object_pose, "object_pose")
    if contacts is not None and len(contacts) != len(solutions):
        raise ShapeError(f"contacts: expected {len(solutions)} entries, got {len(contacts)}")
    if workers is not None and workers < 1:
        raise OptionError(f"workers must be >= 1, got {workers}")
    scene = build_scene(hand, mesh, settings=settings, obj=obj, decompose=decompose)
    trials = [
        _trial(hand, mesh, g, None if contacts is None else contacts[i], x_wo, settings)
        for i, g in enumerate(solutions)
    ]
    n_workers = min(workers or os.cpu_count() or 1, max(1, len(trials)))
    chunks = [trials[i : i + CHUNK] for i in range(0, len(trials), CHUNK)]
    results: list[GraspResult] = []
    if n_workers == 1:
        simulator = Simulator(scene, settings, criteria)
        for chunk in chunks:
            results.extend(simulator.run(t) for t in chunk)
            _report(progress, len(results), len(trials))
        return results
    compile_scene(scene)  # a model MuJoCo rejects fails here, not in every worker
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(
        n_workers,
        mp_context=context,
        initializer=_init_worker,
        initargs=(scene, settings, criteria),
    ) as pool:
        for part in pool.map(_run_chunk, chunks):
            results.extend(part)
            _report(progress, len(results), len(trials))
    return results


def _trial(
    hand: Hand,
    mesh: Mesh,
    grasp: Grasp,
    given: Contacts | None,
    x_wo: NDArray[np.float64],
    settings: SimSettings,
) -> Trial:
    """Return the servo targets (solved and squeezed) and poses of one grasp."""
    if isinstance(grasp, Solution):
        wrist, joints = grasp.wrist, grasp.joints
        points, normals, fingers = (
            given if given is not None else contacts_of(hand, mesh, grasp, x_wo)
        )
    else:
        wrist, joints = _pose(grasp[0], "wrist"), dict(grasp[1])
        if given is None:
            raise OptionError("a (wrist, joints) grasp needs its contacts: pass contacts=")
        points, normals, fingers = given
    squeezed = core_squeeze(
        hand, wrist, joints, points, normals, list(fingers), depth=settings.squeeze_depth
    )
    start_joints = {
        name: float(joints.get(name, squeezed["joints"][name])) for name in hand.joint_names
    }
    return Trial(
        wrist=np.asarray(wrist, dtype=np.float64),
        joints=start_joints,
        start=np.array([start_joints[n] for n in hand.dof_names]),
        squeeze=np.array([squeezed["joints"][n] for n in hand.dof_names]),
        object_pose=x_wo,
        squeeze_depths=tuple(float(d) for d in squeezed["depths"]),
    )


def _pose(value: ArrayLike, what: str) -> NDArray[np.float64]:
    """Return `value` as a (4, 4) float64 pose, or raise ShapeError."""
    m = np.asarray(value, dtype=np.float64)
    if m.shape != (4, 4):
        raise ShapeError(f"{what}: expected shape (4, 4), got {m.shape}")
    return m


def _report(progress: Callable[[int, int], object] | None, done: int, total: int) -> None:
    if progress is not None:
        progress(done, total)


_WORKER: dict[str, Any] = {}


def _init_worker(scene: Scene, settings: SimSettings, criteria: Criteria) -> None:
    """Compile this worker's model once."""
    _WORKER["sim"] = Simulator(scene, settings, criteria)


def _run_chunk(chunk: list[Trial]) -> list[GraspResult]:
    """Simulate a chunk of grasps in this worker's model."""
    simulator: Simulator = _WORKER["sim"]
    return [simulator.run(t) for t in chunk]
