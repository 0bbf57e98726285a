"""Run the grasp-solver peers side by side on the same problems: ``python benchmarks/run.py``.

Methods: pinchgrasp (``pg.solve`` in a loop on one thread, ``solve_batch(threads=1)``,
``solve_batch(threads=None)``), the SciPy transcription of the paper (``scipy_paper.py``,
subset) and Drake IK (``drake_ik.py``, subset, if pydrake imports). Every answer is judged by
``common.verify``. Writes ``results.md``, ``results.json`` and ``success_vs_time.png`` to
``--out``. Times are wall-clock seconds per problem (``time.perf_counter``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))

import common  # noqa: E402
import drake_ik  # noqa: E402
import numpy as np  # noqa: E402
import scipy_paper  # noqa: E402
from common import Case, HandCase, Problem, verify  # noqa: E402

import pinchgrasp as pg  # noqa: E402

METHODS = {
    "pg_loop": "pinchgrasp solve() loop, 1 thread",
    "pg_loop_same": "the same loop's answers on the peers' problems only (the first n)",
    "pg_batch1": "pinchgrasp solve_batch, threads=1",
    "pg_batchN": "pinchgrasp solve_batch, all threads",
    "scipy": "SciPy paper (LM, finite differences)",
    "drake": "Drake IK (SNOPT)",
    "scipy_fit": "SciPy paper, first start from the points-only fit (fair run)",
    "drake_fit": "Drake IK, first start from the points-only fit (fair run)",
}
BATCH_METHODS = ("pg_batch1", "pg_batchN")


@dataclass
class Config:
    """Sizes of a run (problems per case and method, memory-run size)."""

    n_pg: int
    n_scipy: int
    n_drake: int
    scipy_restarts: int
    drake_restarts: int
    mem_total: int
    mem_batch: int
    counts: tuple[int, ...] = (2, 4)
    batch_repeats: int = 5
    hands: tuple[str, ...] = ("dlr2", "allegro", "leap", "ability")


QUICK = Config(
    n_pg=300, n_scipy=3, n_drake=20, scipy_restarts=1, drake_restarts=20,
    mem_total=30_000, mem_batch=5_000,
)  # fmt: skip
# SciPy on 30 problems a case (it takes 0.04-3 s each): the median of 10 is a small sample
# (Ability four-finger precision: 86 ms over 60 problems, 70-78 ms over their first 10).
# The fair peer run (benchmarks/out/peers_fair.md): equal restart budgets (pinchgrasp's 40),
# every hand, few problems so that it stays within minutes; medians over the same problems
# by ``pg_loop_same``.
FAIR = Config(
    n_pg=100, n_scipy=10, n_drake=20, scipy_restarts=40, drake_restarts=40,
    mem_total=0, mem_batch=1, batch_repeats=1,
    hands=("dlr2", "allegro", "leap", "ability", "shadow", "barrett"),
)  # fmt: skip
FULL = Config(
    n_pg=1000, n_scipy=30, n_drake=50, scipy_restarts=2, drake_restarts=20,
    mem_total=1_000_000, mem_batch=10_000,
)  # fmt: skip


@dataclass
class Record:
    """Raw figures of one method on one case.

    Attributes
    ----------
    times : list of float
        Seconds per problem (batch methods: the batch wall time divided by the batch size,
        repeated per problem).
    ok : list of bool
        Verdict of ``common.verify`` per problem.
    claimed : list of bool or None
        The method's own feasibility flag per problem (pinchgrasp only).
    failures : list of str
        ``"seed: reason"`` of the first rejected answers.
    """

    times: list[float] = field(default_factory=list)
    cpu_times: list[float] = field(default_factory=list)
    ok: list[bool] = field(default_factory=list)
    claimed: list[bool] | None = None
    failures: list[str] = field(default_factory=list)
    wall: float = 0.0
    note: str = ""

    def summary(self) -> dict[str, Any]:
        """Return success rate, median / p90 time (s), problems per second and counts."""
        t = np.asarray(self.times)
        n = len(self.ok)
        out: dict[str, Any] = {
            "n": n,
            "success": float(np.mean(self.ok)) if n else float("nan"),
            "median_s": float(np.median(t)) if n else float("nan"),
            "mean_s": float(np.mean(t)) if n else float("nan"),
            "p90_s": float(np.percentile(t, 90)) if n else float("nan"),
            # CPU time of the solving thread (process_time; one-thread methods only): on a
            # loaded machine a long solve is preempted and its wall time grows, a short one
            # mostly runs within its time slice, so wall-time ratios then favour the faster.
            "median_cpu_s": float(np.median(self.cpu_times)) if self.cpu_times else float("nan"),
            "per_s": n / self.wall if self.wall > 0 else float("nan"),
            "note": self.note,
        }
        if self.claimed is not None:
            out["claimed_not_verified"] = int(
                sum(c and not o for c, o in zip(self.claimed, self.ok))
            )
            out["verified_not_claimed"] = int(
                sum(o and not c for c, o in zip(self.claimed, self.ok))
            )
        return out


def judge(rec: Record, hc: HandCase, pr: Problem, wrist: Any, joints: Any) -> None:
    """Verify one answer and append the verdict (and failure reason) to ``rec``."""
    v = verify(hc, pr, wrist, joints)
    rec.ok.append(v.ok)
    if not v.ok and len(rec.failures) < 10:
        rec.failures.append(f"seed {pr.seed}: {v.reason}")


def run_pg_loop(hc: HandCase, problems: Sequence[Problem]) -> tuple[Record, list[Any]]:
    """``pg.solve`` per problem (seed i for problem i, as ``solve_batch(seed=0)`` does)."""
    rec = Record(claimed=[])
    sols = []
    t_all = time.perf_counter()
    for i, pr in enumerate(problems):
        c0 = time.process_time()
        sol, dt = common.timed(
            pg.solve, hc.hand, pr.points, pr.normals, fingers=pr.fingers, grasp=pr.grasp, seed=i
        )
        rec.cpu_times.append(time.process_time() - c0)
        rec.times.append(dt)
        sols.append(sol)
    rec.wall = time.perf_counter() - t_all
    for pr, sol in zip(problems, sols):
        assert rec.claimed is not None
        rec.claimed.append(bool(sol.feasible))
        judge(rec, hc, pr, sol.wrist, sol.joints)
        if sol.feasible and not rec.ok[-1]:
            rec.failures.append(f"FEASIBLE BUT REJECTED seed {pr.seed}: {sol.reason}")
    return rec, sols


def time_batches(
    hc: HandCase, problems: Sequence[Problem], repeats: int
) -> tuple[dict[str, tuple[Any, float]], float]:
    """``pg.solve_batch`` over all problems of a case, one thread and all threads in turn.

    Each runs ``repeats`` times, alternating, and keeps its fastest wall time (s), as
    ``timeit`` does: other load on the machine only ever adds time, and on two cores it
    falls on the all-threads run more than on the other. Returns, per method of
    ``BATCH_METHODS``, its result and that wall time; and, timed in the same turns, the
    fastest wall time (s) of the reference for the thread scaling: the whole batch solved
    twice at once by two independent one-thread calls (``common.pair_wall``).
    """
    batch = common.batch_runner(hc, problems)
    best: dict[str, tuple[Any, float]] = {}
    pair = float("inf")
    b = len(problems)
    for _ in range(repeats):
        for method, threads in zip(BATCH_METHODS, (1, None)):
            res, dt = common.timed(batch, 0, b, threads)
            if method not in best or dt < best[method][1]:
                best[method] = (res, dt)
        pair = min(pair, common.pair_wall(batch, b))
    return best, pair


def batch_record(hc: HandCase, problems: Sequence[Problem], res: Any, wall: float) -> Record:
    """Return the record of a ``solve_batch`` result; time per problem = wall / B."""
    rec = Record(claimed=[], wall=wall, note="time = batch wall / B")
    rec.times = [wall / len(problems)] * len(problems)
    names = res.joint_names
    feas = res.feasible
    for i, pr in enumerate(problems):
        joints = dict(zip(names, res.joints[i].tolist()))
        assert rec.claimed is not None
        rec.claimed.append(bool(feas[i]))
        judge(rec, hc, pr, res.wrists[i], joints)
        if feas[i] and not rec.ok[-1]:
            rec.failures.append(f"FEASIBLE BUT REJECTED seed {pr.seed}: {res[i].reason}")
    return rec


def run_peer(
    module: Any, hc: HandCase, problems: Sequence[Problem], restarts: int, first: str = "fit"
) -> Record:
    """Run ``module.solve_problems`` (scipy_paper or drake_ik) and verify its answers.

    `first` is the peer's first start: ``"fit"`` (points-only Kabsch fit at mid range) or
    ``"pinchgrasp"`` (``pinchgrasp.first_start``, the start pinchgrasp itself tries first).
    """
    rec = Record()
    t0 = time.perf_counter()
    out = module.solve_problems(hc, problems, restarts=restarts, first=first)
    rec.wall = sum(dt for _, dt, _ in out)  # solving only (plant / parser set-up excluded)
    rec.note = f"restarts <= {restarts}; set-up {time.perf_counter() - t0 - rec.wall:.2f} s untimed"
    for pr, (ans, dt, cpu) in zip(problems, out):
        rec.times.append(dt)
        rec.cpu_times.append(cpu)
        joints = None if ans.joints is None else common.clamped(hc, ans.joints)
        judge(rec, hc, pr, ans.wrist, joints)
    return rec


def subset(rec: Record, n: int, wall_per_problem: bool) -> Record:
    """Return the record of the first ``n`` problems of a pinchgrasp record (the peers')."""
    out = Record(claimed=None if rec.claimed is None else rec.claimed[:n], note=f"first {n}")
    out.times, out.ok, out.failures = rec.times[:n], rec.ok[:n], rec.failures
    out.cpu_times = rec.cpu_times[:n]
    out.wall = sum(out.times) if wall_per_problem else rec.wall * n / max(len(rec.ok), 1)
    return out


def memory_run(hc: HandCase, case: Case, total: int, batch: int) -> dict[str, Any]:
    """Solve ``total`` problems in batches of ``batch`` (all threads); record VmRSS (MiB)."""
    problems = common.make_problems(hc, case, batch)
    P = np.stack([p.points for p in problems])
    N = np.stack([p.normals for p in problems])
    rss = [common.rss_mib()]
    feasible = 0
    t0 = time.perf_counter()
    done = 0
    while done < total:
        res = pg.solve_batch(hc.hand, P, N, fingers=list(case.fingers), grasp=case.grasp, seed=done)
        feasible += int(res.feasible.sum())
        done += batch
        del res
        rss.append(common.rss_mib())
    wall = time.perf_counter() - t0
    return {
        "case": case.label,
        "solves": done,
        "batch": batch,
        "feasible": feasible,
        "wall_s": wall,
        "rss_before_mib": rss[0],
        "rss_after_warmup_mib": rss[1],
        "rss_end_mib": rss[-1],
        "rss_max_mib": max(rss),
        "rss_series_mib": rss,
    }


def fmt_time(s: float) -> str:
    """Format seconds with a unit (µs, ms, s)."""
    if not np.isfinite(s):
        return "—"
    if s < 1e-3:
        return f"{s * 1e6:.0f} µs"
    if s < 1.0:
        return f"{s * 1e3:.1f} ms"
    return f"{s:.2f} s"


def markdown(results: dict[str, dict[str, dict[str, Any]]], meta: dict[str, Any]) -> str:
    """Return the Markdown report: one table row per case and method."""
    lines = [
        "# pinchgrasp benchmark",
        "",
        f"{meta['mode']} run, {meta['machine']}; pinchgrasp {meta['pinchgrasp']}; "
        f"drake: {meta['drake']}.",
        "Every answer is checked by `common.verify` (success = verified). Batch times are the "
        f"fastest of {meta['config']['batch_repeats']} batch wall times (one thread and all "
        "threads in turn) / B (so their median = p90 = mean). ratio = median / pinchgrasp loop "
        "median (same case); compare batch rows with the loop's mean. "
        "claimed-but-rejected: pinchgrasp said feasible, the verifier said no.",
        "",
        "| case | method | n | success | median | p90 | mean | problems/s | ratio | "
        "median CPU | CPU ratio | claimed-but-rejected |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, per in results.items():
        # Against pinchgrasp on the peers' own problems where they were a subset.
        ref = per.get("pg_loop_same", per.get("pg_loop", {}))
        base = ref.get("median_s", float("nan"))
        base_cpu = ref.get("median_cpu_s", float("nan"))
        for m, s in per.items():
            ratio = s["median_s"] / base if base and np.isfinite(base) else float("nan")
            cpu = s.get("median_cpu_s", float("nan"))
            cpu_ratio = cpu / base_cpu if base_cpu and np.isfinite(base_cpu) else float("nan")
            bad = s.get("claimed_not_verified")
            lines.append(
                f"| {label} | {m} | {s['n']} | {100 * s['success']:.1f}% | "
                f"{fmt_time(s['median_s'])} | {fmt_time(s['p90_s'])} | {fmt_time(s['mean_s'])} | "
                f"{s['per_s']:.3g} | "
                f"{ratio:.3g} | {fmt_time(cpu)} | {cpu_ratio:.3g} | {'—' if bad is None else bad} |"
            )
    scaling = meta.get("scaling", {})
    if scaling:
        lines += [
            "",
            "Threads: `solve_batch` wall times of the whole batch (fastest of "
            f"{meta['config']['batch_repeats']}), one thread and all threads, and the "
            "reference for their ratio: the same batch solved twice at the same time by two "
            "independent one-thread calls (nothing shared, equal work: what two cores give "
            "this work at that moment). all ÷ one = one thread / all threads; ceiling = 2 × "
            "one thread / two at once, the most all ÷ one can be on this machine.",
            "",
            "| case | one thread | all threads | two at once | all ÷ one | ceiling |",
            "|---|---|---|---|---|---|",
        ]
        lines += [
            f"| {label} | {fmt_time(w['one_s'])} | {fmt_time(w['all_s'])} | "
            f"{fmt_time(w['pair_s'])} | {w['one_s'] / w['all_s']:.2f} | "
            f"{2 * w['one_s'] / w['pair_s']:.2f} |"
            for label, w in scaling.items()
        ]
    mem = meta.get("memory")
    if mem:
        lines += [
            "",
            f"Memory ({mem['case']}, {mem['solves']} solves in batches of {mem['batch']}, all "
            f"threads, {mem['wall_s']:.1f} s): VmRSS {mem['rss_before_mib']:.1f} MiB before, "
            f"{mem['rss_after_warmup_mib']:.1f} MiB after the first batch, "
            f"{mem['rss_end_mib']:.1f} MiB at the end (max {mem['rss_max_mib']:.1f} MiB).",
        ]
    lines += ["", "Methods: " + "; ".join(f"`{k}` = {v}" for k, v in METHODS.items()) + "."]
    for note in meta.get("notes", []):
        lines.append(f"- {note}")
    return "\n".join(lines) + "\n"


def plot(results: dict[str, dict[str, dict[str, Any]]], path: Path) -> None:
    """Write success rate against median time per problem (log x), a marker per method/case."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    colours = {
        "pg_loop": "C0",
        "pg_loop_same": "C5",
        "pg_batch1": "C2",
        "pg_batchN": "C1",
        "scipy": "C3",
        "drake": "C4",
        "scipy_fit": "C6",
        "drake_fit": "C7",
    }
    markers = {
        "dlr2": "o",
        "allegro": "s",
        "leap": "^",
        "ability": "D",
        "shadow": "v",
        "barrett": "P",
    }
    fig, ax = plt.subplots(figsize=(11, 5.5))
    for label, per in results.items():
        hand, grasp, nf = label.split("/")
        for m, s in per.items():
            if not np.isfinite(s["median_s"]):
                continue
            filled = grasp == "pinch"
            ax.scatter(
                s["median_s"],
                100 * s["success"],
                marker=markers.get(hand, "x"),
                s=40 if nf == "2f" else 90,
                facecolors=colours[m] if filled else "none",
                edgecolors=colours[m],
                linewidths=1.4,
                alpha=0.85,
            )
    ax.set_xscale("log")
    ax.set_xlabel("median wall time per problem [s] (log scale)")
    ax.set_ylabel("verified success rate [%]")
    ax.set_title("Grasp solvers on the same reachable problems (common verifier)")
    ax.grid(True, which="both", alpha=0.3)
    lo = min(100 * s["success"] for per in results.values() for s in per.values())
    ax.set_ylim(max(0.0, lo - 5.0), 101.5)
    short = {
        "pg_loop": "pinchgrasp solve loop, 1 thr",
        "pg_loop_same": "pinchgrasp loop, peers' problems",
        "pg_batch1": "pinchgrasp batch, 1 thr",
        "pg_batchN": "pinchgrasp batch, all thr",
        "scipy": "SciPy paper (LM, FD)",
        "drake": "Drake IK (SNOPT)",
        "scipy_fit": "SciPy, points-only first start",
        "drake_fit": "Drake, points-only first start",
    }
    present = [m for m in colours if any(m in per for per in results.values())]
    h1 = [Line2D([], [], color=colours[m], marker="o", ls="", label=short[m]) for m in present]
    h2 = [
        Line2D([], [], color="k", marker=mk, ls="", mfc="none", label=h)
        for h, mk in markers.items()
    ]
    h3 = [
        Line2D([], [], color="k", marker="o", ls="", label="filled: pinch"),
        Line2D([], [], color="k", marker="o", ls="", mfc="none", label="hollow: precision"),
        Line2D([], [], color="k", marker="o", ls="", ms=5, label="small: 2 fingers"),
        Line2D([], [], color="k", marker="o", ls="", ms=9, label="large: 4 fingers"),
    ]
    kw: dict[str, Any] = {"fontsize": 8, "title_fontsize": 8}
    fig.subplots_adjust(left=0.07, right=0.72, bottom=0.1, top=0.93)
    fig.legend(handles=h1, loc="upper left", bbox_to_anchor=(0.735, 0.93), title="method", **kw)
    fig.legend(handles=h2 + h3, loc="lower left", bbox_to_anchor=(0.735, 0.1), title="case", **kw)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; see ``--help``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small sizes (< ~3 min on 2 cores)")
    ap.add_argument(
        "--fair", action="store_true", help="the fair peer run: equal budgets, every hand"
    )
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "out")
    ap.add_argument("--no-scipy", action="store_true", help="skip the SciPy version")
    ap.add_argument("--no-drake", action="store_true", help="skip Drake")
    ap.add_argument("--hands", nargs="+", help="subset of dlr2 allegro leap ability shadow barrett")
    ap.add_argument(
        "--replot", action="store_true", help="only redraw the PNG from <out>/results.json"
    )
    args = ap.parse_args(argv)
    if args.replot:
        data = json.loads((args.out / "results.json").read_text())
        plot(data["results"], args.out / "success_vs_time.png")
        return 0
    cfg = FAIR if args.fair else QUICK if args.quick else FULL
    if args.hands:
        cfg.hands = tuple(args.hands)
    args.out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    hands = common.load_hands(cfg.hands)
    cases = common.make_cases(cfg.hands, cfg.counts)
    use_drake = drake_ik.HAVE_DRAKE and not args.no_drake
    notes = [
        f"pinchgrasp: {cfg.n_pg} problems per case; SciPy: the first {cfg.n_scipy} of them "
        f"(1 start + up to {cfg.scipy_restarts} restarts); Drake: the first {cfg.n_drake} "
        f"(1 start + up to {cfg.drake_restarts} restarts).",
        "SciPy and Drake restart only while the common verifier rejects their answer "
        "(the verifier is their stopping test); pinchgrasp uses its own default options.",
    ]
    if not use_drake:
        notes.append(
            "Drake skipped: "
            + (drake_ik.DRAKE_IMPORT_ERROR if not drake_ik.HAVE_DRAKE else "--no-drake")
        )
    raw: dict[str, Any] = {}
    # Per case: the fastest one-thread, all-threads and two-at-once batch walls (s).
    scaling: dict[str, dict[str, float]] = {}
    results: dict[str, dict[str, dict[str, Any]]] = {}
    for case in cases:
        hc = hands[case.hand]
        problems = common.make_problems(hc, case, cfg.n_pg)
        recs: dict[str, Record] = {}
        recs["pg_loop"], sols = run_pg_loop(hc, problems)
        batches, pair = time_batches(hc, problems, cfg.batch_repeats)
        scaling[case.label] = {
            "one_s": batches["pg_batch1"][1],
            "all_s": batches["pg_batchN"][1],
            "pair_s": pair,
        }
        for method, (res, wall) in batches.items():
            recs[method] = batch_record(hc, problems, res, wall)
        res1 = batches["pg_batch1"][0]
        mismatch = sum(
            bool(s.feasible) != bool(f) or not np.allclose(s.wrist, w, atol=1e-12)
            for s, f, w in zip(sols, res1.feasible, res1.wrists)
        )
        if mismatch:
            notes.append(
                f"{case.label}: solve() loop and solve_batch differ on {mismatch} problems"
            )
        # pinchgrasp on exactly the peers' problems, for medians over the same problems.
        n_same = max(cfg.n_drake if use_drake else 0, 0 if args.no_scipy else cfg.n_scipy)
        if n_same:
            recs["pg_loop_same"] = subset(recs["pg_loop"], n_same, wall_per_problem=True)
        # The fair run starts the peers where pinchgrasp starts, and shows the
        # points-only fit beside; the other runs keep the points-only fit.
        first = "pinchgrasp" if args.fair else "fit"
        if not args.no_scipy and cfg.n_scipy:
            sp = problems[: cfg.n_scipy]
            recs["scipy"] = run_peer(scipy_paper, hc, sp, cfg.scipy_restarts, first)
            if args.fair:
                recs["scipy_fit"] = run_peer(scipy_paper, hc, sp, cfg.scipy_restarts)
        if use_drake and cfg.n_drake:
            dp = problems[: cfg.n_drake]
            try:
                recs["drake"] = run_peer(drake_ik, hc, dp, cfg.drake_restarts, first)
                if args.fair:
                    recs["drake_fit"] = run_peer(drake_ik, hc, dp, cfg.drake_restarts)
            except RuntimeError as exc:  # parser rejected the URDF: skip this hand for Drake
                notes.append(f"Drake skipped for {case.label}: {exc}")
        results[case.label] = {m: r.summary() for m, r in recs.items()}
        raw[case.label] = {
            m: {"summary": r.summary(), "times_s": r.times, "ok": r.ok, "failures": r.failures}
            for m, r in recs.items()
        }
        line = ", ".join(
            f"{m} {100 * s['success']:.0f}% {fmt_time(s['median_s'])}"
            for m, s in results[case.label].items()
        )
        print(f"[{time.perf_counter() - t_start:6.1f} s] {case.label}: {line}", flush=True)
        for m, r in recs.items():
            for f in r.failures:
                if f.startswith("FEASIBLE BUT REJECTED"):
                    notes.append(f"{case.label} {m}: {f}")
    mem_case = common.make_cases(cfg.hands[:1], (2,), ("pinch",))[0]
    memory = (
        memory_run(hands[mem_case.hand], mem_case, cfg.mem_total, cfg.mem_batch)
        if cfg.mem_total
        else None
    )
    meta = {
        "mode": "fair" if args.fair else "quick" if args.quick else "full",
        "machine": (
            f"{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}"
        ),
        "pinchgrasp": pg.__version__,
        "drake": _drake_version() if use_drake else "not used",
        "memory": memory,
        "scaling": scaling,
        "notes": notes,
        "config": cfg.__dict__,
        "total_wall_s": time.perf_counter() - t_start,
    }
    md = markdown(results, meta)
    (args.out / "results.md").write_text(md)
    (args.out / "results.json").write_text(
        json.dumps({"meta": meta, "results": results, "raw": raw}, indent=1)
    )
    plot(results, args.out / "success_vs_time.png")
    print(md)
    print(f"wrote {args.out}/results.md, results.json, success_vs_time.png "
          f"({meta['total_wall_s']:.0f} s)")  # fmt: skip
    return 0


def _drake_version() -> str:
    try:
        from importlib.metadata import version

        return version("drake")
    except Exception:  # noqa: BLE001 - only for the report
        return "unknown"


if __name__ == "__main__":
    raise SystemExit(main())
