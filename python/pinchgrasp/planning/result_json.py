"""JSON form of plan and solve results, and the JSON Schema that documents it.

The schema ships in the package: ``pinchgrasp/schemas/plan_result.schema.json``
(:func:`schema`). Its ``$defs/problem`` documents the problem files of
``pinchgrasp solve``. Every length is in metres, every angle in radians; points,
normals and the wrist pose are in the world frame ``W``, ``*_object`` fields in
the object frame ``O``.
"""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from pinchgrasp._core import Solution, __version__
from pinchgrasp.planning.plan import PlannedGrasp, PlanResult
from pinchgrasp.planning.transforms import wrist_quaternion

#: Identifies the document kind; bumped when the layout changes incompatibly.
FORMAT = "pinchgrasp.result"
FORMAT_VERSION = 1
UNITS = "m, rad"
FRAMES = (
    "W world, O object (mesh), H hand (URDF root link); X_AB is frame B in frame A; "
    "wrist = X_WH; points and normals in W unless named *_object"
)

SCHEMA_FILE = "plan_result.schema.json"


def schema() -> dict[str, Any]:
    """Return the JSON Schema of the result files (draft 2020-12), parsed."""
    text = (
        resources.files("pinchgrasp").joinpath("schemas").joinpath(SCHEMA_FILE).read_text("utf-8")
    )
    loaded: dict[str, Any] = json.loads(text)
    return loaded


def problem_schema() -> dict[str, Any]:
    """Return the JSON Schema of a ``pinchgrasp solve`` problem file."""
    full = schema()
    return {"$schema": full["$schema"], "$defs": full["$defs"], "$ref": "#/$defs/problem"}


def _finite(x: float) -> float | None:
    """JSON has no infinity: None for non-finite numbers."""
    return float(x) if math.isfinite(x) else None


def _criteria(sol: Solution) -> dict[str, Any]:
    c = sol.criteria
    return {
        "min_joint_margin": _finite(float(c["min_joint_margin"])),
        "mean_joint_margin": _finite(float(c["mean_joint_margin"])),
        "max_normal_force": [_finite(float(f)) for f in c["max_normal_force"]],
    }


def solution_entry(
    sol: Solution,
    points: np.ndarray,
    normals: np.ndarray,
    *,
    rank: int,
    candidate: int,
    seed: int,
    quality: float | None,
    collision_checked: bool,
    collision_free: bool | None,
    collisions: list[dict[str, Any]],
    points_object: np.ndarray | None = None,
    normals_object: np.ndarray | None = None,
) -> dict[str, Any]:
    """Return the JSON object of one solved contact set (see the schema's ``$defs/grasp``).

    Parameters
    ----------
    sol : Solution
        The solver's answer.
    points, normals : ndarray, shape (n, 3)
        The contacts solved for, world frame, metres.
    rank, candidate, seed : int
        Position in the result, index among the candidates, solve seed.
    quality : float or None
        Ferrari-Canny epsilon, None when not computed (no mesh).
    collision_checked : bool
        Whether collisions were checked.
    collision_free : bool or None
        The verdict, None when not checked.
    collisions : list of dict
        ``{"link", "other", "depth" (m), "point" (world, m)}`` per collision.
    points_object, normals_object : ndarray, shape (n, 3), optional
        The contacts in the object frame.

    Returns
    -------
    dict
    """
    wrist = np.asarray(sol.wrist, dtype=np.float64)
    contacts = []
    for k, report in enumerate(sol.contacts):
        entry: dict[str, Any] = {
            "finger": report.finger,
            "grasp": report.grasp,
            "point": [float(v) for v in points[k]],
            "normal": [float(v) for v in normals[k]],
        }
        if points_object is not None and normals_object is not None:
            entry["point_object"] = [float(v) for v in points_object[k]]
            entry["normal_object"] = [float(v) for v in normals_object[k]]
        entry.update(
            {
                "position_error": float(report.position_error),
                "axis_dot": float(report.axis_dot),
                "pad_dot": float(report.pad_dot),
                "slide": None if report.slide is None else float(report.slide),
                "position_ok": bool(report.position_ok),
                "orientation_ok": bool(report.orientation_ok),
                "pad_ok": bool(report.pad_ok),
                "ok": bool(report.ok),
            }
        )
        contacts.append(entry)
    return {
        "rank": rank,
        "candidate": candidate,
        "seed": seed,
        "feasible": bool(sol.feasible),
        "reason": sol.reason,
        "quality": None if quality is None else float(quality),
        "collision": {
            "checked": collision_checked,
            "free": collision_free,
            "collisions": collisions,
        },
        "contacts": contacts,
        "wrist": {
            "matrix": wrist.tolist(),
            "position": wrist[:3, 3].tolist(),
            "quaternion_xyzw": wrist_quaternion(sol),
        },
        "joints": {name: float(v) for name, v in sol.joints.items()},
        "max_position_error": float(sol.max_position_error),
        "criteria": _criteria(sol),
        "solution": _json_safe(sol.to_dict()),
    }


