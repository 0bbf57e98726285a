"""Verified grasps per second of ``pinchgrasp.dataset``: local engine against Ray clusters.

Builds the same dataset (the YCB meshes of the shared assets, DLR Hand II, thumb-index
pinch) with the local engine and on local Ray clusters of 1 and 2 worker processes, with
and without the collision check (when the build has it), each after one cold run that
starts the workers; checks that every engine wrote the same rows, and times where a
chunk's work goes (contact sampling in Python, the batch solve and the collision check in
Rust). Writes ``benchmarks/out/dataset.md``.

Run: ``python benchmarks/dataset.py [--per-object N] [--chunk-size N] [--out FILE]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from common import REPO, shared_dir

import pinchgrasp as pg
from pinchgrasp.dataset import build_dataset, find_objects, plan_units, read_dataset
from pinchgrasp.dataset.plan import DatasetSpec
from pinchgrasp.mesh import Mesh
from pinchgrasp.planning.contacts import candidate_contact_sets

FINGERS = ("thumb", "index")


@dataclass(frozen=True)
class Run:
    """One timed build of the dataset."""

    engine: str
    workers: int
    threads: int
    collisions: bool
    seconds: float
    candidates: int
    feasible: int
    grasps: int
    load: float

    @property
    def rate(self) -> float:
        """Verified grasps per second."""
        return self.grasps / self.seconds

    @property
    def candidate_rate(self) -> float:
        """Contact sets processed per second."""
        return self.candidates / self.seconds


def build(
    objects: Path,
    out: Path,
    engine: str,
    threads: int | None,
    collisions: bool,
    args: argparse.Namespace,
) -> tuple[Run, Any]:
    """Build the dataset into a fresh folder; return the run and its rows."""
    load = os.getloadavg()[0]
    start = time.perf_counter()
    report = build_dataset(
        objects,
        "dlr2",
        FINGERS,
        per_object=args.per_object,
        chunk_size=args.chunk_size,
        out=out,
        engine=engine,
        check_collisions=collisions,
        threads=threads,
        progress=False,
    )
    seconds = time.perf_counter() - start
    assert report.complete
    workers = int(ray_cpus()) if engine == "ray" else 1
    solver_threads = 1 if engine == "ray" else (threads or os.cpu_count() or 1)
    run = Run(
        engine, workers, solver_threads, collisions, seconds, report.candidates,
        report.feasible, report.grasps, load,
    )  # fmt: skip
    print(run, flush=True)
    return run, read_dataset(out)


def ray_cpus() -> float:
    """CPUs of the running Ray cluster."""
    import ray

    return float(ray.cluster_resources().get("CPU", 0))


def phases(objects: Path, args: argparse.Namespace) -> dict[str, float]:
    """Return the seconds of each phase over all units (one process, one solver thread).

    Mesh loading, contact sampling, the batch solve, and the batch solve with the collision
    check.
    """
    hand = pg.Hand.dlr_hand2()
    spec = DatasetSpec(
        hand=hand,
        fingers=FINGERS,
        grasp=("pinch", "pinch"),
        per_object=args.per_object,
        chunk_size=args.chunk_size,
        seed=0,
        options=pg.SolveOptions(),
    )
    spent = {"load": 0.0, "contacts": 0.0, "solve": 0.0, "solve_collisions": 0.0}
    meshes: dict[str, Mesh] = {}
    for unit in plan_units(spec, find_objects(objects)):
        t0 = time.perf_counter()
        if unit.source.name not in meshes:
            meshes[unit.source.name] = Mesh.load(unit.source.path, name=unit.source.name)
        mesh = meshes[unit.source.name]
        t1 = time.perf_counter()
        sets = candidate_contact_sets(mesh, 2, unit.count, seed=unit.seed)
        t2 = time.perf_counter()
        kw: dict[str, Any] = {"fingers": list(FINGERS), "seed": unit.seed, "threads": 1}
        pg.solve_batch(hand, sets.points, sets.normals, **kw)
        t3 = time.perf_counter()
        pg.solve_batch(hand, sets.points, sets.normals, obstacles=[(mesh, np.eye(4))], **kw)
        t4 = time.perf_counter()
        spent["load"] += t1 - t0
        spent["contacts"] += t2 - t1
        spent["solve"] += t3 - t2
        spent["solve_collisions"] += t4 - t3
    return spent


def main() -> None:
    """Time the runs, check their rows agree, write the Markdown table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--objects", type=Path, default=shared_dir() / "assets/objects/ycb")
    parser.add_argument("--per-object", type=int, default=128, help="contact sets per object")
    parser.add_argument("--chunk-size", type=int, default=16, help="contact sets per chunk")
    parser.add_argument("--out", type=Path, default=REPO / "benchmarks/out/dataset.md")
    parser.add_argument("--repeats", type=int, default=2, help="timed runs; the fastest counts")
    args = parser.parse_args()
    import ray

    objects = find_objects(args.objects)
    modes = [False, True]
    runs: list[Run] = []
    rows: dict[bool, list[Any]] = {m: [] for m in modes}
    startup: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for config in ("local", "local1", "ray1", "ray2"):
            engine = "ray" if config.startswith("ray") else "local"
            threads = 1 if config == "local1" else None
            t0 = time.perf_counter()
            if engine == "ray":
                ray.init(num_cpus=int(config[-1]), include_dashboard=False, logging_level="ERROR")
            startup[f"{config} init"] = time.perf_counter() - t0
            try:
                # a first (cold) run starts the workers and imports scipy in them
                cold, _ = build(
                    args.objects, Path(tmp) / f"{config}-cold", engine, threads, False, args
                )
                startup[f"{config} cold run"] = cold.seconds
                for mode in modes:
                    best: Run | None = None
                    for repeat in range(args.repeats):  # the fastest of the repeats
                        out = Path(tmp) / f"{config}-{mode}-{repeat}"
                        run, table = build(args.objects, out, engine, threads, mode, args)
                        rows[mode].append(table)
                        best = run if best is None or run.seconds < best.seconds else best
                    assert best is not None
                    runs.append(best)
            finally:
                if engine == "ray":
                    ray.shutdown()
    same = all(t.equals(ts[0]) for ts in rows.values() for t in ts[1:])
    spent = phases(args.objects, args)
    write_report(args, objects, runs, startup, same, spent)
    print(args.out.read_text(encoding="utf-8"))


