"""The ``pinchgrasp`` command line.

Subcommands
-----------
demo
    Solve a built-in example (a thumb-index pinch read off the DLR Hand II with
    seed 0) and print the result.
hands
    List the built-in hands; ``hands describe FILE`` prints a URDF or MJCF hand's
    finger specs (inferred when it has no sidecar) as a sidecar TOML to edit.
plan
    Ranked, verified grasps of an object mesh; JSON result, PNG and HTML pictures.
solve
    The contact sets of a problem file in, a JSON result out.
dataset
    Verified collision-free grasps over a folder of meshes, to Parquet.
bench
    A quick solver throughput run on generated problems.

Each subcommand of :mod:`pinchgrasp.commands` has ``add_parser(subparsers)``
(registering its parser with ``set_defaults(func=run)``, ``run(args) -> int``).
Errors of bad input (any :class:`pinchgrasp.PinchGraspError`, unreadable files)
are printed as one line on stderr with exit status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence

import numpy as np

from pinchgrasp._core import Hand, PinchGraspError, Solution, generate_problem, solve

#: Exit status for bad input (as argparse uses for bad arguments).
EXIT_BAD_INPUT = 2


def _print_solution(hand: Hand, sol: Solution) -> None:
    """Print a solution readably: errors in mm, joints in rad and degrees."""
    print(f"feasible: {sol.feasible}  ({sol.reason})")
    print(f"iterations: {sol.iterations}, restarts: {sol.restarts}, termination: {sol.termination}")
    print("contacts:")
    for c in sol.contacts:
        slide = "" if c.slide is None else f", slide {c.slide * 1e3:.2f} mm"
        print(
            f"  {c.finger:<8} {c.grasp:<9} position error {c.position_error * 1e3:.4f} mm, "
            f"axis.n {c.axis_dot:+.4f}, pad.n {c.pad_dot:+.4f}{slide}, ok {c.ok}"
        )
    print("wrist X_WH (world <- hand root, m):")
    with np.printoptions(precision=5, suppress=True):
        for row in sol.wrist:
            print("  " + " ".join(f"{v:+.5f}" for v in row))
    print("joints (rad, deg):")
    limits = hand.joint_limits
    for name, value in sol.joints.items():
        lower, upper = limits[name]
        print(
            f"  {name:<24} {value:+.5f} rad  {math.degrees(value):+8.3f} deg"
            f"   [{lower:+.3f}, {upper:+.3f}]"
        )


def _demo(args: argparse.Namespace) -> int:
    """Solve the built-in thumb-index pinch on the DLR Hand II."""
    hand = Hand.dlr_hand2()
    fingers = ["thumb", "index"]
    problem = generate_problem(hand, fingers, "pinch", seed=args.seed)
    print(f"hand: {hand.name}; thumb-index pinch generated reachable with seed {args.seed}")
    sol = solve(
        hand,
        problem["points"],
        problem["normals"],
        fingers=problem["fingers"],
        grasp=problem["grasp"],
        seed=args.seed,
    )
    _print_solution(hand, sol)
    return 0 if sol.feasible else 1


def _hands(_args: argparse.Namespace) -> int:
    """List the built-in hands."""
    for name in Hand.builtin_names():
        hand = Hand.builtin(name)
        print(
            f"{name}: {hand.name}, fingers {', '.join(hand.finger_names)}; "
            f"{len(hand.joint_names)} joints, {hand.n_dofs} DOF"
        )
    return 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="pinchgrasp",
        description="Hand configurations for precision and pinch grasps.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="solve a built-in thumb-index pinch on the DLR Hand II")
    demo.add_argument("--seed", type=int, default=0, help="problem and solver seed (default 0)")
    demo.set_defaults(func=_demo)
    hands = sub.add_parser("hands", help="list the built-in hands; `hands describe FILE`")
    hands.set_defaults(func=_hands)
    from pinchgrasp.commands import bench, dataset, plan, solve
    from pinchgrasp.commands import hands as hands_command

    hands_command.add_parser(hands)

    for command in (plan, solve, dataset, bench):
        command.add_parser(sub)
    return parser


def _one_line(message: str) -> str:
    """``message`` on one line: its non-blank lines, stripped, joined by ``"; "``."""
    return "; ".join(line.strip() for line in message.splitlines() if line.strip())


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name; ``sys.argv[1:]`` if None.

    Returns
    -------
    int
        The exit status: 0 on success, 1 when no feasible grasp was found (demo,
        plan, solve), 2 for bad input (the message names it, on stderr).
    """
    args = _parser().parse_args(sys.argv[1:] if argv is None else list(argv))
    try:
        status: int = args.func(args)
    except (PinchGraspError, OSError) as exc:
        print(f"pinchgrasp {args.command}: error: {_one_line(str(exc))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return status


if __name__ == "__main__":
    raise SystemExit(main())
