"""Collision-aware solving, pinchgrasp against Drake, on the same contact sets of YCB scans.

Drake's peer: ``InverseKinematics`` with the contact constraints of :mod:`drake_ik` plus
``AddMinimumDistanceLowerBoundConstraint`` (signed distance at least ``-TOLERANCE`` between
every pair of collision geometries Drake does not filter) on a plant that holds the hand's
URDF collision geometry (the DLR Hand II: boxes, cylinders, spheres) and the object as
convex pieces (CoACD's decomposition of the scan, as Drake's proximity engine needs
convex shapes). Each finger's distal link is filtered against the object: its contact is
intended (pinchgrasp excludes only a 15 mm region around the contact: Drake's filter is the
more lenient). The hand's links are filtered against each other: the URDF's joint spheres
overlap the boxes of non-adjacent links at every configuration, and pinchgrasp's own rule
for that differs; so Drake solves and judges hand against object only. pinchgrasp solves
each set twice: on Drake's problem (``DRAKES_PROBLEM``: no self collision, the fingertip
bodies free against the object), which is the comparison, and on its own defaults (links
kept apart, fingertips checked beyond 15 mm of the contacts: a harder problem), reported
beside. Drake restarts (seeded random joints) until an answer passes the pieces judge or
the budget is spent; pinchgrasp restarts within its solve until its own check passes one;
the budget is the same for both.

Two judges, for both methods alike, both independent of pinchgrasp's collision code; each
also requires the contact model of ``common.verify``:

* the pieces judge: Drake's own signed distances on the same plant (collision free when no
  unfiltered pair is deeper than ``TOLERANCE``). It judges against the very pieces Drake
  optimises against, which bulge out of the scan by up to a few millimetres and fill its
  concavities: an answer free against the true mesh can be judged colliding here;
* the scan judge: the true scan, by trimesh's signed distance of samples on the hand's
  collision shapes placed by the independent forward kinematics (``tests/recheck.py``), the
  same links left out as in Drake's filter (the fingertip bodies of the contact fingers).
  The object is the scan, so this is the judge of the collision-free share; neither method
  optimises against its geometry code.

pinchgrasp's own verdict is reported beside.

Timing, single thread for both: pinchgrasp's ``solve`` per set (avoidance on), the sets
solved back to back and judged afterwards (a judge's mesh queries between two sub-millisecond
solves leave the next one's caches cold); Drake's solves per set (its program is built
before, untimed, as in ``drake_ik.solve_problems``; its stopping rule judges between its
restarts, untimed; the cold caches that leaves cost a fraction of a millisecond, against
its tens of milliseconds per solve).
Neither includes the judge; the plant and the decomposition are built once per object,
untimed, and pinchgrasp's per-mesh distance structures by one untimed solve.

Run: ``python benchmarks/drake_collision.py [--objects 026_sponge ...] [--sets N]
[--restarts K] [--out FILE]`` (the defaults: the five scans and 24 sets of
``benchmarks/out/drake_collision.md``).
"""

from __future__ import annotations

import argparse
import hashlib
import statistics
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from common import REPO, HandCase, Problem, load_hands, shared_dir, verify
from drake_ik import DrakeSolver, start_dofs
from numpy.typing import NDArray

import pinchgrasp as pg
from pinchgrasp.planning._mesh import triangles
from pinchgrasp.planning.pipeline import PIPELINE_RESTARTS, pipeline_options, sample_candidates

from recheck import TOLERANCE, contact_bodies, deepest

Array = NDArray[np.float64]

#: Drake's distance constraint looks this far beyond the bound (m).
INFLUENCE = 0.01

#: Where the convex decompositions are kept between runs.
CACHE = Path(tempfile.gettempdir()) / "pinchgrasp-coacd"


def convex_pieces(mesh: pg.Mesh) -> list[Path]:
    """Return OBJ files of the mesh's convex pieces (CoACD), cached by the mesh's bytes."""
    import coacd

    key = hashlib.sha256(mesh.vertices.tobytes() + mesh.faces.tobytes()).hexdigest()[:16]
    folder = CACHE / key
    if not folder.is_dir():
        parts = coacd.run_coacd(
            coacd.Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces)), threshold=0.05
        )
        tmp = folder.with_suffix(".tmp")
        tmp.mkdir(parents=True, exist_ok=True)
        for i, (v, f) in enumerate(parts):
            lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in v]
            lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in f]
            (tmp / f"piece_{i:03d}.obj").write_text("\n".join(lines) + "\n")
        tmp.rename(folder)
    return sorted(folder.glob("piece_*.obj"))


