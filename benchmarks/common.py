"""Shared pieces of the benchmark: hands, seeded problems, the one verifier, timing.

Every method in this directory (pinchgrasp, the SciPy transcription of the paper, Drake IK)
solves the same problems from :func:`make_problems` and every answer is judged by the same
function, :func:`verify`, which recomputes the contact conditions from scratch with an
independent forward kinematics (yourdfpy, through ``tests/independent.py``, the same helper the
tests' re-checks use) and the returned wrist pose.

Units: metres and radians. Frames: ``W`` world (the problem's frame), ``H`` hand (the URDF
root link), ``L`` a link. ``X_AB`` is the (4, 4) pose of frame ``B`` in frame ``A``.
"""

from __future__ import annotations

import os
import sys
import threading
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

import pinchgrasp as pg

REPO = Path(__file__).resolve().parent.parent
"""Root of the pinchgrasp repository."""

# The one independent-kinematics helper, shared with the tests' re-checks.
sys.path.insert(0, str(REPO / "tests"))
from independent import IndependentKinematics  # noqa: E402

#: Contact-model tolerances (the same numbers as the task's contact model).
POSITION_TOL = 1e-3  # m
PINCH_AXIS_TOL = 0.02  # |u . n|
PRECISION_AXIS_MAX = 0.0  # u . n <= this
PAD_MAX = 0.0  # pad . n < this
LIMIT_TOL = 1e-9  # rad or m of slack on joint limits (float round-off only)
MIMIC_TOL = 1e-9  # rad or m


def shared_dir() -> Path:
    """Return the shared-assets directory.

    ``$PINCHGRASP_SHARED`` if set, else ``<repo>/../shared``, else ``/work/shared``.
    """
    env = os.environ.get("PINCHGRASP_SHARED")
    if env:
        return Path(env)
    sibling = REPO.parent / "shared"
    return sibling if sibling.is_dir() else Path("/work/shared")


@dataclass(frozen=True)
class Mimic:
    """A URDF ``<mimic>``: ``value = multiplier * value(source) + offset`` (rad or m)."""

    source: str
    multiplier: float
    offset: float


@dataclass
class HandCase:
    """A hand with the URDF file that all methods load.

    Attributes
    ----------
    name : str
        Short name used in the reports (``dlr2``, ``allegro``, ...).
    hand : pinchgrasp.Hand
        The pinchgrasp hand.
    urdf : pathlib.Path
        The URDF read by the SciPy and Drake versions (for the built-in DLR Hand II, the
        copy of the built-in URDF in ``crates/grasp_core/data``).
    specs : dict of str to pinchgrasp.FingerSpec
        Finger name -> spec (segment and pad in the distal-link frame, radius in m).
    mimics : dict of str to Mimic
        Mimic joint name -> coupling, parsed from the URDF.
    """

    name: str
    hand: pg.Hand
    urdf: Path
    specs: dict[str, pg.FingerSpec] = field(default_factory=dict)
    mimics: dict[str, Mimic] = field(default_factory=dict)


def parse_mimics(urdf: Path) -> dict[str, Mimic]:
    """Return the ``<mimic>`` couplings of a URDF file.

    Parameters
    ----------
    urdf : pathlib.Path
        The URDF file.

    Returns
    -------
    dict of str to Mimic
        Mimic joint name -> coupling (multiplier 1, offset 0 when not given).
    """
    out: dict[str, Mimic] = {}
    for joint in ET.parse(urdf).getroot().iter("joint"):
        m = joint.find("mimic")
        if m is not None:
            out[joint.attrib["name"]] = Mimic(
                m.attrib["joint"],
                float(m.attrib.get("multiplier", "1")),
                float(m.attrib.get("offset", "0")),
            )
    return out


