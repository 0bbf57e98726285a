"""``pinchgrasp bench``: a quick throughput run of the solver on generated problems.

Problems come from :func:`pinchgrasp.generate_problem` (reachable, seeded); they
are solved one by one with :func:`pinchgrasp.solve` (per-problem times: median
and 90th percentile), then as one :func:`pinchgrasp.solve_batch` on one thread
and on all threads. The comparison with other solvers is
``python benchmarks/run.py``.
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any

import numpy as np

from pinchgrasp._core import generate_problem, solve, solve_batch
from pinchgrasp.commands.common import (
    ProgressBar,
    add_hand_arguments,
    add_progress_argument,
    load_hand,
    parse_fingers,
    progress_enabled,
)


def add_parser(sub: Any) -> None:
    """Register ``bench``."""
    p = sub.add_parser(
        "bench",
        help="quick solver throughput on generated problems (one thread, all threads)",
        description="Solve generated reachable problems one by one and in batches; print "
        "problems/s and the median and p90 time per problem. The comparison with other "
        "solvers is `python benchmarks/run.py`.",
    )
    add_hand_arguments(p)
    p.add_argument("--fingers", default="thumb,index", help="fingers (default thumb,index)")
    p.add_argument("--grasp", default="pinch", choices=["pinch", "precision"])
    p.add_argument("--problems", type=int, default=2000, help="problems (default 2000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the problems and solves")
    add_progress_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the benchmark and print a table; 0 unless no problem was feasible."""
    hand = load_hand(args.hand, args.sidecar)
    fingers = parse_fingers(args.fingers)
    n = max(1, args.problems)
    problems = [generate_problem(hand, fingers, args.grasp, seed=args.seed + i) for i in range(n)]
    points = np.stack([p["points"] for p in problems])
    normals = np.stack([p["normals"] for p in problems])
    show = progress_enabled(args)
    bar = ProgressBar("solve, one by one", show)
    times, feasible = [], 0
    try:
        for i in range(n):
            t = time.perf_counter()
            sol = solve(
                hand, points[i], normals[i], fingers=fingers, grasp=args.grasp, seed=args.seed + i
            )
            times.append(time.perf_counter() - t)
            feasible += sol.feasible
            bar(i + 1, n)
    finally:
        bar.close()
    rows = [("solve, one by one (1 thread)", n / sum(times), feasible)]
    cores = os.cpu_count() or 1
    for threads, label in (
        (1, "solve_batch, 1 thread"),
        (None, f"solve_batch, all {cores} threads"),
    ):
        bar = ProgressBar(label, show)
        try:
            t = time.perf_counter()
            batch = solve_batch(
                hand,
                points,
                normals,
                fingers=fingers,
                grasp=args.grasp,
                seed=args.seed,
                threads=threads,
                progress=bar,
            )
            rows.append((label, n / (time.perf_counter() - t), int(batch.feasible.sum())))
        finally:
            bar.close()
    ms = np.asarray(times) * 1e3
    print(
        f"{hand.name}, {'-'.join(fingers)} {args.grasp}, {n} generated reachable problems "
        f"(seed {args.seed})"
    )
    median, p90 = np.median(ms), np.percentile(ms, 90)
    print(f"per problem (solve, 1 thread): median {median:.3f} ms, p90 {p90:.3f} ms")
    print(f"{'run':<34} {'problems/s':>11} {'feasible':>9}")
    for label, rate, ok in rows:
        print(f"{label:<34} {rate:>11.0f} {ok:>5}/{n}")
    print("peer comparison (SciPy, Drake): python benchmarks/run.py")
    return 0 if feasible else 1
