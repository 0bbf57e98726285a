"""Simulated grasps per second in process and on two spawned workers, on the YCB dice.

Eight thumb-index pinch sets (``candidate_contact_sets``, seed 0) are solved with the
dice as obstacle (``avoid_collisions=True``, one thread); the verified collision-free
answers are simulated by ``pinchgrasp.sim.validate`` with ``workers=1`` and ``workers=2``,
at 0.5 s and at DexGraspBench's 2 s per disturbance direction, one run each.

Run: ``nice -n 5 python benchmarks/simulate_rate.py``; prints one line per run.
"""

from __future__ import annotations

import time

import numpy as np
from common import shared_dir

import pinchgrasp as pg
from pinchgrasp import sim
from pinchgrasp.planning.contacts import candidate_contact_sets


def main() -> None:
    """Solve the dice pinches, then time ``validate`` per worker count and disturbance time."""
    hand = pg.Hand.dlr_hand2()
    mesh = pg.Mesh.load(shared_dir() / "assets/objects/ycb/062_dice/textured.obj")
    fingers = ["thumb", "index"]
    sets = candidate_contact_sets(mesh, 2, 8, seed=0)
    batch = pg.solve_batch(
        hand,
        sets.points,
        sets.normals,
        fingers=fingers,
        obstacles=[(mesh, np.eye(4))],
        avoid_collisions=True,
        threads=1,
    )
    keep = [
        (s, (sets.points[i], sets.normals[i], fingers))
        for i, s in enumerate(batch.solutions)
        if s is not None and s.feasible and s.collision_free
    ]
    for disturb in (0.5, 2.0):
        for workers in (1, 2):
            t = time.perf_counter()
            results = sim.validate(
                hand,
                mesh,
                [s for s, _ in keep],
                contacts=[c for _, c in keep],  # type: ignore[misc]
                workers=workers,
                decompose="hull",
                settings=sim.SimSettings(disturb_time=disturb),
            )
            e = time.perf_counter() - t
            held = sum(r.held for r in results)
            print(
                f"disturb {disturb} s workers {workers}: {len(keep)} grasps in {e:.1f} s "
                f"= {len(keep) / e:.2f} grasps/s, held {held}",
                flush=True,
            )


if __name__ == "__main__":
    main()
