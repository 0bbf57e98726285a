"""The ``pinchgrasp dataset`` subcommand.

Example (one line)::

    pinchgrasp dataset --objects ycb/ --hand dlr2 --fingers thumb,index --grasp pinch
        --per-object 256 --out grasps.parquet --engine ray --address auto

Run again with the same arguments to resume an interrupted run.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from pinchgrasp._core import PinchGraspError
from pinchgrasp.dataset.build import build_dataset
from pinchgrasp.dataset.plan import DEFAULT_CHUNK_SIZE, ENGINES

__all__ = ["add_parser", "run"]


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register the ``dataset`` subcommand.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        What ``ArgumentParser.add_subparsers()`` returned.

    Returns
    -------
    argparse.ArgumentParser
        The subcommand's parser (its ``func`` default is :func:`run`).
    """
    p: argparse.ArgumentParser = subparsers.add_parser(
        "dataset",
        help="verified grasps over a folder of meshes, to Parquet (local or Ray)",
        description=(
            "Sample contact sets on every mesh (.obj, .stl, .ply; YCB <id>/textured.obj), "
            "solve them, keep the verified grasps and write one Parquet row per grasp, in "
            "chunks: run again with the same arguments to resume an interrupted run."
        ),
    )
    p.add_argument("--objects", required=True, nargs="+", help="mesh folder(s) or files")
    p.add_argument("--hand", default="dlr2", help="built-in name, URDF or sidecar (dlr2)")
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
    p.add_argument(
        "--no-collisions", action="store_true", help="keep grasps without a collision check"
    )
    p.add_argument(
        "--avoid-collisions", action="store_true", help="let the solver avoid the object (slow)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    """Build or resume the dataset of the parsed arguments and print what was done.

    Returns
    -------
    int
        0 on success (complete, or stopped by ``--max-chunks``), 2 on bad input.
    """
    grasp: str | list[str] = args.grasp.split(",") if "," in args.grasp else args.grasp
    try:
        report = build_dataset(
            args.objects,
            args.hand,
            args.fingers,
            grasp,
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
            avoid_collisions=args.avoid_collisions,
            progress=not args.no_progress,
        )
    except PinchGraspError as exc:
        print(f"pinchgrasp dataset: error: {exc}", file=sys.stderr)
        return 2
    except ImportError as exc:
        print(
            f"pinchgrasp dataset: error: {exc} (install pinchgrasp[dataset] or pinchgrasp[ray])",
            file=sys.stderr,
        )
        return 2
    state = "complete" if report.complete else "incomplete: run again to resume"
    print(
        f"{report.out}: {report.rows} grasps over {report.objects} objects ({state}); this run "
        f"({report.engine}): {report.chunks_written} chunks, {report.candidates} contact sets, "
        f"{report.feasible} solved, {report.colliding} of them colliding, "
        f"{report.grasps} verified grasps in {report.seconds:.1f} s "
        f"({report.grasps_per_second:.1f} grasps/s); {report.chunks_skipped} chunks were "
        f"already done; collisions {'checked' if report.collisions_checked else 'not checked'}"
    )
    return 0