def collision_urdf(urdf: Path, out_dir: Path) -> Path:
    """Write a copy of ``urdf`` with its collision geometry only (no visuals or inertias)."""
    tree = ET.parse(urdf)
    for link in tree.getroot().iter("link"):
        for tag in ("visual", "inertial"):
            for el in link.findall(tag):
                link.remove(el)
    for joint in tree.getroot().iter("joint"):
        for el in joint.findall("dynamics"):
            joint.remove(el)
    out = out_dir / urdf.name
    tree.write(out)
    return out


class DrakeCollisionSolver(DrakeSolver):
    """:class:`drake_ik.DrakeSolver` on a plant with collision geometry and the object.

    Parameters
    ----------
    hc : HandCase
        The hand (its URDF with primitive collision shapes).
    fingers : list of str
        Finger of each contact.
    grasp : str
        ``"pinch"`` or ``"precision"``.
    pieces : list of pathlib.Path
        The object's convex pieces (OBJ), in the world frame.
    """

    def __init__(self, hc: HandCase, fingers: list[str], grasp: str, pieces: list[Path]) -> None:
        from pydrake.geometry import CollisionFilterDeclaration, Convex, GeometrySet
        from pydrake.math import RigidTransform
        from pydrake.multibody.parsing import Parser
        from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, CoulombFriction
        from pydrake.systems.framework import DiagramBuilder
        from scipy_paper import PaperSolver

        self.hc, self.fingers, self.grasp = hc, list(fingers), grasp
        self.paper = PaperSolver(hc, fingers, grasp)
        builder = DiagramBuilder()
        self.plant, self.scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
        with tempfile.TemporaryDirectory() as tmp:
            self.model = Parser(self.plant).AddModels(str(collision_urdf(hc.urdf, Path(tmp))))[0]
        world = self.plant.world_body()
        friction = CoulombFriction(0.5, 0.5)
        for i, piece in enumerate(pieces):
            self.plant.RegisterCollisionGeometry(
                world, RigidTransform(), Convex(str(piece)), f"object_{i}", friction
            )
        self.plant.Finalize()
        self.diagram = builder.Build()
        self.diagram_context = self.diagram.CreateDefaultContext()
        self.context = self.plant.GetMyMutableContextFromRoot(self.diagram_context)
        inspector = self.scene_graph.model_inspector()
        object_ids = [
            g for g in inspector.GetAllGeometryIds() if inspector.GetName(g).startswith("object_")
        ]
        distal = []
        for finger in fingers:
            body = self.plant.GetBodyByName(hc.specs[finger].link, self.model)
            distal += self.plant.GetCollisionGeometriesForBody(body)
        hand_ids = [g for g in inspector.GetAllGeometryIds() if g not in set(object_ids)]
        self.scene_graph.collision_filter_manager(
            self.scene_graph.GetMyMutableContextFromRoot(self.diagram_context)
        ).Apply(
            CollisionFilterDeclaration()
            .ExcludeBetween(GeometrySet(distal), GeometrySet(object_ids))
            .ExcludeWithin(GeometrySet(hand_ids))
        )
        kin = self.paper.kin
        self.root = self.plant.GetBodyByName(kin.root, self.model)
        self.q_start = self.root.floating_positions_start()
        self.movable = kin.movable
        self.index = {
            n: self.plant.GetJointByName(n, self.model).position_start() for n in self.movable
        }

    def _new_ik(self) -> Any:
        """Return an empty program on this plant's context, which sees the scene graph."""
        from pydrake.multibody.inverse_kinematics import InverseKinematics

        return InverseKinematics(self.plant, self.context, with_joint_limits=True)

    def deepest(self, wrist: Array, joints: dict[str, float]) -> float:
        """Return the deepest penetration (m, >= 0) of an unfiltered pair at a configuration."""
        from pydrake.math import RotationMatrix

        q = np.zeros(self.plant.num_positions())
        for n, v in joints.items():
            if n in self.index:
                q[self.index[n]] = v
        s = self.q_start
        q[s : s + 4] = RotationMatrix(wrist[:3, :3]).ToQuaternion().wxyz()
        q[s + 4 : s + 7] = wrist[:3, 3]
        self.plant.SetPositions(self.context, q)
        query = self.scene_graph.get_query_output_port().Eval(
            self.scene_graph.GetMyContextFromRoot(self.diagram_context)
        )
        pairs = query.ComputeSignedDistancePairwiseClosestPoints(0.0)
        return max([0.0, *(-p.distance for p in pairs)])

    def judge(self, problem: Problem, wrist: Array | None, joints: dict[str, float] | None) -> bool:
        """Return whether the contacts verify and no unfiltered pair is deeper than allowed."""
        if wrist is None or joints is None or not verify(self.hc, problem, wrist, joints).ok:
            return False
        return self.deepest(wrist, joints) <= TOLERANCE

    def solve_avoiding(
        self, problem: Problem, restarts: int, seed: int
    ) -> tuple[bool, float, tuple[Array | None, dict[str, float] | None]]:
        """Restart until the pieces judge passes an answer.

        Returns (success, seconds without the judge, the last answer's wrist and joints).
        """
        from pydrake.solvers import Solve

        kin = self.paper.kin
        rng = np.random.default_rng(seed)
        ik, c = self._program(problem)  # untimed, as in drake_ik.solve_problems
        ik.AddMinimumDistanceLowerBoundConstraint(-TOLERANCE, INFLUENCE)
        prog = ik.get_mutable_prog()
        seconds = 0.0
        for k in range(restarts + 1):
            t0 = time.perf_counter()
            result = Solve(prog, self._initial(c, start_dofs(kin, k, rng)))
            wrist, joints = self.answer(result.GetSolution(ik.q()))
            seconds += time.perf_counter() - t0
            if self.judge(problem, wrist, joints):
                return True, seconds, (wrist, joints)
        return False, seconds, (wrist, joints)


