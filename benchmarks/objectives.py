"""The cost and effect of the secondary objectives against the plain solve (DLR Hand II).

For generated reachable problems, solve with no objective, ``joint_margin``, ``force`` and
both, and report the verified share, the median time per problem, the mean smallest
normalised joint margin and the median force (N) of the weakest finger along its normal.
Then the wrist constraints: the same problems with the wrist origin boxed to ±1 cm of
the generating wrist, the palm normal within 20° of the generating one, or the wrist
fixed at the generating pose, against the unconstrained solve (verified share, share
with the wrist inside its constraint, median time).

Run: ``python benchmarks/objectives.py [--count N]``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import numpy as np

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
    for fingers, grasp, problems in _cases(hand, args.count):
        for name, objective in OBJECTIVES.items():
            options = None if objective is None else pg.SolveOptions(objective=objective)
            times, margins, forces, verified = [], [], [], 0
            for seed, p in enumerate(problems):
                sol, seconds = _timed_solve(hand, p, grasp, seed, options=options)
                times.append(seconds)
                verified += sol.feasible
                margins.append(sol.criteria["min_joint_margin"])
                forces.append(min(sol.criteria["max_normal_force"]))
            print(
                f"| {len(fingers)} | {grasp} | {name} | {verified}/{args.count} "
                f"| {1e3 * statistics.median(times):.3f} | {statistics.mean(margins):.3f} "
                f"| {statistics.median(forces):.1f} |",
                flush=True,
            )
    print()
    print("| fingers | grasp | wrist | verified | wrist inside | median ms |")
    print("|---|---|---|---|---|---|")
    for fingers, grasp, problems in _cases(hand, args.count):
        for name in WRIST_CASES:
            times, verified, inside = [], 0, 0
            for seed, p in enumerate(problems):
                kwargs, check = _wrist_case(name, p["wrist"])
                sol, seconds = _timed_solve(hand, p, grasp, seed, **kwargs)
                times.append(seconds)
                verified += sol.feasible
                inside += sol.feasible and check(sol.wrist)
            print(
                f"| {len(fingers)} | {grasp} | {name} | {verified}/{args.count} "
                f"| {inside}/{args.count} | {1e3 * statistics.median(times):.3f} |",
                flush=True,
            )


def _cases(hand: pg.Hand, count: int) -> list[tuple[list[str], str, list[dict[str, Any]]]]:
    """Two and four fingers, pinch and precision: ``count`` generated problems each."""
    out = []
    for fingers in (["thumb", "index"], ["thumb", "index", "middle", "ring"]):
        for grasp in ("pinch", "precision"):
            problems = [pg.generate_problem(hand, fingers, grasp, seed=s) for s in range(count)]
            out.append((fingers, grasp, problems))
    return out


def _timed_solve(
    hand: pg.Hand, p: dict[str, Any], grasp: str, seed: int, **kwargs: Any
) -> tuple[pg.Solution, float]:
    """Solve problem ``p``; the solution and the wall time in seconds."""
    t0 = time.perf_counter()
    sol = pg.solve(
        hand, p["points"], p["normals"], fingers=p["fingers"], grasp=grasp, seed=seed, **kwargs
    )
    return sol, time.perf_counter() - t0


WRIST_CASES = ("free", "box ±1 cm", "palm normal ≤ 20°", "fixed")


def _wrist_case(name: str, x_wh: np.ndarray) -> tuple[dict[str, Any], Any]:
    """Keyword arguments and an independent check of the wrist constraint `name`.

    The constraint is centred on the generating wrist `x_wh` (world frame, m); the
    check takes a solved wrist pose.
    """
    t, normal = x_wh[:3, 3], x_wh[:3, 0]  # DLR palm frame: +x is the palmar normal
    # The solver accepts the wrist up to 1e-5 m outside its box and the axis up to
    # 1e-4 rad outside its cone (grasp_core::verify); the checks allow the same.
    if name == "box ±1 cm":
        return {"wrist_box": (t - 0.01, t + 0.01)}, lambda w: bool(
            np.all(np.abs(w[:3, 3] - t) <= 0.01 + 1e-5)
        )
    if name == "palm normal ≤ 20°":
        limit = np.radians(20.0)
        return {"approach": ((1.0, 0.0, 0.0), normal, limit)}, lambda w: bool(
            np.arccos(np.clip(w[:3, 0] @ normal, -1.0, 1.0)) <= limit + 1e-4
        )
    if name == "fixed":
        return {"fixed_wrist": x_wh}, lambda w: bool(np.allclose(w, x_wh, atol=1e-9))
    return {}, lambda w: True


if __name__ == "__main__":
    main()
