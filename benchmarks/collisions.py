"""Collision-free shares of verified YCB pinches, with and without avoidance.

For the YCB marker, mug and sponge (16 384 triangles each) and the DLR Hand II,
``candidate_contact_sets`` forms thumb-index pinch contact sets (antipodal, ranked
by Ferrari-Canny quality); each set is solved once with the object as obstacle
(the check after the solve) and once with ``avoid_collisions=True``. Reported per
object: verified answers, the share of them that is collision-free, and the time
per problem on one thread (median and mean), with the ratios avoid / check only of the
medians and of the means. Before each object's timed solves of a mode, one untimed solve
(the first set, same mode) builds what is built once (the hand's collision model, the
object's signed distance field for avoidance); its time is reported apart.

Run: ``python benchmarks/collisions.py [--sets 32]``; writes
``benchmarks/out/collisions.md``. Needs the shared assets (``PINCHGRASP_SHARED``
or ``../shared``).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from common import REPO, shared_dir

import pinchgrasp as pg
from pinchgrasp.planning.contacts import ContactSets, candidate_contact_sets

OBJECTS = ["040_large_marker", "025_mug", "026_sponge"]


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


def run(sets_per_object: int, seed: int) -> list[dict[str, float | str]]:
    """Solve every object's sets plainly and with avoidance; one row per (object, mode)."""
    hand = pg.Hand.dlr_hand2()
    rows: list[dict[str, float | str]] = []
    for name in OBJECTS:
        mesh = pg.Mesh.load(shared_dir() / "assets" / "objects" / "ycb" / name / "textured.obj")
        sets = candidate_contact_sets(mesh, 2, sets_per_object, seed=seed)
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
        "| object | mode | sets | verified | collision-free of verified | median ms | mean ms "
        "| median / check only | mean / check only | untimed first solve ms |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        share = f"{r['free']} ({100.0 * float(r['free']) / max(float(r['verified']), 1.0):.0f} %)"
        lines.append(
            f"| {r['object']} | {r['mode']} | {r['sets']} | {r['verified']} | {share} | "
            f"{float(r['median_ms']):.2f} | {float(r['mean_ms']):.2f} | {float(r['ratio']):.1f}x | "
            f"{float(r['mean_ratio']):.1f}x | {float(r['first_ms']):.1f} |"
        )
    return "\n".join(lines)


def main() -> None:
    """Parse arguments, run, write the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", type=int, default=32, help="contact sets per object")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    rows = run(args.sets, args.seed)
    out = Path(REPO) / "benchmarks" / "out" / "collisions.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    text = (
        "# Collisions on YCB scans (DLR Hand II, thumb-index pinch, one thread)\n\n"
        f"`python benchmarks/collisions.py --sets {args.sets} --seed {args.seed}`\n\n"
        + table(rows)
        + "\n"
    )
    out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
