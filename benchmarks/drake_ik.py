"""Drake inverse kinematics as a peer: the grasp as a constrained nonlinear program.

The hand URDF (visual and collision elements stripped from a temporary copy, so no meshes or
``package://`` paths are needed) is loaded into a ``MultibodyPlant`` whose root link gets
Drake's default free (quaternion) floating joint: the wrist pose ``X_WH`` is free. Joint limits
come from the URDF through the plant. Per contact, with ``c = p + r n`` the offset contact
(world, m):

* pinch: ``c`` (a point fixed in the world) must lie in a thin box in a frame ``S`` fixed to the
  distal link, origin at the segment start, x along the segment: ``x in [0, L]``,
  ``y, z`` within 0.99 mm / sqrt(2) (the square inside the verifier's 1 mm circle,
  ``AddPositionConstraint``); the angle between the segment axis
  and ``n`` in ``[acos(0.02), acos(-0.02)]`` and between the pad and ``n`` in
  ``[pi/2 + 0.01, pi]`` (``AddAngleBetweenVectorsConstraint``);
* precision: the segment end (tip-sphere centre) within 0.99 mm of ``c``
  (``AddPointToPointDistanceConstraint``) and the angle between the axis and ``n`` in
  ``[pi/2 + 1e-3, pi]``.

Mimic joints are linear equalities on ``q`` (``AddLinearEqualityConstraint``). ``Solve`` picks
the solver (SNOPT in the pip wheel). Starts: mid-range joints with the wrist from the Kabsch fit
(as in the SciPy version), then random joints (seeded), until the common verifier accepts the
answer or the restart budget is spent.

Frames: ``W`` world, ``H`` hand (URDF root link). Units: m, rad.
"""

from __future__ import annotations

import logging
import tempfile
import time
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from common import HandCase, Problem, verify
from numpy.typing import NDArray
from scipy_paper import Answer, PaperSolver

import pinchgrasp as pg

try:  # Drake is an optional extra: the benchmark runs without it.
    from pydrake.math import RigidTransform, RotationMatrix
    from pydrake.multibody.inverse_kinematics import InverseKinematics
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.solvers import Solve

    HAVE_DRAKE = True
    DRAKE_IMPORT_ERROR = ""
except ImportError as exc:  # pragma: no cover - depends on the environment
    HAVE_DRAKE = False
    DRAKE_IMPORT_ERROR = str(exc)

Array = NDArray[np.float64]
logging.getLogger("drake").setLevel(logging.ERROR)

# The verifier accepts a contact within 1 mm (a cylinder about the segment, a ball about the
# tip). The pinch box across the segment is the square inscribed in that circle, the precision
# ball that ball: both shrunk by 1 % because SNOPT lands on its bounds.
PERP_TOL = 0.99e-3 / np.sqrt(2.0)  # m, half-width of the pinch box across the segment
PRECISION_TOL = 0.99e-3  # m, largest distance of the tip-sphere centre from the offset contact
AXIS_COS = 0.019  # pinch: |u . n| <= this (the verifier allows 0.02; SNOPT lands on the bound)
PAD_MARGIN = 0.01  # rad beyond pi/2 for the pad angle
WORLD_RENAMED = "urdf_world"  # the name a URDF root link called "world" gets in the copy


def stripped_urdf(urdf: Path, out_dir: Path) -> Path:
    """Write a copy of ``urdf`` without visual, collision, inertial and dynamics elements.

    IK needs only the kinematics; this avoids mesh look-ups and Drake's warnings about
    joint friction and inertias that fail its physical-validity test (allegro).

    Parameters
    ----------
    urdf : pathlib.Path
        The original URDF.
    out_dir : pathlib.Path
        Directory of the copy.

    Returns
    -------
    pathlib.Path
        The copy (kinematics, limits and mimic tags unchanged).
    """
    tree = ET.parse(urdf)
    root = tree.getroot()
    for link in root.iter("link"):
        for tag in ("visual", "collision", "inertial"):
            for el in link.findall(tag):
                link.remove(el)
    for joint in root.iter("joint"):
        for el in joint.findall("dynamics"):
            joint.remove(el)
    # Drake names its own world body "world": a URDF root link of that name (Shadow) would
    # be welded to it instead of floating, so the copy renames it.
    for el in root.iter():
        if el.tag == "link" and el.get("name") == "world":
            el.set("name", WORLD_RENAMED)
        if el.tag in ("parent", "child") and el.get("link") == "world":
            el.set("link", WORLD_RENAMED)
    out = out_dir / urdf.name
    tree.write(out)
    return out


