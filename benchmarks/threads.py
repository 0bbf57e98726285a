"""Thread scaling of ``solve_batch`` against this machine's own ceiling, over many turns.

``python benchmarks/threads.py [--repeats 15] [--problems 1000] [--hands dlr2,allegro,...]``

For every case of ``benchmarks/run.py`` (the same generated problems), each turn times the
whole batch with ``threads=1``, with all threads, and solved twice at once by two
independent one-thread calls (``common.pair_wall``: what two cores give this very work with
nothing shared). Reported per case, from the medians over the turns: all ÷ one (one-thread
wall / all-threads wall) and the ceiling (2 × one-thread wall / two-at-once wall), and their
quotient. ``run.py`` keeps the fastest of 5 turns instead; on a shared VM whose speed moves
between turns, medians over more turns say more about the ratio. Writes
``benchmarks/out/threads.md``. Times are wall-clock seconds (``time.perf_counter``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import common  # noqa: E402
from common import REPO, Case, HandCase  # noqa: E402

import pinchgrasp as pg  # noqa: E402

HANDS = ("dlr2", "allegro", "leap", "ability")
KNOWN = (*HANDS, "shadow")


def turns(hc: HandCase, case: Case, problems: int, repeats: int) -> dict[str, float]:
    """Median wall times (s) of one thread, all threads and two at once over ``repeats`` turns."""
    probs = common.make_problems(hc, case, problems)
    batch = common.batch_runner(hc, probs)
    b = len(probs)
    batch(0, b, None)  # warm-up: the thread pool and the per-thread buffers
    times: dict[str, list[float]] = {"one": [], "all": [], "pair": []}
    for _ in range(repeats):
        times["one"].append(common.timed(batch, 0, b, 1)[1])
        times["all"].append(common.timed(batch, 0, b, None)[1])
        times["pair"].append(common.pair_wall(batch, b))
    return {k: statistics.median(v) for k, v in times.items()}


def table(rows: list[tuple[str, dict[str, float]]]) -> str:
    """Markdown table of the cases' medians and ratios."""
    lines = [
        "| case | one thread ms | all threads ms | two at once ms | all ÷ one | ceiling "
        "| all ÷ one ÷ ceiling |",
        "|---|---|---|---|---|---|---|",
    ]
    for label, t in rows:
        ratio, ceiling = t["one"] / t["all"], 2.0 * t["one"] / t["pair"]
        lines.append(
            f"| {label} | {1e3 * t['one']:.1f} | {1e3 * t['all']:.1f} | {1e3 * t['pair']:.1f} "
            f"| {ratio:.2f} | {ceiling:.2f} | {ratio / ceiling:.2f} |"
        )
    return "\n".join(lines)


def main() -> None:
    """Parse arguments, time every case, write the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15, help="turns per case (default 15)")
    parser.add_argument("--problems", type=int, default=1000, help="batch size (default 1000)")
    parser.add_argument("--hands", default=",".join(HANDS), help="comma-separated hand names")
    args = parser.parse_args()
    hands = [h.strip() for h in args.hands.split(",") if h.strip()]
    if args.repeats < 1 or args.problems < 1:
        parser.error("--repeats and --problems: at least 1")
    unknown = sorted(set(hands) - set(KNOWN))
    if unknown or not hands:
        parser.error(f"--hands: unknown {unknown}; choose from {', '.join(KNOWN)}")
    cases = common.make_cases(hands, (2, 4))
    loaded = common.load_hands(hands)
    rows = []
    for case in cases:
        rows.append((case.label, turns(loaded[case.hand], case, args.problems, args.repeats)))
        print(table(rows[-1:]).splitlines()[-1], flush=True)
    text = (
        "# Thread scaling of solve_batch (medians over turns)\n\n"
        f"`python benchmarks/threads.py --repeats {args.repeats} --problems {args.problems} "
        f"--hands {','.join(hands)}`, {os.cpu_count()} cores, pinchgrasp {pg.__version__}. "
        "Per turn: the batch with one thread, with all threads, and twice at once by two "
        "independent one-thread calls; medians over the turns. all ÷ one = one thread / all "
        "threads; ceiling = 2 × one thread / two at once, what two cores give this work with "
        "nothing shared.\n\n" + table(rows) + "\n"
    )
    out = Path(REPO) / "benchmarks" / "out" / "threads.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