def load_hands(names: Sequence[str] | None = None) -> dict[str, HandCase]:
    """Load the benchmark hands.

    Parameters
    ----------
    names : sequence of str, optional
        Subset of ``("dlr2", "allegro", "leap", "ability", "shadow", "barrett")``; if None, the
        four of the peer benchmark (all but the Shadow hand).

    Returns
    -------
    dict of str to HandCase
        In the order of ``names``.
    """
    hands_dir = shared_dir() / "assets" / "hands"
    sidecars = REPO / "tests" / "data" / "hands"
    urdfs = {
        "allegro": hands_dir / "allegro_hand/urdf/allegro_hand_right.urdf",
        "leap": hands_dir / "leap_hand/urdf/leap_hand_right.urdf",
        "ability": hands_dir / "ability_hand/urdf/ability_hand_right_large.urdf",
        "shadow": hands_dir / "shadow_hand/urdf/shadow_hand_right.urdf",
        "barrett": hands_dir / "barrett_hand/urdf/bhand_model.urdf",
    }
    names = list(names) if names is not None else ["dlr2", "allegro", "leap", "ability"]
    out: dict[str, HandCase] = {}
    for name in names:
        if name == "dlr2":
            hand = pg.Hand.dlr_hand2()
            # The built-in hand has no urdf_path; its URDF text is compiled in from this file.
            urdf = REPO / "crates/grasp_core/data/dlr_hand2/dlr_hand2.urdf"
        else:
            urdf = urdfs[name]
            hand = pg.Hand.from_sidecar(sidecars / f"{name}.hand.toml", urdf=urdf)
        specs = {s.name: s for s in hand.finger_specs}
        out[name] = HandCase(name, hand, urdf, specs, parse_mimics(urdf))
    return out


@dataclass(frozen=True)
class Case:
    """One benchmark case: a hand, the fingers in contact and the grasp type."""

    hand: str
    fingers: tuple[str, ...]
    grasp: str  # "pinch" or "precision"

    @property
    def label(self) -> str:
        """Short label, e.g. ``allegro/pinch/2f``."""
        return f"{self.hand}/{self.grasp}/{len(self.fingers)}f"


FINGER_SETS: dict[str, dict[int, tuple[str, ...]]] = {
    "dlr2": {2: ("thumb", "index"), 3: ("thumb", "index", "middle")},
    "allegro": {2: ("thumb", "index"), 3: ("thumb", "index", "middle")},
    "leap": {2: ("thumb", "index"), 3: ("thumb", "index", "middle")},
    "ability": {2: ("thumb", "index"), 3: ("thumb", "index", "middle")},
}
for _name in ("dlr2", "allegro", "leap", "ability"):
    FINGER_SETS[_name][4] = ("thumb", "index", "middle", "ring")
FINGER_SETS["shadow"] = {
    2: ("thumb", "index"),
    3: ("thumb", "index", "middle"),
    4: ("thumb", "index", "middle", "ring"),
}
# Three fingers only: the 4-finger cases use all three (finger_3 opposes the other two).
FINGER_SETS["barrett"] = {
    2: ("finger_3", "finger_1"),
    3: ("finger_3", "finger_1", "finger_2"),
    4: ("finger_3", "finger_1", "finger_2"),
}


def clamped(hc: HandCase, joints: Mapping[str, float]) -> dict[str, float]:
    """Return ``joints`` with every DOF clipped into its limits and mimic joints recomputed.

    pinchgrasp returns its answers clipped so (a last step of its solve); the benchmark
    applies the same step to every peer's answer before judging, so all are judged alike.
    """
    out = {j: float(v) for j, v in joints.items()}
    for j, (lo, hi) in hc.hand.joint_limits.items():
        if j in out and j not in hc.mimics:
            out[j] = float(np.clip(out[j], lo, hi))
    for j, m in hc.mimics.items():
        if m.source in out:
            out[j] = m.multiplier * out[m.source] + m.offset
    return out


def make_cases(
    hands: Sequence[str],
    counts: Sequence[int] = (2, 4),
    grasps: Sequence[str] = ("pinch", "precision"),
) -> list[Case]:
    """Return the cartesian product hands x grasps x finger counts as cases."""
    return [Case(h, FINGER_SETS[h][k], g) for h in hands for g in grasps for k in counts]


@dataclass
class Problem:
    """A seeded, reachable grasp problem.

    Attributes
    ----------
    points, normals : ndarray, shape (n, 3)
        Contact points (m) and outward unit normals, world frame.
    fingers : list of str
        Finger of each contact.
    grasp : str
        ``"pinch"`` or ``"precision"`` (all contacts).
    seed : int
        The ``generate_problem`` seed.
    """

    points: NDArray[np.float64]
    normals: NDArray[np.float64]
    fingers: list[str]
    grasp: str
    seed: int


def case_seed(case: Case) -> int:
    """Return a stable base seed for a case (independent of the case list order)."""
    text = case.label
    return (sum((i + 1) * ord(ch) for i, ch in enumerate(text)) % 997) * 100_000


