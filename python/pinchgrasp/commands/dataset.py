"""``pinchgrasp dataset``: verified, collision-free grasps over a folder of meshes, to Parquet.

Example (one line)::

    pinchgrasp dataset --objects ycb/ --hand dlr2 --fingers thumb,index --grasp pinch
        --per-object 256 --out grasps.parquet --engine ray --address auto

Run again with the same arguments to resume an interrupted run.
"""

from __future__ import annotations

import argparse
from typing import Any

from pinchgrasp.commands.common import (
    add_collision_mode_arguments,
    add_hand_arguments,
    add_progress_argument,
    avoid_collisions,
    parse_fingers,
    parse_grasp,
    progress_enabled,
)
from pinchgrasp.dataset.plan import DEFAULT_CHUNK_SIZE, ENGINES

__all__ = ["add_parser", "run"]


def add_parser(sub: Any) -> None:
    """Register ``dataset``."""
    p: argparse.ArgumentParser = sub.add_parser(
        "dataset",
        help="verified collision-free grasps over a folder of meshes, to Parquet (local or Ray)",
        description=(
            "Sample contact sets on every mesh (.obj, .stl, .ply; YCB <id>/textured.obj), "
            "solve them with the object as an obstacle, keep the verified collision-free "
            "grasps and write one Parquet row per grasp, in chunks: run again with the same "
            "arguments to resume an interrupted run."
        ),
    )
    p.add_argument("--objects", required=True, nargs="+", help="mesh folder(s) or files")
    add_hand_arguments(p)
    p.add_argument("--fingers", default="thumb,index", help="one finger per contact")
    p.add_argument(
        "--grasp", default="pinch", help="pinch or precision, or one per contact (pinch)"
    )
    p.add_argument("--per-object", type=int, default=256, help="contact sets tried per object")
    p.add_argument("--out", default="grasps.parquet", help="dataset folder (grasps.parquet)")
    p.add_argument("--engine", choices=ENGINES, default="local", help="local (default) or ray")
    p.add_argument("--address", default=None, help="Ray cluster address (default: start one)")
    p.add_argument("--seed", type=int, default=0, help="dataset seed (default 0)")
    p.add_argument(
        "--chunk-size", type=int, default=DEFAULT_CHUNK_SIZE, help="contact sets per work unit"
    )
    p.add_argument("--threads", type=int, default=None, help="local: solver threads (all)")
    p.add_argument("--cpus-per-task", type=int, default=1, help="ray: CPUs per task (1)")
    p.add_argument("--max-retries", type=int, default=3, help="ray: reruns of a lost task (3)")
    p.add_argument("--max-chunks", type=int, default=None, help="stop after this many chunks")
    mode = add_collision_mode_arguments(p)
    mode.add_argument(
        "--no-collisions",
        action="store_true",
        help="no collision check at all: every verified grasp is a row",
    )
    p.add_argument(
        "--simulate",
        action="store_true",
        help="test every row's grasp in MuJoCo: columns held, displacement, rotation, "
        "failed_direction (extra sim)",
    )
    p.add_argument(
        "--keep-colliding",
        action="store_true",
        help="also write colliding grasps (collision_free false)",
    )
    add_progress_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Build or resume the dataset of the parsed arguments and print what was done.

    Returns
    -------
    int
        0 on success (complete, or stopped by ``--max-chunks``).
    """
    from pinchgrasp.dataset.build import build_dataset
    from pinchgrasp.hands import load_hand

    report = build_dataset(
        args.objects,
        load_hand(args.hand, args.sidecar),
        parse_fingers(args.fingers),
        parse_grasp(args.grasp),
        per_object=args.per_object,
        out=args.out,
        engine=args.engine,
        address=args.address,
        seed=args.seed,
        chunk_size=args.chunk_size,
        threads=args.threads,
        cpus_per_task=args.cpus_per_task,
        max_retries=args.max_retries,
        max_chunks=args.max_chunks,
        check_collisions=not args.no_collisions,
        avoid_collisions=not args.no_collisions and avoid_collisions(args),
        keep_colliding=args.keep_colliding,
        simulate=args.simulate,
        progress=progress_enabled(args),
    )
    state = "complete" if report.complete else "incomplete: run again to resume"
    if not report.collisions_checked:
        collisions = "not checked"
    else:
        collisions = "avoided" if avoid_collisions(args) else "checked only"
    print(
        f"{report.out}: {report.rows} grasps over {report.objects} objects ({state}); this run "
        f"({report.engine}, {report.chunks_written} chunks): {report.stages.summary()} "
        f"(collisions {collisions}); {report.grasps} rows in {report.seconds:.1f} s "
        f"({report.grasps_per_second:.1f} grasps/s); {report.chunks_skipped} chunks were "
        "already done"
    )
    return 0
