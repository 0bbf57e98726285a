"""Share of collision-free verified grasps that hold in MuJoCo, and simulated grasps per second.

For the YCB scans (``$PINCHGRASP_SHARED/assets/objects/ycb/*/textured.obj``) and a hand
(``--hand``: the DLR Hand II by default, or a third-party hand with its test sidecar),
``candidate_contact_sets`` forms thumb-index pinch sets (and, with ``--precision``,
thumb-index-middle precision sets); ``solve_batch`` solves them with the
object as obstacle at the identity pose (``avoid_collisions=True``) under each objective
(``none``, ``force``, ``joint_margin``); the verified, collision-free answers are
simulated by ``pinchgrasp.sim.validate`` (defaults: DexGraspBench's criteria, 2 s per
disturbance direction). Reported per object and objective: the grasps simulated, the
share that hold, the first failing directions, and the wall time of the whole path (solve
+ simulate) and of the simulation alone, as grasps per second on ``--workers`` processes.

Run: ``nice -n 5 python benchmarks/simulate.py [--hand dlr2] [--sets 16] [--workers 2]
[--decompose hull|coacd|auto] [--objects a,b]``; writes ``benchmarks/out/simulate.md``.
"""

from __future__ import annotations

import argparse
import collections
import sys
import time
from pathlib import Path

import numpy as np
from common import (
    REPO,
    SimGrasp,
    collision_free_answers,
    load_hands,
    shared_dir,
    simulate_answers,
)

import pinchgrasp as pg
from pinchgrasp import sim
from pinchgrasp.planning.contacts import candidate_contact_sets

OBJECTIVES = ("none", "force", "joint_margin")
GRASPS = {
    "pinch": (["thumb", "index"], "pinch"),
    "precision": (["thumb", "index", "middle"], "precision"),
}


def run_object(
    hand: pg.Hand, mesh: pg.Mesh, kind: str, args: argparse.Namespace
) -> list[dict[str, object]]:
    """Solve one object and grasp kind under every objective, simulate all answers at once.

    One ``validate`` call (one pool of worker processes, each compiling the scene once)
    takes the answers of all objectives; its wall time is shared out in proportion to
    the grasps of each objective.
    """
    fingers, grasp = GRASPS[kind]
    t0 = time.perf_counter()
    sets = candidate_contact_sets(mesh, len(fingers), args.sets, seed=0)
    kept: dict[str, list[SimGrasp]] = {}
    solve_s: dict[str, float] = {}
    for objective in OBJECTIVES:
        t = time.perf_counter()
        batch = pg.solve_batch(
            hand,
            sets.points,
            sets.normals,
            fingers=fingers,
            grasp=grasp,
            options=pg.SolveOptions(objective=objective),
            obstacles=[(mesh, np.eye(4))],
            avoid_collisions=True,
            threads=args.workers,
        )
        kept[objective] = collision_free_answers(batch, sets, fingers)
        solve_s[objective] = time.perf_counter() - t
    sample_s = time.perf_counter() - t0 - sum(solve_s.values())
    grasps = [g for o in OBJECTIVES for g in kept[o]]
    t1 = time.perf_counter()
    results = simulate_answers(
        hand,
        mesh,
        grasps,
        workers=args.workers,
        decompose=args.decompose,
        settings=sim.SimSettings(disturb_time=args.disturb_time),
    )
    sim_s = time.perf_counter() - t1
    rows = []
    start = 0
    for objective in OBJECTIVES:
        n = len(kept[objective])
        part = results[start : start + n]
        start += n
        share = n / max(1, len(grasps))
        failed = collections.Counter(r.failed for r in part if not r.held)
        rows.append(
            {
                "objective": objective,
                "sets": len(sets),
                "kept": n,
                "held": sum(r.held for r in part),
                "failed": ", ".join(f"{k} {v}" for k, v in sorted(failed.items())),
                "force": float(np.median([r.total_force for r in part])) if part else float("nan"),
                "total_s": sample_s / len(OBJECTIVES) + solve_s[objective] + share * sim_s,
                "sim_s": share * sim_s,
            }
        )
    return rows


def _rate(count: object, seconds: object) -> str:
    """Return ``count / seconds`` to two decimals, or "-" for no time."""
    s = float(seconds)  # type: ignore[arg-type]
    return f"{float(count) / s:.2f}" if s > 0.0 else "-"  # type: ignore[arg-type]


def main() -> int:
    """Run every object, write the table; exit status 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", type=int, default=16)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--decompose", default="hull", choices=("hull", "coacd", "auto"))
    parser.add_argument("--objects", default="")
    parser.add_argument("--precision", action="store_true")
    parser.add_argument(
        "--hand", default="dlr2", choices=("dlr2", "allegro", "leap", "ability", "shadow")
    )
    parser.add_argument(
        "--disturb-time", type=float, default=2.0, help="seconds per direction (DexGraspBench: 2)"
    )
    parser.add_argument("--out", default=str(REPO / "benchmarks" / "out" / "simulate.md"))
    args = parser.parse_args()
    root = shared_dir() / "assets" / "objects" / "ycb"
    names = (
        args.objects.split(",")
        if args.objects
        else sorted(p.parent.name for p in root.glob("*/textured.obj"))
    )
    hand = load_hands([args.hand])[args.hand].hand
    kinds = ["pinch", "precision"] if args.precision else ["pinch"]
    lines = [
        f"# Simulated grasps (MuJoCo), {hand.name} on the YCB scans",
        "",
        f"Command: `nice -n 5 python benchmarks/simulate.py {' '.join(sys.argv[1:])}`",
        f"(object pieces: `{args.decompose}`; {args.workers} worker processes; "
        f"{args.disturb_time} s per disturbance direction).",
        "",
        "| object | grasp | objective | sets | verified collision-free | held | share held "
        "| failed first (direction count) | median total force (N) | grasps/s end to end "
        "| grasps/s simulation |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    totals: dict[tuple[str, str], list[float]] = collections.defaultdict(lambda: [0, 0, 0.0, 0.0])
    for name in names:
        mesh = pg.Mesh.load(root / name / "textured.obj", name=name)
        for kind in kinds:
            for row in run_object(hand, mesh, kind, args):
                objective = str(row["objective"])
                kept, held = int(row["kept"]), int(row["held"])  # type: ignore[call-overload]
                t = totals[(kind, objective)]
                t[0] += kept
                t[1] += held
                t[2] += float(row["total_s"])  # type: ignore[arg-type]
                t[3] += float(row["sim_s"])  # type: ignore[arg-type]
                share = f"{100.0 * held / kept:.0f} %" if kept else "-"
                lines.append(
                    f"| {name} | {kind} | {objective} | {row['sets']} | {kept} | {held} | {share} "
                    f"| {row['failed']} | {row['force']:.2f} "
                    f"| {_rate(kept, row['total_s'])} | {_rate(kept, row['sim_s'])} |"  # type: ignore[arg-type]
                )
                print(lines[-1], flush=True)
    lines += [
        "",
        "| grasp | objective | simulated | held | share held | grasps/s end to end "
        "| grasps/s simulation |",
        "|---|---|---|---|---|---|---|",
    ]
    for (kind, objective), (kept, held, total_s, sim_s) in totals.items():
        share = f"{100.0 * held / kept:.1f} %" if kept else "-"
        lines.append(
            f"| {kind} | {objective} | {int(kept)} | {int(held)} | {share} "
            f"| {_rate(kept, total_s)} | {_rate(kept, sim_s)} |"
        )
    Path(args.out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines[-len(totals) - 3 :]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