def make_problems(hc: HandCase, case: Case, count: int) -> list[Problem]:
    """Generate ``count`` reachable problems for a case, seeds ``case_seed(case) + i``.

    Parameters
    ----------
    hc : HandCase
        The hand.
    case : Case
        Fingers and grasp type.
    count : int
        Number of problems.

    Returns
    -------
    list of Problem
        The same list for every method and every run.
    """
    base = case_seed(case)
    out = []
    for i in range(count):
        d = pg.generate_problem(
            hc.hand, list(case.fingers), case.grasp, seed=base + i, reachable=True
        )
        out.append(
            Problem(
                np.asarray(d["points"], dtype=float),
                np.asarray(d["normals"], dtype=float),
                list(d["fingers"]),
                case.grasp,
                base + i,
            )
        )
    return out


@dataclass
class Verdict:
    """The verifier's judgement of one answer.

    Attributes
    ----------
    ok : bool
        Every condition holds.
    reason : str
        ``"ok"`` or the first failures found.
    max_position_error : float
        Largest contact position error, m (inf when no answer).
    """

    ok: bool
    reason: str
    max_position_error: float


def _is_rigid(X: NDArray[np.float64]) -> bool:
    R = X[:3, :3]
    return (
        X.shape == (4, 4)
        and bool(np.all(np.isfinite(X)))
        and np.allclose(X[3], [0.0, 0.0, 0.0, 1.0], atol=1e-12)
        and np.allclose(R.T @ R, np.eye(3), atol=1e-8)
        and float(np.linalg.det(R)) > 0.0
    )


def verify(
    hc: HandCase,
    problem: Problem,
    wrist: NDArray[np.float64] | None,
    joints: Mapping[str, float] | None,
    independent: bool = True,
) -> Verdict:
    """Check an answer against the contact model, the joint limits and the mimic couplings.

    The forward kinematics is yourdfpy's (``tests/independent.py``, not the package's own),
    evaluated at the answer's independent DOF values only (so a mimic joint that disagrees
    with its source is caught by the mimic check, not silently overwritten). The answer must
    give every joint the hand has (``hand.joint_names``), mimic joints included.

    Contact model, with ``c = p + r n`` the offset contact (``r`` the finger radius), ``A``,
    ``B`` the segment start and end in the world (``X_WH @ X_HL``), ``L = |B - A|`` and
    ``u = (B - A) / L``:

    * pinch: ``|A + l* u - c| <= 1 mm`` with ``l* = clip((c - A) . u, 0, L)``,
      ``|u . n| <= 0.02`` and ``pad . n < 0`` (pad rotated to the world, orthogonalised
      against ``u``);
    * precision: ``|B - c| <= 1 mm`` and ``u . n <= 0``.

    Parameters
    ----------
    hc : HandCase
        The hand.
    problem : Problem
        The problem (world-frame points and normals).
    wrist : ndarray, shape (4, 4), or None
        The answer's ``X_WH``; None for no answer.
    joints : mapping of str to float, or None
        Joint name -> value (rad or m) for every movable joint.
    independent : bool
        True (the judge): yourdfpy's forward kinematics. False: the package's own
        ``hand.link_poses``, 100 times cheaper; the peers' stopping tests use it inside their
        timed solves, as a user would use their own library's kinematics there (on every
        hand both agree to 1e-15, ``tests/test_independent_fk.py``).

    Returns
    -------
    Verdict
    """
    if wrist is None or joints is None:
        return Verdict(False, "no answer", float("inf"))
    X_WH = np.asarray(wrist, dtype=float)
    if not _is_rigid(X_WH):
        return Verdict(False, "wrist is not a rigid transform", float("inf"))
    hand = hc.hand
    fails: list[str] = []
    missing = [j for j in hand.joint_names if j not in joints]
    if missing:
        return Verdict(False, f"joints missing: {missing[:3]}", float("inf"))
    values = {j: float(joints[j]) for j in hand.joint_names}
    if not all(np.isfinite(v) for v in values.values()):
        return Verdict(False, "non-finite joint value", float("inf"))
    for j, (lo, hi) in hand.joint_limits.items():
        v = values[j]
        if v < lo - LIMIT_TOL or v > hi + LIMIT_TOL:
            fails.append(f"{j}={v:.6g} outside [{lo:.6g}, {hi:.6g}]")
    for j, m in hc.mimics.items():
        expect = m.multiplier * values[m.source] + m.offset
        if abs(values[j] - expect) > MIMIC_TOL:
            fails.append(f"mimic {j}={values[j]:.6g} != {expect:.6g}")
    poses = (
        IndependentKinematics.of(hand).link_poses(values)
        if independent
        else hand.link_poses({d: values[d] for d in hand.dof_names})
    )
    worst = 0.0
    for k, (p, n, f) in enumerate(zip(problem.points, problem.normals, problem.fingers)):
        spec = hc.specs[f]
        X = X_WH @ poses[spec.link]
        R, t = X[:3, :3], X[:3, 3]
        a = R @ np.asarray(spec.segment[0]) + t
        b = R @ np.asarray(spec.segment[1]) + t
        length = float(np.linalg.norm(b - a))
        u = (b - a) / length
        c = p + spec.radius * n
        axis_dot = float(u @ n)
        if problem.grasp == "pinch":
            s = float(np.clip((c - a) @ u, 0.0, length))
            err = float(np.linalg.norm(a + s * u - c))
            pad = R @ np.asarray(spec.pad, dtype=float)
            pad = pad - (pad @ u) * u
            pad /= np.linalg.norm(pad)
            pad_dot = float(pad @ n)
            if abs(axis_dot) > PINCH_AXIS_TOL:
                fails.append(f"contact {k} ({f}): |u.n|={abs(axis_dot):.4f}")
            if not pad_dot < PAD_MAX:
                fails.append(f"contact {k} ({f}): pad.n={pad_dot:.4f}")
        else:
            err = float(np.linalg.norm(b - c))
            if axis_dot > PRECISION_AXIS_MAX:
                fails.append(f"contact {k} ({f}): u.n={axis_dot:.4f} > 0")
        worst = max(worst, err)
        if err > POSITION_TOL:
            fails.append(f"contact {k} ({f}): position error {err * 1e3:.3f} mm")
    return Verdict(not fails, "ok" if not fails else "; ".join(fails[:4]), worst)


