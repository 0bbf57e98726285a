"""Hostile sizes fail fast or run within time and memory bounds.

Timings and RSS figures are printed (run with ``-s`` to see them); the bounds asserted are
generous, several times what was measured, so that a loaded CI machine still passes.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import gc
import time
from collections.abc import Callable
from typing import TypeVar

import numpy as np
import pytest

import pinchgrasp as pg

T = TypeVar("T")

#: The core's limit on links and joints (grasp_core::MAX_LINKS).
MAX_LINKS = 100_000


def rss_mb() -> float:
    """Resident set size of this process (VmRSS), MiB."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS in /proc/self/status")


def trimmed_rss_mb() -> float:
    """VmRSS after a full collection and glibc's malloc_trim (freed memory kept by the
    allocator is otherwise still resident, which is not a leak)."""
    gc.collect()
    name = ctypes.util.find_library("c")
    if name:
        libc = ctypes.CDLL(name)
        if hasattr(libc, "malloc_trim"):
            libc.malloc_trim(0)
    return rss_mb()


def chain_urdf(n_joints: int, *, step: float = 1e-3) -> str:
    """A serial chain of `n_joints` revolute joints (n_joints + 1 links), tip link l{n}."""
    links = "".join(f'<link name="l{i}"/>' for i in range(n_joints + 1))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        f'<origin xyz="0 0 {step}"/><axis xyz="0 1 0"/>'
        '<limit lower="-0.1" upper="0.1" effort="1" velocity="1"/></joint>'
        for i in range(n_joints)
    )
    return f'<robot name="chain">{links}{joints}</robot>'


def tip_spec(n_joints: int) -> pg.FingerSpec:
    return pg.FingerSpec("f", f"l{n_joints}", ((0, 0, 0), (0, 0, 0.01)), (1, 0, 0), 0.002)


def timed(label: str, call: Callable[[], T]) -> tuple[T, float]:
    """`call()` and its wall time; prints both with the RSS before and after (also on error)."""
    before = rss_mb()
    start = time.perf_counter()
    try:
        return call(), time.perf_counter() - start
    finally:
        elapsed = time.perf_counter() - start
        print(f"\n{label}: {elapsed:.3f} s, RSS {before:.0f} -> {rss_mb():.0f} MiB")


def test_too_many_links_fails_fast() -> None:
    text = chain_urdf(MAX_LINKS)  # MAX_LINKS + 1 links
    assert text.count("<link ") == MAX_LINKS + 1
    start = time.perf_counter()
    with pytest.raises(pg.HandTreeError, match="exceed the limit of 100000"):
        timed(f"{MAX_LINKS + 1} links ({len(text) / 1e6:.1f} MB of URDF)", lambda: _build(text))
    elapsed = time.perf_counter() - start
    # Measured ~0.2 s: the whole document is parsed before the count is checked.
    assert elapsed < 5.0, elapsed


def _build(text: str, fingers: list[pg.FingerSpec] | None = None) -> pg.Hand:
    return pg.Hand.from_urdf_string(text, fingers or [])


def test_too_many_joints_fails_fast() -> None:
    # One link, MAX_LINKS + 1 joints all naming it: refused by the count, not by the tree check.
    joint = '<joint name="j{i}" type="fixed"><parent link="a"/><child link="a"/></joint>'
    text = (
        '<robot name="r"><link name="a"/>'
        + "".join(joint.format(i=i) for i in range(MAX_LINKS + 1))
        + "</robot>"
    )
    start = time.perf_counter()
    with pytest.raises(pg.HandTreeError, match="exceed"):
        _build(text)
    assert time.perf_counter() - start < 5.0


def test_long_chain_loads_quickly() -> None:
    n = 20_000
    text = chain_urdf(n)
    hand, elapsed = timed(f"{n}-joint chain load", lambda: _build(text, [tip_spec(n)]))
    assert elapsed < 3.0, elapsed  # measured ~0.05 s
    assert hand.n_dofs == n and len(hand.joint_names) == n
    poses, fk = timed(f"{n}-joint chain link_poses", hand.link_poses)
    assert len(poses) == n + 1
    np.testing.assert_allclose(poses[f"l{n}"][:3, 3], [0.0, 0.0, n * 1e-3], atol=1e-9)
    assert fk < 5.0, fk


@pytest.mark.slow
def test_chain_at_the_link_limit_loads() -> None:
    n = MAX_LINKS - 1  # MAX_LINKS links exactly
    text = chain_urdf(n)
    hand, elapsed = timed(f"{n}-joint chain load", lambda: _build(text, [tip_spec(n)]))
    assert hand.n_dofs == n
    assert elapsed < 10.0, elapsed


