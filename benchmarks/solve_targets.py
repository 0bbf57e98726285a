"""Success rate and time per problem of ``pinchgrasp.solve``, called from Python on one thread.

The figures of the core issue: generated reachable problems (contacts read off random
in-limit configurations, so a solution exists) must verify, certified unreachable ones
(contacts further apart than any two fingers reach) must never be reported feasible,
and the median time per four-finger problem, restarts included, is measured.

Run: ``python benchmarks/solve_targets.py [--count N] [--out FILE]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import pinchgrasp as pg

REPO = Path(__file__).resolve().parents[1]
HANDS = {
    "allegro": ("allegro_hand/urdf/allegro_hand_right.urdf", ["index", "middle", "ring", "thumb"]),
    "leap": ("leap_hand/urdf/leap_hand_right.urdf", ["index", "middle", "ring", "thumb"]),
    "ability": (
        "ability_hand/urdf/ability_hand_right_large.urdf",
        ["index", "middle", "ring", "thumb"],
    ),
    "shadow": ("shadow_hand/urdf/shadow_hand_right.urdf", ["index", "middle", "ring", "thumb"]),
    "barrett": ("barrett_hand/urdf/bhand_model.urdf", ["finger_1", "finger_2", "finger_3"]),
}


def shared_dir() -> Path | None:
    """Return the shared assets folder (``$PINCHGRASP_SHARED`` or ``<repo>/../shared``)."""
    path = Path(os.environ.get("PINCHGRASP_SHARED", REPO.parent / "shared"))
    return path if (path / "assets").is_dir() else None


def load_hands() -> dict[str, tuple[pg.Hand, list[str]]]:
    """Load the DLR Hand II and the available third-party hands, with their finger order."""
    hands = {"dlr2": (pg.Hand.dlr_hand2(), ["thumb", "index", "middle", "ring"])}
    shared = shared_dir()
    if shared is None:
        return hands
    for name, (urdf, fingers) in HANDS.items():
        sidecar = REPO / "tests" / "data" / "hands" / f"{name}.hand.toml"
        hand = pg.Hand.from_sidecar(sidecar, urdf=shared / "assets" / "hands" / urdf)
        hands[name] = (hand, fingers)
    return hands


def run_case(
    hand: pg.Hand, fingers: list[str], grasp: str, count: int, reachable: bool
) -> dict[str, float]:
    """Solve ``count`` generated problems one by one; success rate and times in ms."""
    times = []
    feasible = 0
    iterations = 0
    starts = 0
    for seed in range(count):
        p = pg.generate_problem(hand, fingers, grasp, seed=seed, reachable=reachable)
        t0 = time.perf_counter()
        sol = pg.solve(hand, p["points"], p["normals"], fingers=fingers, grasp=grasp, seed=seed)
        times.append((time.perf_counter() - t0) * 1e3)
        feasible += sol.feasible
        iterations += sol.iterations
        starts += sol.restarts + 1
    times.sort()
    return {
        "feasible": feasible / count,
        "median_ms": statistics.median(times),
        "p90_ms": times[int(0.9 * count)],
        "mean_iterations": iterations / count,
        "mean_starts": starts / count,
    }


def main() -> None:
    """Run every case and print (and optionally write) a Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=1000, help="problems per case")
    parser.add_argument("--out", type=Path, help="write the Markdown table here")
    args = parser.parse_args()
    rows = [
        "| hand | fingers | grasp | set | verified | median ms | p90 ms | iterations | starts |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, (hand, order) in load_hands().items():
        for k in sorted({2, 3, len(order)}):
            if k > len(order):
                continue
            for grasp in ("pinch", "precision"):
                for reachable in (True, False):
                    if not reachable and k < 2:
                        continue
                    n = args.count if reachable else max(args.count // 10, 20)
                    r = run_case(hand, order[:k], grasp, n, reachable)
                    label = "reachable" if reachable else "unreachable"
                    row = (
                        f"| {name} | {k} | {grasp} | {label} ({n}) | {100 * r['feasible']:.1f}% "
                        f"| {r['median_ms']:.3f} | {r['p90_ms']:.3f} | {r['mean_iterations']:.0f} "
                        f"| {r['mean_starts']:.2f} |"
                    )
                    rows.append(row)
                    print(row, flush=True)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
