"""``pinchgrasp plan OBJECT_MESH``: ranked grasps of an object, JSON, pictures."""

from __future__ import annotations

import argparse
from typing import Any

from pinchgrasp.commands.common import (
    ProgressBar,
    add_collision_arguments,
    add_hand_arguments,
    add_progress_argument,
    avoid_collisions,
    load_hand,
    load_object,
    parse_fingers,
    parse_grasp,
    progress_enabled,
)


def add_parser(sub: Any) -> None:
    """Register ``plan``."""
    p = sub.add_parser(
        "plan",
        help="plan ranked grasps of an object mesh (contact sets, solve, collisions, rank)",
        description="From an object mesh to ranked, verified grasps: sample contact sets "
        "scored by the Ferrari-Canny epsilon, solve them in a batch, check collisions, rank, "
        "and write a JSON result (schema: pinchgrasp/schemas/plan_result.schema.json) and "
        "pictures.",
    )
    p.add_argument(
        "object", metavar="OBJECT_MESH", help="mesh file (OBJ, STL, PLY; metres) or an example"
    )
    add_hand_arguments(p)
    p.add_argument("--fingers", default="thumb,index", help="fingers, first the thumb")
    p.add_argument("--grasp", default="pinch", help="pinch or precision (or one per finger)")
    p.add_argument("--top", type=int, default=5, help="grasps to report (default 5)")
    p.add_argument("--candidates", type=int, default=None, help="contact sets to solve")
    p.add_argument("--friction", type=float, default=0.5, help="friction coefficient (0.5)")
    p.add_argument("--scale", type=float, default=1.0, help="mesh unit in metres (0.001: mm)")
    p.add_argument("--seed", type=int, default=0, help="sampling and solver seed (default 0)")
    p.add_argument("--threads", type=int, default=None, help="solver threads (default all)")
    add_collision_arguments(p)
    p.add_argument(
        "--simulate",
        action="store_true",
        help="test the collision-free grasps in MuJoCo and rank the held ones first (extra sim)",
    )
    p.add_argument("--out", default=None, help="write the JSON result here")
    p.add_argument("--render", default=None, help="write a PNG of the best grasp here")
    p.add_argument("--html", default=None, help="write an offline 3-D HTML viewer here")
    add_progress_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Plan and report; 0 when at least one verified grasp was found, else 1."""
    from pinchgrasp.planning.plan import DEFAULT_CANDIDATES, plan
    from pinchgrasp.planning.result_json import plan_result_to_dict, write_json

    _require_extras(args)
    hand = load_hand(args.hand, args.sidecar)
    mesh = load_object(args.object, args.scale)
    bar = ProgressBar("solving", progress_enabled(args))
    try:
        result = plan(
            mesh,
            hand,
            parse_fingers(args.fingers),
            parse_grasp(args.grasp),
            top=args.top,
            seed=args.seed,
            candidates=DEFAULT_CANDIDATES if args.candidates is None else args.candidates,
            friction=args.friction,
            threads=args.threads,
            avoid_collisions=avoid_collisions(args),
            collision_depth=args.collision_depth or "first",
            progress=bar,
            simulate=args.simulate,
        )
    finally:
        bar.close()
    avoided = "avoided" if result.collisions_avoided else "checked only"
    held = ""
    if args.simulate:
        simulated = [g.simulation for g in result.grasps if g.simulation is not None]
        held = f", of the top {len(result.grasps)} {sum(s.held for s in simulated)} held"
    print(
        f"{hand.name} on {mesh.name}: {result.stages.summary()} (collisions {avoided}{held}); "
        f"{result.timings['total']:.2f} s"
    )
    for g in result.grasps:
        sol = g.solution
        margin = sol.criteria.get("min_joint_margin", float("nan"))
        collision = {
            True: "collision-free",
            False: "colliding",
            None: "collisions unchecked",
        }[g.collision_free]
        simulation = ""
        if g.simulation is not None:
            simulation = ", held" if g.simulation.held else f", dropped ({g.simulation.failed})"
        print(
            f"  #{g.rank + 1}: quality {g.quality:.4f}, max error "
            f"{sol.max_position_error * 1e3:.3f} mm, min joint margin {margin:.3f}, "
            f"{collision}{simulation}, candidate {g.candidate}"
        )
    if args.out:
        write_json(
            plan_result_to_dict(result, hand_source=args.hand, object_path=args.object), args.out
        )
        print(f"wrote {args.out}")
    if (args.render or args.html) and not result.grasps:
        print("no grasp to draw")
    elif args.render or args.html:
        from pinchgrasp.render import render_html, render_png, scene_from_plan

        scene = scene_from_plan(result, 0)
        if args.render:
            render_png(scene, args.render)
            print(f"wrote {args.render}")
        if args.html:
            render_html(scene, args.html)
            print(f"wrote {args.html}")
    return 0 if result.grasps else 1


def _require_extras(args: argparse.Namespace) -> None:
    """Fail before any work when ``--render``, ``--html`` or ``--simulate`` lacks packages."""
    from pinchgrasp._extras import require

    if args.simulate:
        require("mujoco", "sim", "--simulate")
    for flag, value, modules in (
        ("--render", args.render, ("matplotlib", "trimesh")),
        ("--html", args.html, ("plotly", "trimesh")),
    ):
        if value:
            for module in modules:
                require(module, "render", f"{flag} (pictures)")
