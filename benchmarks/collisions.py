"""Collision-free shares of verified YCB pinches, with and without avoidance.

For the YCB marker, mug and sponge (16 384 triangles each) and the DLR Hand II (with
``--hands``, also URDF hands of ../shared/assets, whose collision geometry is link meshes
as convex hulls), ``candidate_contact_sets`` forms thumb-index pinch contact sets (antipodal, ranked
by Ferrari-Canny quality); each set is solved once with the object as obstacle
(the check after the solve) and once with ``avoid_collisions=True``. Reported per
hand and object: verified answers, the share of them that is collision-free, and the time
per problem on one thread (median and mean), with the ratios avoid / check only of the
medians and of the means. Before each object's timed solves of a mode, one untimed solve
(the first set, same mode) builds what is built once (the hand's collision model, the
object's signed distance field for avoidance); its time is reported apart.

Run: ``python benchmarks/collisions.py [--sets 32] [--hands dlr2,allegro,leap,ability,shadow]``;
writes
``benchmarks/out/collisions.md``. Needs the shared assets (``PINCHGRASP_SHARED``
or ``../shared``). ``--objects holdout`` solves the five other YCB scans instead (``OBJECTS``
are the ones the repair and avoidance constants were tuned on, at seed 1: the holdout shows
whether the shares carry over) and writes ``benchmarks/out/collisions_holdout_seed<N>.md``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from common import REPO, load_hands, shared_dir

import pinchgrasp as pg
from pinchgrasp.planning.contacts import ContactSets, candidate_contact_sets

OBJECTS = ["040_large_marker", "025_mug", "026_sponge"]
#: The YCB scans no constant was tuned on.
HOLDOUT = ["065-d_cups", "009_gelatin_box", "005_tomato_soup_can", "011_banana", "062_dice"]
HANDS = ("dlr2", "allegro", "leap", "ability", "shadow")


def timed_solve(
    hand: pg.Hand, mesh: pg.Mesh, sets: ContactSets, i: int, seed: int, avoid: bool
) -> tuple[pg.Solution, float]:
    """Solve contact set ``i`` of ``sets`` against ``mesh``; the answer and its wall time (s)."""
    t = time.perf_counter()
    sol = pg.solve(
        hand,
        sets.points[i],
        sets.normals[i],
        fingers=["thumb", "index"],
        grasp="pinch",
        seed=seed + i,
        obstacles=[mesh],
        avoid_collisions=avoid,
    )
    return sol, time.perf_counter() - t


def run(
    sets_per_object: int, seed: int, hands: list[str], objects: list[str] = OBJECTS
) -> list[dict[str, float | str]]:
    """Solve every object's sets plainly and with avoidance, by each hand in ``hands``.

    One row per (hand, object, mode); the contact sets are the same for every hand.
    """
    rows: list[dict[str, float | str]] = []
    meshes = {
        name: pg.Mesh.load(shared_dir() / "assets" / "objects" / "ycb" / name / "textured.obj")
        for name in objects
    }
    sets_of = {
        name: candidate_contact_sets(mesh, 2, sets_per_object, seed=seed)
        for name, mesh in meshes.items()
    }
    for hand_name, case in load_hands(hands).items():
        rows += run_hand(hand_name, case.hand, meshes, sets_of, seed)
    return rows


def run_hand(
    hand_name: str,
    hand: pg.Hand,
    meshes: dict[str, pg.Mesh],
    sets_of: dict[str, ContactSets],
    seed: int,
) -> list[dict[str, float | str]]:
    """:func:`run` for one hand."""
    rows: list[dict[str, float | str]] = []
    for name, mesh in meshes.items():
        sets = sets_of[name]
        times: dict[bool, list[float]] = {False: [], True: []}
        for avoid in (False, True):
            _, first = timed_solve(hand, mesh, sets, 0, seed, avoid)
            verified = free = 0
            for i in range(len(sets.quality)):
                sol, dt = timed_solve(hand, mesh, sets, i, seed, avoid)
                times[avoid].append(dt)
                verified += sol.feasible
                free += bool(sol.feasible and sol.collision_free)
            rows.append(
                {
                    "hand": hand_name,
                    "object": name,
                    "mode": "avoid" if avoid else "check only",
                    "sets": len(sets.quality),
                    "verified": verified,
                    "free": free,
                    "median_ms": 1e3 * statistics.median(times[avoid]),
                    "mean_ms": 1e3 * statistics.fmean(times[avoid]),
                    "first_ms": 1e3 * first,
                    # Median and mean time against the check-only solve's (1 for that one).
                    "ratio": statistics.median(times[avoid]) / statistics.median(times[False]),
                    "mean_ratio": statistics.fmean(times[avoid]) / statistics.fmean(times[False]),
                }
            )
            print(rows[-1], flush=True)
    return rows


def table(rows: list[dict[str, float | str]]) -> str:
    """Markdown table of :func:`run`'s rows."""
    lines = [
        "| hand | object | mode | sets | verified | collision-free of verified | median ms "
        "| mean ms | median / check only | mean / check only | untimed first solve ms |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        share = f"{r['free']} ({100.0 * float(r['free']) / max(float(r['verified']), 1.0):.0f} %)"
        lines.append(
            f"| {r['hand']} | {r['object']} | {r['mode']} | {r['sets']} | {r['verified']} "
            f"| {share} | "
            f"{float(r['median_ms']):.2f} | {float(r['mean_ms']):.2f} | {float(r['ratio']):.1f}x | "
            f"{float(r['mean_ratio']):.1f}x | {float(r['first_ms']):.1f} |"
        )
    return "\n".join(lines)


def main() -> None:
    """Parse arguments, run, write the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", type=int, default=32, help="contact sets per object")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--hands",
        default="dlr2",
        help=f"comma-separated, of {', '.join(HANDS)} (default dlr2)",
    )
    parser.add_argument(
        "--objects",
        choices=["tuned", "holdout"],
        default="tuned",
        help="the scans the constants were tuned on (default) or the five others",
    )
    args = parser.parse_args()
    hands = [h.strip() for h in args.hands.split(",") if h.strip()]
    unknown = sorted(set(hands) - set(HANDS))
    if unknown or not hands:
        parser.error(f"--hands: unknown {unknown}; choose from {', '.join(HANDS)}")
    holdout = args.objects == "holdout"
    rows = run(args.sets, args.seed, hands, HOLDOUT if holdout else OBJECTS)
    name = f"collisions_holdout_seed{args.seed}.md" if holdout else "collisions.md"
    out = Path(REPO) / "benchmarks" / "out" / name
    out.parent.mkdir(parents=True, exist_ok=True)
    text = (
        "# Collisions on YCB scans (thumb-index pinch, one thread)\n\n"
        f"`python benchmarks/collisions.py --sets {args.sets} --seed {args.seed} "
        f"--hands {','.join(hands)} --objects {args.objects}`\n\n" + table(rows) + "\n"
    )
    out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
