"""Planning on the YCB scans the constants were not tuned on, beside the tuned ones.

The repair and avoidance constants of the solver were tuned on thumb-index pinches of the
marker, mug and sponge (``collisions.OBJECTS``) at seed 1. Here ``pinchgrasp.planning.plan``
(thumb-index pinch, ``avoid_collisions=True``, top 5) runs on all eight scans with other
seeds, for each hand; per scan: candidates solved, verified, collision-free of verified, and
collision-free grasps among the 5 returned. The tuned and holdout rows are summed apart so
that their collision-free shares can be compared.

    python benchmarks/holdout.py [--seeds 2 3] [--candidates 48]
        [--hands dlr2,allegro,leap,ability,shadow]

Writes ``benchmarks/out/holdout.md``. Needs the shared assets.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from collisions import HOLDOUT, OBJECTS
from common import REPO, load_hands, shared_dir

import pinchgrasp as pg
from pinchgrasp.planning import plan


def run(hands: list[str], seeds: list[int], candidates: int) -> list[dict[str, Any]]:
    """One row per (hand, scan, seed)."""
    rows: list[dict[str, Any]] = []
    ycb = shared_dir() / "assets" / "objects" / "ycb"
    meshes = {name: pg.Mesh.load(ycb / name / "textured.obj") for name in OBJECTS + HOLDOUT}
    for hand_name, case in load_hands(hands).items():
        for name, mesh in meshes.items():
            for seed in seeds:
                result = plan(
                    mesh, case.hand, ["thumb", "index"], "pinch", top=5, seed=seed,
                    candidates=candidates, avoid_collisions=True,
                )  # fmt: skip
                row = {
                    "hand": hand_name,
                    "object": name,
                    "set": "tuned" if name in OBJECTS else "holdout",
                    "seed": seed,
                    "solved": result.candidates,
                    "verified": result.feasible,
                    "free": result.collision_free,
                    "top_free": sum(bool(g.collision_free) for g in result.grasps),
                    "top": len(result.grasps),
                }
                rows.append(row)
                print(row, flush=True)
    return rows


def pct(a: int, b: int) -> str:
    """Return ``a`` of ``b`` as a percentage."""
    return f"{100.0 * a / b:.0f} %" if b else "-"


def table(rows: list[dict[str, Any]]) -> str:
    """Markdown: per-row table, then per hand the tuned and holdout sums."""
    lines = [
        "| hand | object | set | seed | solved | verified | collision-free of verified "
        "| collision-free of top 5 |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['hand']} | {r['object']} | {r['set']} | {r['seed']} | {r['solved']} "
            f"| {r['verified']} | {r['free']} ({pct(int(r['free']), int(r['verified']))}) "
            f"| {r['top_free']} / {r['top']} |"
        )
    lines += [
        "",
        "| hand | set | verified | collision-free of verified | collision-free of top 5 |",
        "|---|---|---|---|---|",
    ]
    for hand in dict.fromkeys(str(r["hand"]) for r in rows):
        for which in ("tuned", "holdout"):
            sel = [r for r in rows if r["hand"] == hand and r["set"] == which]
            v = sum(int(r["verified"]) for r in sel)
            f = sum(int(r["free"]) for r in sel)
            tf = sum(int(r["top_free"]) for r in sel)
            t = sum(int(r["top"]) for r in sel)
            lines.append(
                f"| {hand} | {which} | {v} | {f} ({pct(f, v)}) | {tf} / {t} ({pct(tf, t)}) |"
            )
    return "\n".join(lines)


def main() -> None:
    """Parse arguments, run, write the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[2, 3])
    parser.add_argument("--candidates", type=int, default=48)
    parser.add_argument("--hands", default="dlr2,allegro,leap,ability,shadow")
    args = parser.parse_args()
    hands = [h.strip() for h in args.hands.split(",") if h.strip()]
    rows = run(hands, args.seeds, args.candidates)
    seeds = " ".join(str(s) for s in args.seeds)
    text = (
        "# Planning on tuned and holdout YCB scans (thumb-index pinch, avoidance, top 5)\n\n"
        f"`python benchmarks/holdout.py --seeds {seeds} --candidates {args.candidates} "
        f"--hands {','.join(hands)}`\n\n" + table(rows) + "\n"
    )
    out = Path(REPO) / "benchmarks" / "out" / "holdout.md"
    out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
