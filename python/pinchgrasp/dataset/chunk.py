"""One work unit: sample contact sets on the object, solve them, keep the verified grasps.

This is the function every engine runs, in the driver (``engine="local"``) or in a Ray
worker (``engine="ray"``); its rows depend on the unit and the spec alone. pyarrow and
the planning module (scipy) are imported on first use, so that importing
:mod:`pinchgrasp.dataset` (the command line does) stays light.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from pinchgrasp._core import solve_batch
from pinchgrasp.dataset.plan import DatasetSpec, WorkUnit
from pinchgrasp.dataset.schema import grasp_schema
from pinchgrasp.mesh import Mesh

__all__ = ["CHUNK_COUNTS", "chunk_counts", "solve_chunk"]


#: Schema metadata key of a chunk's counts (JSON: candidates, feasible, colliding).
CHUNK_COUNTS = b"pinchgrasp.chunk"


def chunk_counts(table: Any) -> dict[str, int]:
    """Return the counts :func:`solve_chunk` attached to its table.

    Returns
    -------
    dict
        ``candidates`` (contact sets solved), ``feasible`` (verified by the solver) and
        ``colliding`` (of those, rejected by the collision check).
    """
    raw = (table.schema.metadata or {}).get(CHUNK_COUNTS)
    if raw is None:
        return {"candidates": 0, "feasible": table.num_rows, "colliding": 0}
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
        ``spec.check_collisions``), in candidate order;
        :func:`~pinchgrasp.dataset.schema.grasp_schema`, with the chunk's counts in the
        schema metadata (:func:`chunk_counts`).

    Raises
    ------
    OptionError
        The spec checks collisions and this process's build cannot.
    """
    import pyarrow as pa

    from pinchgrasp.planning.contacts import candidate_contact_sets  # scipy: imported on use

    hand = spec.hand
    sets = candidate_contact_sets(
        mesh,
        len(spec.fingers),
        unit.count,
        seed=unit.seed,
        friction=spec.friction,
        samples=spec.samples,
    )
    schema = grasp_schema(hand.joint_names)
    if len(sets) == 0:
        return _with_counts(schema.empty_table(), 0, 0, 0)
    extra: dict[str, Any] = {}
    if spec.check_collisions:
        extra = {"obstacles": [(mesh, np.eye(4))], "avoid_collisions": spec.avoid_collisions}
    result = solve_batch(
        hand,
        sets.points,
        sets.normals,
        fingers=list(spec.fingers),
        grasp=list(spec.grasp),
        seed=unit.seed,
        threads=threads,
        options=spec.options,
        **extra,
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
        rows["wrist_quaternion"].append(sol.to_dict()["wrist_quaternion"])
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
        rows["collision_free"].append(sol.collision_free if spec.check_collisions else None)
    table = pa.Table.from_pydict(rows, schema=schema)
    return _with_counts(table, len(sets), feasible, colliding)


def _with_counts(table: Any, candidates: int, feasible: int, colliding: int) -> Any:
    """Attach a chunk's counts to its table's schema metadata."""
    meta = dict(table.schema.metadata or {})
    meta[CHUNK_COUNTS] = json.dumps(
        {"candidates": candidates, "feasible": feasible, "colliding": colliding}
    ).encode()
    return table.replace_schema_metadata(meta)