def write_report(
    args: argparse.Namespace,
    objects: list[Any],
    runs: list[Run],
    startup: dict[str, float],
    same: bool,
    spent: dict[str, float],
) -> None:
    """Write the Markdown report."""
    units = len(objects) * -(-args.per_object // args.chunk_size)
    lines = [
        "# Dataset throughput: local engine against Ray (`benchmarks/dataset.py`)",
        "",
        f"{len(objects)} YCB meshes ({', '.join(o.name for o in objects)}), DLR Hand II, "
        f"thumb-index pinch, {args.per_object} contact sets per object in chunks of "
        f"{args.chunk_size} ({units} work units); {os.cpu_count()} cores, Python "
        f"{platform.python_version()}. Runs on warm workers (after one cold run each), the "
        f"fastest of {args.repeats}. "
        f"Every engine wrote the same rows: {'yes' if same else 'NO'}.",
        "",
        "| collision check | engine | worker processes | solver threads each | seconds "
        "| contact sets/s | solver-verified | kept (verified grasps) | grasps/s "
        "| wall time vs local | load avg at start |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    base = {r.collisions: r for r in runs if r.engine == "local" and r.threads > 1}
    single = {r.collisions: r for r in runs if r.engine == "local" and r.threads == 1}
    for r in runs:
        lines.append(
            f"| {'yes' if r.collisions else 'no'} | {r.engine} | {r.workers} | {r.threads} "
            f"| {r.seconds:.2f} | {r.candidate_rate:.1f} | {r.feasible} | {r.grasps} "
            f"| {r.rate:.1f} | {(r.seconds / base[r.collisions].seconds - 1) * 100:+.0f} % "
            f"| {r.load:.2f} |"
        )
    lines += ["", "Start-up, not in the times above: " + ", ".join(
        f"{k} {v:.1f} s" for k, v in startup.items()
    ) + ".", ""]  # fmt: skip
    for mode in sorted(base):
        by = {r.workers: r for r in runs if r.engine == "ray" and r.collisions == mode}
        local = base[mode]
        label = "with the collision check" if mode else "without the collision check"
        one = single[mode]
        lines.append(
            f"- {label}: Ray on 2 workers takes {(by[2].seconds / local.seconds - 1) * 100:+.0f} "
            f"% wall time against local on 2 threads; Ray on 1 worker "
            f"{(by[1].seconds / one.seconds - 1) * 100:+.0f} % against local on 1 thread (the "
            f"overhead of Ray on the same core); 1 -> 2 Ray workers "
            f"{by[1].seconds / by[2].seconds:.2f}x the throughput."
        )
    total = spent["load"] + spent["contacts"] + spent["solve"]
    lines += [
        "",
        f"Where the time goes (all units, one process, one solver thread): contact sampling "
        f"(Python, one core) {spent['contacts']:.2f} s, mesh loading {spent['load']:.2f} s, "
        f"batch solve {spent['solve']:.2f} s without the collision check "
        f"({spent['solve'] / total * 100:.0f} % of those three) and "
        f"{spent['solve_collisions']:.2f} s with it.",
        "",
    ]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines), encoding="utf-8")


if __name__ == "__main__":
    main()
