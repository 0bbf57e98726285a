"""Collision-free verified grasps per second, end to end: mesh files in, Parquet rows out.

For every hand and grasp case, :func:`pinchgrasp.dataset.build_dataset` runs with its
defaults (collisions avoided, only collision-free verified grasps written) on the YCB scans
of the shared assets, with the local engine on every core. Reported per run: the yield at
each stage (contact sets, force closure, verified, collision free = rows) and the rows per
second of wall time, mesh loading and Parquet writing included. The figures people compare
grasp pipelines by are this rate and this yield; the published ones of other pipelines are
listed beside ours in the output, marked as published (other hardware, other hands, other
acceptance tests: context, not a like-for-like comparison).

Run: ``python benchmarks/valid_grasps.py [--per-object N] [--hands dlr2 allegro ...]
[--repeats K] [--out FILE]``. The headline case (DLR Hand II, thumb-index pinch) is run
``--repeats`` times; the spread over those runs is reported.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from common import REPO, load_hands, shared_dir

from pinchgrasp.dataset import build_dataset

#: Fingers of the two grasp cases per hand: a thumb-index pinch, a three-finger precision.
CASES: dict[str, dict[str, tuple[str, ...]]] = {
    "dlr2": {"pinch": ("thumb", "index"), "precision": ("thumb", "index", "middle")},
    "allegro": {"pinch": ("thumb", "index"), "precision": ("thumb", "index", "middle")},
    "leap": {"pinch": ("thumb", "index"), "precision": ("thumb", "index", "middle")},
    "ability": {"pinch": ("thumb", "index"), "precision": ("thumb", "index", "middle")},
    "shadow": {"pinch": ("thumb", "index"), "precision": ("thumb", "index", "middle")},
}

#: Published figures of other pipelines (not measured here).
PUBLISHED = [
    ("Lightning Grasp", "300-1000 grasps/s", "one A100 GPU, collision-filtered"),
    ("BODex", "> 49 grasps/s", "one RTX 3090; about 75 % pass its MuJoCo test"),
    ("DexGraspNet", "about 0.5 grasps/s", "GPU, simulated-annealing optimisation"),
]


@dataclass(frozen=True)
class Run:
    """One timed dataset build."""

    hand: str
    grasp: str
    fingers: tuple[str, ...]
    objects: int
    candidates: int
    force_closure: int
    verified: int
    rows: int
    seconds: float
    cpu_seconds: float
    load: float

    @property
    def rate(self) -> float:
        """Collision-free verified rows per second of wall time."""
        return self.rows / self.seconds

    @property
    def cpu_rate(self) -> float:
        """Rows per CPU second of this process (all its threads): the rate on one idle core."""
        return self.rows / self.cpu_seconds

    def share(self, count: int) -> str:
        """`count` as a percentage of the candidates."""
        return f"{100.0 * count / max(self.candidates, 1):.1f} %"


def run_case(
    hand_name: str, grasp: str, fingers: tuple[str, ...], objects: Path, per_object: int
) -> Run:
    """Build one dataset into a temporary folder and time it, start to end."""
    hand = load_hands([hand_name])[hand_name].hand
    with tempfile.TemporaryDirectory() as tmp:
        load = os.getloadavg()[0]
        start, cpu_start = time.perf_counter(), time.process_time()
        report = build_dataset(
            objects,
            hand,
            fingers,
            grasp,
            per_object=per_object,
            out=Path(tmp) / "grasps.parquet",
            progress=False,
        )
        seconds = time.perf_counter() - start
        cpu_seconds = time.process_time() - cpu_start
    return Run(
        hand=hand_name,
        grasp=grasp,
        fingers=fingers,
        objects=report.objects,
        candidates=report.candidates,
        force_closure=report.force_closure,
        verified=report.feasible,
        rows=report.grasps,
        seconds=seconds,
        cpu_seconds=cpu_seconds,
        load=load,
    )


def table(runs: list[Run]) -> list[str]:
    """Markdown rows of the runs."""
    lines = [
        "| hand | grasp | fingers | sets | force closure | verified | collision free (rows) "
        "| s | rows/s | rows per CPU s | load at start |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in runs:
        lines.append(
            f"| {r.hand} | {r.grasp} | {','.join(r.fingers)} | {r.candidates} "
            f"| {r.share(r.force_closure)} | {r.share(r.verified)} | {r.share(r.rows)} "
            f"| {r.seconds:.1f} | {r.rate:.0f} | {r.cpu_rate:.0f} | {r.load:.1f} |"
        )
    return lines


def main() -> None:
    """Run the cases and write the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=Path, default=shared_dir() / "assets/objects/ycb")
    parser.add_argument("--per-object", type=int, default=1024, help="contact sets per object")
    parser.add_argument(
        "--matrix-per-object", type=int, default=128, help="sets per object, other cases"
    )
    parser.add_argument("--hands", nargs="+", default=list(CASES), choices=list(CASES))
    parser.add_argument("--repeats", type=int, default=3, help="runs of the headline case")
    parser.add_argument("--out", type=Path, default=REPO / "benchmarks/out/valid_grasps.md")
    args = parser.parse_args()

    headline = [
        run_case("dlr2", "pinch", CASES["dlr2"]["pinch"], args.objects, args.per_object)
        for _ in range(args.repeats)
    ]
    for r in headline:
        print(f"headline: {r.rows} rows of {r.candidates} sets in {r.seconds:.1f} s "
              f"({r.rate:.0f}/s)", flush=True)  # fmt: skip
    matrix = []
    for hand in args.hands:
        for grasp, fingers in CASES[hand].items():
            run = run_case(hand, grasp, fingers, args.objects, args.matrix_per_object)
            print(*table([run])[2:], flush=True)
            matrix.append(run)

    rates = [r.rate for r in headline]
    cpu_rates = [r.cpu_rate for r in headline]
    lines = [
        "# Collision-free verified grasps per second, end to end",
        "",
        f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
        f"`python benchmarks/valid_grasps.py --per-object {args.per_object} "
        f"--matrix-per-object {args.matrix_per_object} --repeats {args.repeats}`.",
        "Mesh files in (the YCB scans), Parquet rows out, local engine on every core, the",
        "dataset defaults: collisions avoided, only collision-free verified grasps written.",
        "Rows per CPU second count the CPU time of the process's threads: the rate on one",
        "core that nothing else uses, whatever else the shared machine runs (load: its",
        "1-minute load average as a run starts).",
        "",
        f"## Headline: DLR Hand II, thumb-index pinch, {args.per_object} sets per object",
        "",
        f"Rows per second over {len(rates)} runs: median {statistics.median(rates):.0f}, "
        f"min {min(rates):.0f}, max {max(rates):.0f}; per CPU second: median "
        f"{statistics.median(cpu_rates):.0f}, min {min(cpu_rates):.0f}, "
        f"max {max(cpu_rates):.0f}.",
        "",
        *table(headline),
        "",
        f"## Every hand and case, {args.matrix_per_object} sets per object",
        "",
        *table(matrix),
        "",
        "## Published figures of other pipelines (not measured here)",
        "",
        "| pipeline | valid grasps per second | setting |",
        "|---|---|---|",
        *[f"| {name} | {rate} | {setting} |" for name, rate, setting in PUBLISHED],
        "",
    ]
    args.out.write_text("\n".join(lines))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