class ScanJudge:
    """The scan judge of one object (trimesh, the independent kinematics).

    An answer passes when its contacts verify and no link but the contact fingers'
    fingertip bodies is deeper than ``TOLERANCE`` in the true scan.
    """

    def __init__(self, hc: HandCase, fingers: list[str], mesh: pg.Mesh) -> None:
        self.hc = hc
        self.scan = trimesh.Trimesh(np.asarray(mesh.vertices), np.asarray(mesh.faces))
        self.skip = contact_bodies(hc.hand, fingers)

    def __call__(
        self, problem: Problem, wrist: Array | None, joints: dict[str, float] | None
    ) -> bool:
        """Return whether the answer is collision free against the scan."""
        if wrist is None or joints is None or not verify(self.hc, problem, wrist, joints).ok:
            return False
        depth, _ = deepest(self.scan, np.eye(4), self.hc.hand, wrist, joints, skip=self.skip)
        return depth <= TOLERANCE


@dataclass(frozen=True)
class Outcome:
    """One method on one object: answers judged collision free, and seconds per set."""

    free: int
    sets: int
    seconds: list[float]
    scan_free: int
    own_verdict_free: int = 0

    @property
    def median_ms(self) -> float:
        """Median seconds per set, in ms."""
        return 1e3 * statistics.median(self.seconds)

    @property
    def per_free_ms(self) -> float:
        """Total seconds per answer the scan judge finds collision free, in ms."""
        return 1e3 * sum(self.seconds) / max(self.scan_free, 1)


#: pinchgrasp's collision settings for Drake's problem: the hand against the object only (no
#: self collision), and the contact fingers' fingertip bodies never against the object (a
#: contact region larger than the hand), as Drake's filter has it.
DRAKES_PROBLEM: dict[str, Any] = {"self_collision": False, "contact_region": 1.0}

#: pinchgrasp's own problem, its defaults: the links kept apart too, and the fingertips
#: checked against the object beyond 15 mm of their contacts.
OWN_PROBLEM: dict[str, Any] = {}


@dataclass(frozen=True)
class Comparison:
    """One object: pinchgrasp on Drake's problem and on its own, and Drake."""

    same: Outcome
    own: Outcome
    drake: Outcome


