"""The cost and effect of the secondary objectives against the plain solve (DLR Hand II).

For generated reachable problems, solve with no objective, ``joint_margin``, ``force`` and
both, and report the verified share, the median time per problem, the mean smallest
normalised joint margin and the median force (N) of the weakest finger along its normal.

Run: ``python benchmarks/objectives.py [--count N]``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import pinchgrasp as pg

OBJECTIVES: dict[str, str | dict[str, float] | None] = {
    "plain": None,
    "joint_margin": "joint_margin",
    "force": "force",
    "both": {"joint_margin": 1.0, "force": 1.0},
}


def main() -> None:
    """Print one Markdown row per finger set, grasp type and objective."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=100, help="problems per case")
    args = parser.parse_args()
    hand = pg.Hand.dlr_hand2()
    print("| fingers | grasp | objective | verified | median ms | min margin | weakest force N |")
    print("|---|---|---|---|---|---|---|")
    for fingers in (["thumb", "index"], ["thumb", "index", "middle", "ring"]):
        for grasp in ("pinch", "precision"):
            problems = [
                pg.generate_problem(hand, fingers, grasp, seed=s) for s in range(args.count)
            ]
            for name, objective in OBJECTIVES.items():
                options = None if objective is None else pg.SolveOptions(objective=objective)
                times, margins, forces, verified = [], [], [], 0
                for seed, p in enumerate(problems):
                    t0 = time.perf_counter()
                    sol = pg.solve(
                        hand,
                        p["points"],
                        p["normals"],
                        fingers=fingers,
                        grasp=grasp,
                        seed=seed,
                        options=options,
                    )
                    times.append(time.perf_counter() - t0)
                    verified += sol.feasible
                    margins.append(sol.criteria["min_joint_margin"])
                    forces.append(min(sol.criteria["max_normal_force"]))
                print(
                    f"| {len(fingers)} | {grasp} | {name} | {verified}/{args.count} "
                    f"| {1e3 * statistics.median(times):.3f} | {statistics.mean(margins):.3f} "
                    f"| {statistics.median(forces):.1f} |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
