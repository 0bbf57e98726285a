"""Simulation-validated grasps per second, end to end, on one YCB scan.

Mesh file in, validated grasps out: the mesh is loaded, ``--sets`` thumb-index pinch
sets are sampled (``candidate_contact_sets``, seed 0) and solved with the object as
obstacle (``avoid_collisions=True``, every core), and the verified collision-free
answers are simulated by ``pinchgrasp.sim.validate`` on ``--workers`` spawned processes
(DexGraspBench's protocol: 2 s per disturbance direction, 4 ms steps). The wall time of
each stage is printed, then the simulated and the held grasps per second over the whole
path, for ``--repeats`` runs.

Run: ``nice -n 5 python benchmarks/simulate_rate.py [--object 062_dice] [--sets 128]
[--workers 2] [--repeats 3]``; prints one line per run and the medians.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from common import collision_free_answers, shared_dir, simulate_answers

import pinchgrasp as pg
from pinchgrasp.planning.contacts import candidate_contact_sets


def run_once(args: argparse.Namespace) -> tuple[int, int, float]:
    """One end-to-end run: (simulated, held, seconds)."""
    fingers = ["thumb", "index"]
    t0 = time.perf_counter()
    hand = pg.Hand.dlr_hand2()
    mesh = pg.Mesh.load(shared_dir() / f"assets/objects/ycb/{args.object}/textured.obj")
    sets = candidate_contact_sets(mesh, 2, args.sets, seed=0)
    t1 = time.perf_counter()
    batch = pg.solve_batch(
        hand,
        sets.points,
        sets.normals,
        fingers=fingers,
        obstacles=[(mesh, np.eye(4))],
        avoid_collisions=True,
    )
    keep = collision_free_answers(batch, sets, fingers)
    t2 = time.perf_counter()
    results = simulate_answers(hand, mesh, keep, workers=args.workers, decompose=args.decompose)
    t3 = time.perf_counter()
    held = sum(r.held for r in results)
    print(
        f"{args.object}: {len(sets)} sets, {len(keep)} collision-free verified, {held} held; "
        f"load + sample {t1 - t0:.2f} s, solve {t2 - t1:.2f} s, simulate {t3 - t2:.2f} s",
        flush=True,
    )
    return len(results), held, t3 - t0


def main() -> None:
    """Run the path `--repeats` times; print each run and the medians."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--object", default="062_dice")
    parser.add_argument("--sets", type=int, default=128)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--decompose", default="hull", choices=("hull", "coacd", "auto"))
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    simulated, held = [], []
    for _ in range(args.repeats):
        n, h, seconds = run_once(args)
        simulated.append(n / seconds)
        held.append(h / seconds)
        print(
            f"  {n / seconds:.1f} simulated grasps/s, {h / seconds:.1f} held grasps/s", flush=True
        )
    print(
        f"median over {args.repeats} runs: {statistics.median(simulated):.1f} simulated/s "
        f"(min {min(simulated):.1f}, max {max(simulated):.1f}), "
        f"{statistics.median(held):.1f} held/s"
    )


if __name__ == "__main__":
    main()
