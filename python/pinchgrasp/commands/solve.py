"""``pinchgrasp solve problem.json``: contact sets from a file in, a JSON result out.

The problem file's format is ``$defs/problem`` of the result schema
(``pinchgrasp/schemas/plan_result.schema.json``): a hand, and either one problem
(``points``, ``normals``, ``fingers``) at the top level or a list under
``problems``; optionally ``grasp``, ``seed``, ``options`` (SolveOptions keyword
arguments) and ``object`` (``mesh`` path or example name, ``pose`` X_WO) for the
quality and collisions. World frame, metres. With an object, the solver pushes the
hand out of it while solving (``--check-only``: the answers are only checked) and
``--collision-depth deepest`` reports each colliding link's deepest penetration.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pinchgrasp._core import HandFileError, OptionError, ShapeError, SolveOptions, solve_batch
from pinchgrasp.commands.common import (
    ProgressBar,
    add_collision_arguments,
    add_progress_argument,
    avoid_collisions,
    load_hand,
    load_object,
    progress_enabled,
)

_TOP_KEYS = {
    "hand",
    "grasp",
    "seed",
    "fingers",
    "points",
    "normals",
    "problems",
    "options",
    "object",
}


def add_parser(sub: Any) -> None:
    """Register ``solve``."""
    p = sub.add_parser(
        "solve",
        help="solve the contact sets of a problem file, write a JSON result",
        description="Solve the grasp problems of a JSON file (format: $defs/problem of "
        "pinchgrasp/schemas/plan_result.schema.json) and write a result of kind 'solve'.",
    )
    p.add_argument("problem", help="the problem file (JSON)")
    p.add_argument("--out", default=None, help="result file (default: standard output)")
    p.add_argument("--threads", type=int, default=None, help="solver threads (default all)")
    add_collision_arguments(p)
    add_progress_argument(p)
    p.set_defaults(func=run)


def _fail(path: Path, what: str) -> ShapeError:
    return ShapeError(f"{path}: {what}")


def _array(path: Path, where: str, value: Any) -> NDArray[np.float64]:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise _fail(path, f"{where} must be a list of [x, y, z] numbers ({exc})") from None
    if a.ndim != 2 or a.shape[1] != 3 or len(a) == 0:
        raise _fail(path, f"{where} must be a non-empty list of [x, y, z], got shape {a.shape}")
    return a


def read_problem(path: Path) -> dict[str, Any]:
    """Read and check a problem file; errors name the file and the key.

    Returns
    -------
    dict
        ``hand`` (Hand), ``source`` (str), ``problems`` (list of dict with
        ``points``, ``normals`` (n, 3), ``fingers``, ``grasp``), ``seed``,
        ``options`` (SolveOptions or None), ``object`` (Mesh or None), ``pose``.
    """
    try:
        doc = json.loads(path.read_text("utf-8"))
    except OSError as exc:
        raise HandFileError(f"cannot read problem file {path}: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise _fail(path, f"not valid JSON: {exc}") from None
    if not isinstance(doc, dict):
        raise _fail(path, "the top level must be a JSON object")
    unknown = sorted(set(doc) - _TOP_KEYS)
    if unknown:
        raise _fail(path, f"unknown key(s) {unknown}; known: {sorted(_TOP_KEYS)}")
    if "hand" not in doc:
        raise _fail(path, "missing key 'hand' (a built-in name or {'urdf': ..., 'sidecar': ...})")
    base = path.parent
    hand_spec = doc["hand"]
    if isinstance(hand_spec, str):
        hand = load_hand(hand_spec if not (base / hand_spec).is_file() else str(base / hand_spec))
        source = hand_spec
    elif isinstance(hand_spec, dict) and "urdf" in hand_spec:
        sidecar = hand_spec.get("sidecar")
        hand = load_hand(
            str(base / hand_spec["urdf"]), None if sidecar is None else str(base / sidecar)
        )
        source = str(hand_spec["urdf"])
    else:
        raise _fail(path, "'hand' must be a name or an object with 'urdf' (and 'sidecar')")
    default_grasp = doc.get("grasp", "pinch")
    if "problems" in doc:
        if "points" in doc or "normals" in doc:
            raise _fail(path, "give either 'problems' or top-level 'points'/'normals', not both")
        items = doc["problems"]
        if not isinstance(items, list) or not items:
            raise _fail(path, "'problems' must be a non-empty list")
    else:
        missing = [key for key in ("points", "normals") if key not in doc]
        if missing:
            names = " and ".join(f"'{key}'" for key in missing)
            raise _fail(path, f"missing {names} (or a 'problems' list)")
        items = [{k: doc[k] for k in ("points", "normals", "fingers") if k in doc}]
    problems = []
    for i, item in enumerate(items):
        where = f"problems[{i}]" if "problems" in doc else "problem"
        if not isinstance(item, dict) or "points" not in item or "normals" not in item:
            raise _fail(path, f"{where} needs 'points' and 'normals'")
        points = _array(path, f"{where}.points", item["points"])
        normals = _array(path, f"{where}.normals", item["normals"])
        if points.shape != normals.shape:
            raise _fail(path, f"{where}: {len(points)} points but {len(normals)} normals")
        fingers: list[str] = list(
            item.get("fingers") or doc.get("fingers") or hand.finger_names[: len(points)]
        )
        grasp = item.get("grasp", default_grasp)
        kinds: list[str] = [grasp] * len(points) if isinstance(grasp, str) else list(grasp or [])
        problems.append(
            {"points": points, "normals": normals, "fingers": list(fingers), "grasp": kinds}
        )
    options = None
    if "options" in doc:
        if not isinstance(doc["options"], dict):
            raise _fail(path, "'options' must be an object of SolveOptions arguments")
        try:
            options = SolveOptions(**doc["options"])
        except TypeError as exc:
            raise OptionError(f"{path}: 'options': {exc}") from None
    mesh, pose = None, None
    if "object" in doc:
        obj = doc["object"]
        if not isinstance(obj, dict) or "mesh" not in obj:
            raise _fail(path, "'object' must be an object with 'mesh'")
        ref = str(obj["mesh"])
        mesh = load_object(str(base / ref) if (base / ref).exists() else ref, obj.get("scale", 1.0))
        pose = obj.get("pose")
    seed = doc.get("seed", 0)
    if not isinstance(seed, int):
        raise _fail(path, f"'seed' must be an integer, got {seed!r}")
    return {
        "hand": hand,
        "source": source,
        "problems": problems,
        "seed": seed,
        "options": options,
        "object": mesh,
        "pose": pose,
    }


def run(args: argparse.Namespace) -> int:
    """Solve and write the result; 0 when every problem is feasible, else 1."""
    from pinchgrasp.planning._mesh import triangles
    from pinchgrasp.planning.plan import solution_collisions
    from pinchgrasp.planning.quality import ferrari_canny
    from pinchgrasp.planning.result_json import envelope, solution_entry
    from pinchgrasp.planning.transforms import (
        rigid_transform,
        transform_directions,
        transform_points,
    )

    path = Path(args.problem)
    spec = read_problem(path)
    hand, problems, seed = spec["hand"], spec["problems"], spec["seed"]
    mesh = spec["object"]
    x_wo = rigid_transform(spec["pose"])
    extra: dict[str, Any] = {}
    checked = mesh is not None
    if checked:
        extra = {
            "obstacles": [(mesh, x_wo)],
            "avoid_collisions": avoid_collisions(args),
            "collision_depth": args.collision_depth or "first",
        }
    else:
        given = [
            flag
            for flag, on in (
                ("--avoid-collisions", args.avoid_collisions),
                ("--check-only", args.check_only),
                ("--collision-depth", args.collision_depth is not None),
            )
            if on
        ]
        if given:
            verb = "need" if len(given) > 1 else "needs"
            raise OptionError(f"{path}: {' and '.join(given)} {verb} an 'object' in the file")
    bar = ProgressBar("solving", progress_enabled(args))
    try:
        batch = solve_batch(
            hand,
            [p["points"] for p in problems],
            [p["normals"] for p in problems],
            fingers=[p["fingers"] for p in problems],
            grasp=[p["grasp"] for p in problems],
            seed=seed,
            threads=args.threads,
            options=spec["options"],
            progress=bar,
            **extra,
        )
    finally:
        bar.close()
    tris = None if mesh is None else triangles(mesh)
    x_ow = np.asarray(np.linalg.inv(x_wo), dtype=np.float64)
    entries = []
    for i, (p, sol, err) in enumerate(zip(problems, batch.solutions, batch.errors)):
        if sol is None:
            raise OptionError(f"{path}: problem {i}: {err}")
        quality = None
        if tris is not None:
            quality = ferrari_canny(
                transform_points(x_ow, p["points"]),
                transform_directions(x_ow, p["normals"]),
                friction=0.5,
                center=tris.centroid,
                length=tris.radius,
            )
        verdict, hits = solution_collisions(sol)
        entries.append(
            solution_entry(
                sol,
                p["points"],
                p["normals"],
                rank=i,
                candidate=i,
                seed=seed + i,
                quality=quality,
                collision_checked=checked,
                collision_free=verdict,
                collisions=[
                    {"link": c.link, "other": c.other, "depth": c.depth, "point": list(c.point)}
                    for c in hits
                ],
            )
        )
    fingers = [p["fingers"] for p in problems]
    metadata = {
        "hand": {
            "name": hand.name,
            "source": spec["source"],
            "joint_names": hand.joint_names,
            "finger_names": hand.finger_names,
        },
        "object": None
        if mesh is None
        else {"name": mesh.name, "path": None, "pose": x_wo.tolist()},
        "fingers": fingers[0] if all(f == fingers[0] for f in fingers) else None,
        "grasp": problems[0]["grasp"],
        "seed": seed,
        "counts": {
            "candidates": len(problems),
            "feasible": int(batch.feasible.sum()),
            "returned": len(problems),
        },
        "collision_checked": checked,
    }
    text = json.dumps(envelope("solve", metadata, entries), indent=2, allow_nan=False) + "\n"
    if args.out:
        Path(args.out).write_text(text, "utf-8")
        print(
            f"{int(batch.feasible.sum())} of {len(problems)} feasible; wrote {args.out}",
            file=sys.stderr,
        )
    else:
        sys.stdout.write(text)
    return 0 if bool(batch.feasible.all()) else 1
