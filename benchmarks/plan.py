"""Time from an object mesh to ranked grasps (``pinchgrasp.planning.plan``) on YCB scans.

For the marker, the mug and the sponge (paper figures 11-13 stand-ins) with the
DLR Hand II, thumb-index pinch, top 5: load the mesh, plan with the defaults (sample
contact sets, score, solve in a batch avoiding collisions, rank). Median of ``--runs`` runs per
object; target under 2 s each. Writes ``benchmarks/out/plan.md``.

    python benchmarks/plan.py [--runs 5] [--candidates 48] [--out benchmarks/out]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import pinchgrasp as pg
from pinchgrasp.mesh import Mesh
from pinchgrasp.planning import plan
from pinchgrasp.planning.plan import DEFAULT_CANDIDATES

OBJECTS = {"marker": "040_large_marker", "mug": "025_mug", "sponge": "026_sponge"}
TARGET_S = 2.0


def shared() -> Path:
    """Return `PINCHGRASP_SHARED`, else `../shared` beside the repository."""
    env = os.environ.get("PINCHGRASP_SHARED")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "shared"


def main() -> int:
    """Run the benchmark, print and write the table; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--candidates", type=int, default=DEFAULT_CANDIDATES)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "out")
    args = parser.parse_args()
    hand = pg.Hand.dlr_hand2()
    rows = []
    for label, ycb in OBJECTS.items():
        path = shared() / "assets" / "objects" / "ycb" / ycb / "textured.obj"
        if not path.is_file():
            print(f"missing {path}; set PINCHGRASP_SHARED", file=sys.stderr)
            return 2
        totals, stages = [], []
        for run in range(args.runs):
            t = time.perf_counter()
            mesh = Mesh.load(path)
            loaded = time.perf_counter() - t
            result = plan(
                mesh, hand, ["thumb", "index"], "pinch", top=5, seed=run, candidates=args.candidates
            )
            totals.append(time.perf_counter() - t)
            stages.append((loaded, result.timings["contacts"], result.timings["solve"]))
            last = result
        med = statistics.median(totals)
        load, contacts, solve = (statistics.median(s[k] for s in stages) for k in range(3))
        rows.append(
            f"| {label} (`{ycb}`) | {med:.2f} | {max(totals):.2f} | {load:.2f} | {contacts:.2f} "
            f"| {solve:.2f} | {last.feasible}/{last.candidates} | "
            f"{last.collision_free if last.collision_checked else 'n/a'} | "
            f"{'yes' if med < TARGET_S else 'NO'} |"
        )
        print(rows[-1])
    table = "\n".join(
        [
            "# Mesh to ranked grasps (`benchmarks/plan.py`)",
            "",
            f"DLR Hand II, thumb-index pinch, top 5, {args.candidates} candidate contact sets, "
            f"median of {args.runs} runs (seeds 0..{args.runs - 1}), {os.cpu_count()} cores. "
            "Total = mesh load + contact sampling and quality + batch solve (the defaults: "
            "collisions avoided) + ranking. Last two counts: from the last run.",
            "",
            "| object | median total (s) | max (s) | load (s) | contacts (s) | solve (s) "
            "| verified | collision free | < 2 s |",
            "|---|---|---|---|---|---|---|---|---|",
            *rows,
            "",
        ]
    )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "plan.md").write_text(table)
    print(f"wrote {args.out / 'plan.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
