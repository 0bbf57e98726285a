"""One work unit: sample contact sets on the object, solve them, keep the verified grasps.

This is the function every engine runs, in the driver (``engine="local"``) or in a Ray
worker (``engine="ray"``); its rows depend on the unit and the spec alone. pyarrow and
the planning modules are imported on first use, so that importing
:mod:`pinchgrasp.dataset` (the command line does) stays light.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from pinchgrasp._core import Hand, Solution
from pinchgrasp.dataset.plan import DatasetSpec, WorkUnit
from pinchgrasp.dataset.schema import grasp_schema
from pinchgrasp.mesh import Mesh

__all__ = ["CHUNK_COUNTS", "chunk_counts", "solve_chunk"]


#: Schema metadata key of a chunk's counts (JSON: candidates, force_closure, feasible,
#: colliding).
CHUNK_COUNTS = b"pinchgrasp.chunk"

#: The counts of a chunk, in the order of the pipeline's stages.
_COUNT_KEYS = ("candidates", "force_closure", "feasible", "colliding")


def chunk_counts(table: Any) -> dict[str, int]:
    """Return the counts :func:`solve_chunk` attached to its table.

    Returns
    -------
    dict
        ``candidates`` (contact sets solved), ``force_closure`` (of those, force
        closure), ``feasible`` (verified by the solver) and ``colliding`` (of those,
        found colliding by the collision check).
    """
    raw = (table.schema.metadata or {}).get(CHUNK_COUNTS)
    if raw is None:
        return {"candidates": 0, "force_closure": 0, "feasible": table.num_rows, "colliding": 0}
    counts: dict[str, int] = json.loads(raw)
    return counts


def solve_chunk(spec: DatasetSpec, unit: WorkUnit, mesh: Mesh, threads: int | None = None) -> Any:
    """Compute the rows of one work unit.

    Parameters
    ----------
    spec : DatasetSpec
        The dataset's settings.
    unit : WorkUnit
        The object and chunk; ``unit.seed`` seeds the contact sampling, and candidate
        ``i`` is solved with seed ``unit.seed + i``.
    mesh : Mesh
        The object's mesh, object frame ``O`` (which is the solve's world frame), metres.
    threads : int, optional
        Solver threads; None uses every core. The rows do not depend on it.

    Returns
    -------
    pyarrow.Table
        One row per verified grasp (feasible, and collision free when
        ``spec.check_collisions`` unless ``spec.keep_colliding``), in candidate order;
        :func:`~pinchgrasp.dataset.schema.grasp_schema`, with the chunk's counts in the
        schema metadata (:func:`chunk_counts`).

    Raises
    ------
    OptionError
        The spec checks collisions and this process's build cannot.
    """
    import pyarrow as pa

    from pinchgrasp.planning._mesh import triangles
    from pinchgrasp.planning.pipeline import sample_candidates, solve_candidates
    from pinchgrasp.planning.transforms import wrist_quaternion

    hand = spec.hand
    sets = sample_candidates(
        triangles(mesh),
        hand,
        spec.fingers,
        unit.count,
        seed=unit.seed,
        friction=spec.friction,
        samples=spec.samples,
    )
    schema = grasp_schema(hand.joint_names, simulated=spec.simulate)
    if len(sets) == 0:
        return _with_counts(schema.empty_table(), {})
    result = solve_candidates(
        hand,
        sets,
        mesh if spec.check_collisions else None,
        np.eye(4),
        spec.fingers,
        spec.grasp,
        seed=unit.seed,
        options=spec.options,
        avoid_collisions=spec.avoid_collisions,
        threads=threads,
    )
    for error in result.errors:
        if error is not None:  # sampled sets are valid input: this is misuse or a bug
            raise error
    rows: dict[str, list[Any]] = {name: [] for name in schema.names}
    joints = result.joints
    wrists = result.wrists
    feasible = colliding = 0
    for i, sol in enumerate(result.solutions):
        if sol is None or not sol.feasible:
            continue
        feasible += 1
        if spec.check_collisions and sol.collision_free is not True:
            colliding += 1
            if not spec.keep_colliding:
                continue
        contacts = sol.contacts
        criteria = sol.criteria
        rows["object"].append(unit.source.name)
        rows["chunk"].append(unit.chunk)
        rows["candidate"].append(i)
        rows["seed"].append(unit.seed + i)
        rows["fingers"].append(list(spec.fingers))
        rows["grasp"].append(list(spec.grasp))
        rows["points"].append(sets.points[i].tolist())
        rows["normals"].append(sets.normals[i].tolist())
        rows["contact_quality"].append(float(sets.quality[i]))
        rows["wrist"].append(wrists[i].reshape(16).tolist())
        rows["wrist_quaternion"].append(wrist_quaternion(sol))
        rows["joints"].append(dict(zip(result.joint_names, joints[i].tolist())))
        rows["slides"].append([c.slide for c in contacts])
        rows["position_error"].append([c.position_error for c in contacts])
        rows["axis_dot"].append([c.axis_dot for c in contacts])
        rows["pad_dot"].append([c.pad_dot for c in contacts])
        rows["max_position_error"].append(sol.max_position_error)
        rows["iterations"].append(sol.iterations)
        rows["restarts"].append(sol.restarts)
        rows["min_joint_margin"].append(criteria["min_joint_margin"])
        rows["mean_joint_margin"].append(criteria["mean_joint_margin"])
        rows["max_normal_force"].append(list(criteria["max_normal_force"]))
        rows["collision_free"].append(sol.collision_free)
    if spec.simulate:
        kept = [result.solutions[i] for i in rows["candidate"]]
        _add_simulation(rows, hand, mesh, [s for s in kept if s is not None])
    table = pa.Table.from_pydict(rows, schema=schema)
    counts = {
        "candidates": len(sets),
        "force_closure": int((sets.quality > 0.0).sum()),
        "feasible": feasible,
        "colliding": colliding,
    }
    return _with_counts(table, counts)


def _add_simulation(
    rows: dict[str, list[Any]], hand: Hand, mesh: Mesh, solutions: list[Solution]
) -> None:
    """Fill the simulation columns: each row's grasp tested in MuJoCo in this process."""
    from pinchgrasp.sim import validate

    for r in validate(hand, mesh, solutions, workers=1):
        rows["held"].append(r.held)
        rows["displacement"].append(r.displacement)
        rows["rotation"].append(r.rotation)
        rows["failed_direction"].append(r.failed)


def _with_counts(table: Any, counts: dict[str, int]) -> Any:
    """Attach a chunk's counts (:func:`chunk_counts`; zeros where missing) to its table."""
    full = {
        key: counts.get(key, 0) for key in ("candidates", "force_closure", "feasible", "colliding")
    }
    meta = dict(table.schema.metadata or {})
    meta[CHUNK_COUNTS] = json.dumps(full).encode()
    return table.replace_schema_metadata(meta)