def start_dofs(kin: Any, k: int, rng: np.random.Generator) -> dict[str, float]:
    """Return the joint values of start `k`: mid range first, then seeded random in the limits.

    Continuous joints (no limits) draw from ``[-pi, pi]``.
    """
    if k == 0:
        return {d: kin.mid(d) for d in kin.dofs}
    dofs = {}
    for d in kin.dofs:
        j = kin.joints[d]
        lo, hi = (j.lower, j.upper) if np.isfinite(j.lower) else (-np.pi, np.pi)
        dofs[d] = float(rng.uniform(lo, hi))
    return dofs


class DrakeSolver:
    """Drake IK for one hand and finger set.

    Parameters
    ----------
    hc : HandCase
        The hand.
    fingers : sequence of str
        Finger of each contact.
    grasp : str
        ``"pinch"`` or ``"precision"``.

    Raises
    ------
    RuntimeError
        When Drake is missing or its parser rejects the URDF.
    """

    def __init__(self, hc: HandCase, fingers: Sequence[str], grasp: str) -> None:
        if not HAVE_DRAKE:
            raise RuntimeError(f"pydrake not importable: {DRAKE_IMPORT_ERROR}")
        self.hc = hc
        self.fingers = list(fingers)
        self.grasp = grasp
        self.paper = PaperSolver(hc, fingers, grasp)  # for the Kabsch start only
        self.plant = MultibodyPlant(0.0)
        with tempfile.TemporaryDirectory() as tmp:
            path = stripped_urdf(hc.urdf, Path(tmp))
            models = Parser(self.plant).AddModels(str(path))
        self.plant.Finalize()
        self.model = models[0]
        self.context = self.plant.CreateDefaultContext()
        kin = self.paper.kin
        root = WORLD_RENAMED if kin.root == "world" else kin.root
        self.root = self.plant.GetBodyByName(root, self.model)
        if not self.root.is_floating_base_body():
            raise RuntimeError(f"root link {kin.root} is not floating in Drake")
        self.q_start = self.root.floating_positions_start()
        self.movable = kin.movable
        self.index = {
            n: self.plant.GetJointByName(n, self.model).position_start() for n in self.movable
        }
        self.lo = self.plant.GetPositionLowerLimits()
        self.hi = self.plant.GetPositionUpperLimits()

    def _new_ik(self) -> InverseKinematics:
        """Return an empty program on the plant (a subclass may give it a scene graph)."""
        return InverseKinematics(self.plant, with_joint_limits=True)

    def _program(self, problem: Problem) -> tuple[InverseKinematics, Array]:
        ik = self._new_ik()
        prog = ik.get_mutable_prog()
        q = ik.q()
        W = self.plant.world_frame()
        c_all = []
        for p, n, f in zip(problem.points, problem.normals, problem.fingers):
            spec = self.hc.specs[f]
            frame = self.plant.GetFrameByName(spec.link, self.model)
            a, b = np.asarray(spec.segment[0]), np.asarray(spec.segment[1])
            L = float(np.linalg.norm(b - a))
            u = (b - a) / L
            c = p + spec.radius * n
            c_all.append(c)
            if self.grasp == "pinch":
                pad = np.asarray(spec.pad, dtype=float)
                pad = pad - (pad @ u) * u
                pad /= np.linalg.norm(pad)
                y = np.cross(u, pad)
                X_LS = RigidTransform(RotationMatrix(np.column_stack((u, pad, y))), a)
                ik.AddPositionConstraint(
                    frameB=W,
                    p_BQ=c,
                    frameAbar=frame,
                    X_AbarA=X_LS,
                    p_AQ_lower=np.array([0.0, -PERP_TOL, -PERP_TOL]),
                    p_AQ_upper=np.array([L, PERP_TOL, PERP_TOL]),
                )
                ik.AddAngleBetweenVectorsConstraint(
                    frame, u, W, n, float(np.arccos(AXIS_COS)), float(np.arccos(-AXIS_COS))
                )
                ik.AddAngleBetweenVectorsConstraint(frame, pad, W, n, np.pi / 2 + PAD_MARGIN, np.pi)
            else:
                ik.AddPointToPointDistanceConstraint(frame, b, W, c, 0.0, PRECISION_TOL)
                ik.AddAngleBetweenVectorsConstraint(frame, u, W, n, np.pi / 2 + 1e-3, np.pi)
        for j, m in self.hc.mimics.items():
            # q_j - multiplier * q_source = offset
            A = np.array([[1.0, -m.multiplier]])
            prog.AddLinearEqualityConstraint(
                A, np.array([m.offset]), [q[self.index[j]], q[self.index[m.source]]]
            )
        return ik, np.array(c_all)

    def _initial(self, c: Array, dofs: dict[str, float]) -> Array:
        """Return a start ``q``: joint values ``dofs`` and the Kabsch wrist fit."""
        sp = self.paper
        q0 = np.array([dofs[d] for d in sp.dofs])
        x = sp.start(c, q0)
        X_WH, joints = sp.answer(x)
        q = np.zeros(self.plant.num_positions())
        for n, v in joints.items():
            q[self.index[n]] = v
        for n in sp.kin.dofs:  # joints of fingers not in contact: given value or mid range
            if n in dofs:
                q[self.index[n]] = dofs[n]
        for n, v in sp.kin.all_joints({d: q[self.index[d]] for d in sp.kin.dofs}).items():
            q[self.index[n]] = v
        quat = RotationMatrix(X_WH[:3, :3]).ToQuaternion()
        s = self.q_start
        q[s : s + 4] = quat.wxyz()
        q[s + 4 : s + 7] = X_WH[:3, 3]
        return q

    def shared_start(self, problem: Problem) -> Array:
        """Return the plant configuration of pinchgrasp's first start (``pg.first_start``)."""
        fs = pg.first_start(
            self.hc.hand, problem.points, problem.normals, problem.fingers, grasp=problem.grasp
        )
        q = np.zeros(self.plant.num_positions())
        for n, v in fs["joints"].items():
            if n in self.index:
                q[self.index[n]] = v
        s = self.q_start
        q[s : s + 4] = RotationMatrix(fs["wrist"][:3, :3]).ToQuaternion().wxyz()
        q[s + 4 : s + 7] = fs["wrist"][:3, 3]
        return q

    def answer(self, q: Array) -> tuple[Array, dict[str, float]]:
        """Return ``(X_WH, joint values)`` of a plant configuration ``q``."""
        self.plant.SetPositions(self.context, q)
        X_WH = self.plant.EvalBodyPoseInWorld(self.context, self.root).GetAsMatrix4()
        return X_WH, {n: float(q[self.index[n]]) for n in self.movable}

    def solve(
        self, problem: Problem, restarts: int = 20, seed: int = 0, first: str = "fit"
    ) -> Answer:
        """Solve one problem: restart (seeded random joints) until the verifier accepts.

        Parameters
        ----------
        problem : Problem
            World-frame points (m) and normals.
        restarts : int
            Extra starts after the first (mid-range) one.
        seed : int
            Seed of the random starts.
        first : {"fit", "pinchgrasp"}
            The first start: mid-range joints with the points-only Kabsch wrist fit, or
            pinchgrasp's own first start (``pinchgrasp.first_start``).

        Returns
        -------
        Answer
            The first verified answer, else the last one.
        """
        return self.solve_program(problem, self._program(problem), restarts, seed, first)

    def solve_program(
        self,
        problem: Problem,
        program: tuple[InverseKinematics, Array],
        restarts: int = 20,
        seed: int = 0,
        first: str = "fit",
    ) -> Answer:
        """:meth:`solve` with the program already built (``_program(problem)``)."""
        ik, c = program
        prog = ik.get_mutable_prog()
        kin = self.paper.kin
        rng = np.random.default_rng(seed)
        ans = Answer(None, None)
        for k in range(restarts + 1):
            if k == 0 and first == "pinchgrasp":
                q0 = self.shared_start(problem)
                start_dofs(kin, k, rng)  # the same random stream for the restarts
            else:
                q0 = self._initial(c, start_dofs(kin, k, rng))
            result = Solve(prog, q0)
            X_WH, joints = self.answer(result.GetSolution(ik.q()))
            ans = Answer(X_WH, joints, restarts=k, info=str(result.get_solver_id().name()))
            if verify(self.hc, problem, X_WH, joints, independent=False).ok:
                break
        return ans


def solve_problems(
    hc: HandCase, problems: Sequence[Problem], restarts: int = 20, first: str = "fit"
) -> list[tuple[Answer, float, float]]:
    """Solve problems one by one; return ``(answer, wall s, CPU s)`` per problem.

    The plant is built once per finger set / grasp type and each problem's program before
    its solve, neither timed (pinchgrasp's timings hold no set-up either; its problem set-up
    is in Rust and inside its solve call).
    """
    out: list[tuple[Answer, float, float]] = []
    solvers: dict[tuple[tuple[str, ...], str], DrakeSolver] = {}
    for pr in problems:
        key = (tuple(pr.fingers), pr.grasp)
        if key not in solvers:
            solvers[key] = DrakeSolver(hc, pr.fingers, pr.grasp)
        program = solvers[key]._program(pr)
        t0, c0 = time.perf_counter(), time.process_time()
        ans = solvers[key].solve_program(pr, program, restarts=restarts, seed=pr.seed, first=first)
        out.append((ans, time.perf_counter() - t0, time.process_time() - c0))
    return out