def _json_safe(value: Any) -> Any:
    """Replace non-finite floats (JSON has none) by None, recursively."""
    if isinstance(value, float):
        return _finite(value)
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    return value


def _grasp_entry(g: PlannedGrasp, seed: int, checked: bool) -> dict[str, Any]:
    entry = solution_entry(
        g.solution,
        g.points,
        g.normals,
        rank=g.rank,
        candidate=g.candidate,
        seed=seed + g.candidate,
        quality=g.quality,
        collision_checked=checked,
        collision_free=g.collision_free,
        collisions=[
            {"link": c.link, "other": c.other, "depth": c.depth, "point": list(c.point)}
            for c in g.collisions
        ],
        points_object=g.points_object,
        normals_object=g.normals_object,
    )
    if g.simulation is not None:
        entry["simulation"] = {
            "held": bool(g.simulation.held),
            "displacement": _finite(float(g.simulation.displacement)),
            "rotation": _finite(float(g.simulation.rotation)),
            "failed": g.simulation.failed,
        }
    return entry


def envelope(kind: str, metadata: dict[str, Any], grasps: list[dict[str, Any]]) -> dict[str, Any]:
    """Return the top-level document: format, versions, units, frames, metadata, grasps."""
    return {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "kind": kind,
        "pinchgrasp_version": __version__,
        "units": UNITS,
        "frames": FRAMES,
        "metadata": metadata,
        "grasps": grasps,
    }


def plan_result_to_dict(
    result: PlanResult,
    *,
    hand_source: str,
    object_path: str | Path | None = None,
) -> dict[str, Any]:
    """Return the JSON document of a plan (the schema's top level, ``kind == "plan"``).

    Parameters
    ----------
    result : PlanResult
        The plan.
    hand_source : str
        How the hand was named: a built-in name (``"dlr2"``) or the URDF path.
    object_path : str or pathlib.Path, optional
        The mesh file, or an example name.

    Returns
    -------
    dict
        JSON-serialisable (``json.dump`` it).
    """
    mesh = result.mesh
    metadata = {
        "hand": {
            "name": result.hand.name,
            "source": hand_source,
            "joint_names": result.hand.joint_names,
            "finger_names": result.hand.finger_names,
        },
        "object": {
            "name": str(getattr(mesh, "name", "")),
            "path": None if object_path is None else str(object_path),
            "vertices": len(np.asarray(mesh.vertices)),
            "faces": len(np.asarray(mesh.faces)),
            "pose": result.object_pose.tolist(),
        },
        "fingers": result.fingers,
        "grasp": result.grasp,
        "seed": result.seed,
        "friction": result.friction,
        "counts": {
            "candidates": result.candidates,
            "force_closure": result.force_closure,
            "feasible": result.feasible,
            "collision_free": result.collision_free,
            "returned": len(result.grasps),
        },
        "collision_checked": result.collision_checked,
        "timings_s": dict(result.timings),
    }
    grasps = [_grasp_entry(g, result.seed, result.collision_checked) for g in result.grasps]
    return envelope("plan", metadata, grasps)


def write_json(document: dict[str, Any], path: str | Path) -> None:
    """Write a result document as indented JSON (UTF-8, strict: no NaN or infinity)."""
    Path(path).write_text(json.dumps(document, indent=2, allow_nan=False) + "\n", "utf-8")