def test_solve_on_a_long_chain_is_bounded() -> None:
    """One LM iteration on a 1000-DOF finger: dense (n x n) normal equations, O(n^3) per step.

    Measured ~0.3 s and ~25 MiB here; 2000 DOF took ~3 s. Larger hands are refused by the
    solver's cap on unknowns (see the next test).
    """
    n = 1000
    hand = _build(chain_urdf(n), [tip_spec(n)])
    options = pg.SolveOptions(max_restarts=0, max_iterations=1, stage_iterations=1, max_stages=1)
    sol, elapsed = timed(
        f"{n}-DOF solve, 1 iteration",
        lambda: pg.solve(
            hand,
            [[0.3 * n * 1e-3, 0.0, 0.9 * n * 1e-3]],
            [[0.0, 0.0, 1.0]],
            fingers=["f"],
            grasp="precision",
            fixed_wrist=np.eye(4),
            options=options,
        ),
    )
    assert sol.iterations <= 1
    assert elapsed < 15.0, elapsed


def test_solve_refuses_more_unknowns_than_its_cap() -> None:
    """A 3000-DOF finger loads, but a solve would need ~200 MB and minutes per iteration."""
    n = 3000
    hand = _build(chain_urdf(n), [tip_spec(n)])
    with pytest.raises(pg.OptionError, match="unknowns exceed"):
        pg.solve(
            hand,
            [[0.3 * n * 1e-3, 0.0, 0.9 * n * 1e-3]],
            [[0.0, 0.0, 1.0]],
            fingers=["f"],
            grasp="precision",
        )


def tiny_batch(hand: pg.Hand, n: int) -> tuple[np.ndarray, np.ndarray]:
    p = pg.generate_problem(hand, ["index"], "precision", seed=0)
    points = np.broadcast_to(p["points"], (n, 1, 3)).copy()
    normals = np.broadcast_to(p["normals"], (n, 1, 3)).copy()
    return points, normals


TINY = pg.SolveOptions(max_restarts=0, max_iterations=2, stage_iterations=2, max_stages=1)


def run_tiny_batch(hand: pg.Hand, points: np.ndarray, normals: np.ndarray) -> int:
    result = pg.solve_batch(
        hand, points, normals, fingers=["index"], grasp="precision", options=TINY, threads=2
    )
    feasible = int(result.feasible.sum())
    assert len(result) == len(points)
    del result
    gc.collect()
    return feasible


def test_batch_of_20000_tiny_problems_keeps_rss_bounded(dlr: pg.Hand) -> None:
    n = 20_000
    points, normals = tiny_batch(dlr, n)
    gc.collect()
    before = rss_mb()
    start = time.perf_counter()
    feasible = run_tiny_batch(dlr, points, normals)
    elapsed = time.perf_counter() - start
    after_first = rss_mb()
    for _ in range(3):
        run_tiny_batch(dlr, points, normals)
    after_more = rss_mb()
    print(
        f"\n{n} tiny problems: {elapsed:.2f} s, {feasible} feasible; RSS {before:.0f} -> "
        f"{after_first:.0f} -> {after_more:.0f} MiB (after 3 more batches)"
    )
    assert feasible == n
    # Measured: +~12 MiB after the first batch (allocator pools), +~1 MiB after three more.
    assert after_first - before < 300, (before, after_first)
    assert after_more - after_first < 50, (after_first, after_more)  # no per-batch leak
    assert elapsed < 10.0, elapsed


@pytest.mark.slow
def test_batch_of_a_million_tiny_problems(dlr: pg.Hand) -> None:
    n = 1_000_000
    points, normals = tiny_batch(dlr, n)
    before = trimmed_rss_mb()
    start = time.perf_counter()
    result = pg.solve_batch(
        dlr, points, normals, fingers=["index"], grasp="precision", options=TINY, threads=2
    )
    elapsed = time.perf_counter() - start
    peak = rss_mb()
    assert len(result) == n
    assert bool(result.feasible.all())
    wrists = result.wrists
    assert wrists.shape == (n, 4, 4)
    del result, wrists
    after = trimmed_rss_mb()
    print(
        f"\n{n} tiny problems: {elapsed:.1f} s; RSS {before:.0f} -> {peak:.0f} (holding the"
        f" result) -> {after:.0f} MiB (dropped, malloc_trim)"
    )
    # Measured (2 cores): 4.5-16 s, peak +0.9 to +2.2 GiB depending on the build (about
    # 1-2.3 KiB per problem held), back to within +100 MiB after the drop and malloc_trim;
    # without the trim glibc keeps most of it resident, which is not a leak: repeated
    # batches do not grow it.
    assert peak - before < 4096, (before, peak)
    assert after - before < 256, (before, after)