def compare(obj: str, sets_count: int, restarts: int, seed: int) -> Comparison:
    """Solve the same sets of one YCB object with both methods."""
    hc = load_hands(["dlr2"])["dlr2"]
    fingers = ["thumb", "index"]
    mesh = pg.Mesh.load(shared_dir() / "assets/objects/ycb" / obj / "textured.obj", name=obj)
    sets = sample_candidates(
        triangles(mesh), hc.hand, fingers, sets_count, seed=seed, friction=0.5, samples=2000
    )
    drake = DrakeCollisionSolver(hc, fingers, "pinch", convex_pieces(mesh))
    pg.solve(  # untimed: builds the mesh's distance structures once, as the plant is built once
        hc.hand, sets.points[0], sets.normals[0], fingers=fingers, obstacles=[mesh],
        avoid_collisions=True,
    )  # fmt: skip
    options = pipeline_options(pg.SolveOptions(max_restarts=restarts))
    scan_judge = ScanJudge(hc, fingers, mesh)
    problems = [
        Problem(sets.points[i], sets.normals[i], fingers, "pinch", seed + i)
        for i in range(len(sets))
    ]

    def ours(settings: dict[str, Any]) -> Outcome:
        seconds, solutions = [], []
        for problem in problems:
            t0 = time.perf_counter()
            sol = pg.solve(
                hc.hand, problem.points, problem.normals, fingers=fingers, grasp="pinch",
                seed=problem.seed, options=options, obstacles=[mesh], avoid_collisions=True,
                **settings,
            )  # fmt: skip
            seconds.append(time.perf_counter() - t0)
            solutions.append(sol)
        # Judged once every solve is timed: the judges' mesh queries between two solves
        # would leave the next one's caches cold.
        free, scan_free, own_free = 0, 0, 0
        for problem, sol in zip(problems, solutions):
            own_free += bool(sol.feasible and sol.collision_free)
            free += drake.judge(problem, sol.wrist, sol.joints) if sol.feasible else 0
            scan_free += scan_judge(problem, sol.wrist, sol.joints) if sol.feasible else 0
        return Outcome(free, len(problems), seconds, scan_free, own_free)

    same, own = ours(DRAKES_PROBLEM), ours(OWN_PROBLEM)
    drake_s, drake_free, drake_mesh = [], 0, 0
    for problem in problems:
        ok, seconds, answer = drake.solve_avoiding(problem, restarts, problem.seed)
        drake_s.append(seconds)
        drake_free += ok
        drake_mesh += scan_judge(problem, *answer)
    return Comparison(same, own, Outcome(drake_free, len(problems), drake_s, drake_mesh))


def main() -> None:
    """Run the comparison and write the report."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    # The mug is left out by default: CoACD takes over 10 minutes on it (65 pieces).
    parser.add_argument(
        "--objects",
        nargs="+",
        default=[
            "026_sponge", "040_large_marker", "011_banana", "005_tomato_soup_can",
            "009_gelatin_box",
        ],
    )  # fmt: skip
    parser.add_argument("--sets", type=int, default=24, help="contact sets per object")
    parser.add_argument("--restarts", type=int, default=PIPELINE_RESTARTS)
    parser.add_argument("--seed", type=int, default=5)
    parser.add_argument("--out", type=Path, default=REPO / "benchmarks/out/drake_collision.md")
    args = parser.parse_args()
    lines = [
        "# Collision-aware solving: pinchgrasp against Drake IK with a minimum-distance constraint",
        "",
        f"`python benchmarks/drake_collision.py --objects {' '.join(args.objects)} "
        f"--sets {args.sets} --restarts {args.restarts} --seed {args.seed}`; DLR Hand II, "
        "thumb-index pinch, the same contact sets, one thread each, the same restart budget "
        "and the same two judges (common.verify, and no link but the contact fingertips deeper "
        f"than {TOLERANCE * 1e3:.0f} mm: in the CoACD pieces by Drake's signed distances, in "
        "the true scan by trimesh). pinchgrasp's solves are timed back to back and judged "
        "afterwards. The share is the scan judge's; the ratio per free answer counts its "
        "answers.",
        "",
    ]
    head = (
        "| object | sets | pinchgrasp free: scan judge | pieces judge | own check "
        "| Drake free: scan judge | pieces judge | pinchgrasp median ms | Drake median ms "
        "| ratio of medians | ratio per free answer |\n"
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    )
    same_rows, own_rows = [], []
    for obj in args.objects:
        c = compare(obj, args.sets, args.restarts, args.seed)
        for ours, rows in ((c.same, same_rows), (c.own, own_rows)):
            rows.append(
                f"| {obj} | {ours.sets} | {ours.scan_free} | {ours.free} "
                f"| {ours.own_verdict_free} | {c.drake.scan_free} | {c.drake.free} "
                f"| {ours.median_ms:.2f} | {c.drake.median_ms:.0f} "
                f"| {c.drake.median_ms / ours.median_ms:.0f}x "
                f"| {c.drake.per_free_ms / ours.per_free_ms:.0f}x |"
            )
        print(same_rows[-1], own_rows[-1], sep="\n", flush=True)
    lines += [
        "## Drake's problem: the hand against the object only, the contact fingertips free",
        "",
        f"pinchgrasp with `{DRAKES_PROBLEM}`.",
        "",
        head,
        *same_rows,
        "",
        "## pinchgrasp's own problem, its defaults (links kept apart, fingertips checked beyond "
        "15 mm of the contacts), against the same Drake runs",
        "",
        head,
        *own_rows,
    ]
    args.out.write_text("\n".join([*lines, ""]))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
