"""The hands tried, in one table: ``python benchmarks/hands.py [--problems 200]``.

For the built-in DLR Hand II (sidecar specs), the five URDF hands of ../shared/assets/hands
with finger specs inferred (no sidecar), and the Allegro and Shadow MJCF models
(``Hand.from_mjcf``, specs inferred): format, joints and DOF, couplings, and on
``--problems`` generated all-finger pinch problems (``pg.generate_problem``, seeds 0..n-1)
solved one by one with ``pg.solve`` on one thread, the verified share and the median and
90th-percentile wall time per problem (``time.perf_counter``). Writes
``benchmarks/out/hands.md``. Needs the shared assets and, for the MJCF rows, mujoco.
"""

from __future__ import annotations

import argparse
import statistics
import time
import warnings
from collections.abc import Callable
from pathlib import Path

from common import REPO, shared_dir

import pinchgrasp as pg

URDF_HANDS = {
    "allegro": "allegro_hand/urdf/allegro_hand_right.urdf",
    "leap": "leap_hand/urdf/leap_hand_right.urdf",
    "ability": "ability_hand/urdf/ability_hand_right_large.urdf",
    "shadow": "shadow_hand/urdf/shadow_hand_right.urdf",
    "barrett": "barrett_hand/urdf/bhand_model.urdf",
}
MJCF_HANDS = {
    "allegro": "allegro_hand/mjcf/right_hand.xml",
    "shadow": "shadow_hand/mjcf/right_hand.xml",
}


def cases(hands: Path) -> list[tuple[str, str, str, Callable[[], pg.Hand]]]:
    """(name, format, specs, loader) per hand."""
    out: list[tuple[str, str, str, Callable[[], pg.Hand]]] = [
        ("dlr2", "URDF (built in)", "written", pg.Hand.dlr_hand2)
    ]
    for key, rel in URDF_HANDS.items():
        out.append((key, "URDF", "inferred", lambda p=hands / rel: pg.Hand.from_urdf(p)))
    for key, rel in MJCF_HANDS.items():
        out.append((key, "MJCF", "inferred", lambda p=hands / rel: pg.Hand.from_mjcf(p)))
    return out


def row(name: str, fmt: str, specs: str, make: Callable[[], pg.Hand], n: int) -> str:
    """One table row: the hand's structure and its solve figures."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        hand = make()
    fingers = hand.finger_names
    mimic = len(hand.joint_names) - hand.n_dofs
    couplings = f"{mimic} mimic" if mimic else "none"
    if caught:
        couplings += f"; {len(caught)} tendons warned, not enforced"
    verified, times = 0, []
    for seed in range(n):
        p = pg.generate_problem(hand, fingers, "pinch", seed=seed)
        t = time.perf_counter()
        sol = pg.solve(hand, p["points"], p["normals"], fingers=fingers, grasp="pinch", seed=seed)
        times.append(time.perf_counter() - t)
        verified += sol.reason == "verified"
    q = statistics.quantiles(times, n=10)
    return (
        f"| {name} | {fmt} | {len(fingers)} | {len(hand.joint_names)} / {hand.n_dofs} | "
        f"{couplings} | {specs} | {verified}/{n} ({100 * verified / n:.1f} %) | "
        f"{1e3 * statistics.median(times):.2f} | {1e3 * q[-1]:.2f} |"
    )


def main() -> None:
    """Parse arguments, run every hand, write the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problems", type=int, default=200, help="problems per hand")
    args = parser.parse_args()
    hands = shared_dir() / "assets" / "hands"
    header = (
        "| hand | format | fingers | joints / DOF | couplings | specs | verified | "
        "median ms | p90 ms |\n|---|---|---|---|---|---|---|---|---|"
    )
    rows = [row(*c, n=args.problems) for c in cases(hands)]
    text = (
        "# Hands tried (all-finger pinch, generated problems, one thread)\n\n"
        f"`python benchmarks/hands.py --problems {args.problems}`\n\n"
        + "\n".join([header, *rows])
        + "\n"
    )
    out = Path(REPO) / "benchmarks" / "out" / "hands.md"
    out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