T = TypeVar("T")


def timed(fn: Callable[..., T], *args: Any, **kwargs: Any) -> tuple[T, float]:
    """Call ``fn(*args, **kwargs)`` and return its result and the wall time (s, perf_counter)."""
    t0 = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t0


def batch_runner(
    hc: HandCase, problems: Sequence[Problem]
) -> Callable[[int, int, int | None], Any]:
    """Return ``batch(lo, hi, threads)``: ``pg.solve_batch`` of ``problems[lo:hi]``.

    The problems are stacked once (one case: equal fingers and grasp); problem ``i`` is
    solved with seed ``i``, as ``pg.solve(..., seed=i)`` in a loop would be.
    """
    P = np.stack([p.points for p in problems])
    N = np.stack([p.normals for p in problems])
    fingers, grasp = problems[0].fingers, problems[0].grasp

    def batch(lo: int, hi: int, threads: int | None) -> Any:
        return pg.solve_batch(
            hc.hand, P[lo:hi], N[lo:hi], fingers=fingers, grasp=grasp, seed=lo, threads=threads
        )

    return batch


def pair_wall(batch: Callable[[int, int, int | None], Any], b: int) -> float:
    """Wall time (s) of two ``batch(0, b, 1)`` calls run at once, each on its own thread.

    The two calls share nothing but the machine (``solve_batch`` releases the GIL, and each
    ``threads=1`` call has its own pool) and do the same work, so ``2 * one-thread wall /
    this`` is what two cores give this very work with nothing shared and no imbalance: the
    ceiling of the all-threads ratio on this machine at this moment (on a shared VM it is
    often below 2).
    """
    start = threading.Barrier(3)

    def run() -> None:
        start.wait()
        batch(0, b, 1)

    workers = [threading.Thread(target=run) for _ in range(2)]
    for w in workers:
        w.start()
    start.wait()
    t0 = time.perf_counter()
    for w in workers:
        w.join()
    return time.perf_counter() - t0


def rss_mib() -> float:
    """Return this process's resident set size (VmRSS from /proc/self/status), MiB."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return float(line.split()[1]) / 1024.0
    return float("nan")


#: A solved grasp and its contacts (world points (n, 3) m, outward normals, fingers).
SimGrasp = tuple[pg.Solution, tuple[Any, Any, list[str]]]


def collision_free_answers(batch: Any, sets: Any, fingers: Sequence[str]) -> list[SimGrasp]:
    """Return the verified collision-free answers of `batch` with the contacts of `sets`."""
    return [
        (s, (sets.points[i], sets.normals[i], list(fingers)))
        for i, s in enumerate(batch.solutions)
        if s is not None and s.feasible and s.collision_free
    ]


def simulate_answers(
    hand: pg.Hand, mesh: pg.Mesh, grasps: Sequence[SimGrasp], **kwargs: Any
) -> list[Any]:
    """Return ``pinchgrasp.sim.validate`` of `grasps` (keyword arguments passed on)."""
    from pinchgrasp import sim

    return sim.validate(
        hand, mesh, [s for s, _ in grasps], contacts=[c for _, c in grasps], **kwargs
    )
