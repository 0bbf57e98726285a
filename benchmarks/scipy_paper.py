"""The paper's method as a user would transcribe it: NumPy kinematics + SciPy Levenberg-Marquardt.

Borst, Fischer, Hirzinger (IROS 2002), section 3: parameters ``x = (tau, theta, l)`` with the
wrist ``tau`` (translation in m + rotation vector in rad), the independent joint values of the
fingers in contact (rad or m) and one virtual slide ``l_i`` (m) per pinch contact; residuals in
the penalty form of eq. 10 / 11 / 13 / 16,

* ``sqrt(p_e) * (t_tip - t_GP) / s`` (position, eq. 4 / 15; ``s = 1 cm`` makes it unitless),
* ``sqrt(p_e) * (u . n)`` (pinch axis perpendicular to the normal, eq. 3),
* ``exp(p_b * g / 2)`` for every inequality ``g <= 0`` (so the squared residual is the paper's
  ``exp(p_b * g)``): joint limits (eq. 5), slide bounds ``0 <= l <= L`` (eq. 6, normalised by
  ``L``), the pad facing the object ``pad . n < 0`` and, for precision, ``u . n <= 0``
  (eq. 14). The joint-limit terms aim ``LIMIT_MARGIN`` inside the limits and the direction
  terms ``DIRECTION_MARGIN`` inside theirs: with a finite ``p_b`` the answer otherwise ends a
  few mrad outside;

minimised by ``scipy.optimize.least_squares(method="lm")`` with its default finite-difference
Jacobian, over a few penalty stages with growing ``p_e`` and ``p_b`` (penalty continuation).
The start: mid-range joints, wrist from a rigid (Kabsch) fit of the mid-range fingertips onto
the offset contacts. When the answer fails the common verifier, up to ``restarts`` more starts
with random joints (seeded) follow.

Frames: ``W`` world, ``H`` hand (URDF root link), ``L`` link. Units: m, rad.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from common import HandCase, Problem, verify
from numpy.typing import NDArray
from scipy.optimize import least_squares

import pinchgrasp as pg

Array = NDArray[np.float64]

#: Penalty continuation: (p_e, p_b) per stage.
STAGES: tuple[tuple[float, float], ...] = ((1.0, 10.0), (1e2, 50.0), (1e4, 200.0), (1e6, 1000.0))
EXPONENT_CAP = 50.0  # bound-penalty exponents are capped here (no overflow far outside)
POSITION_SCALE = 0.01  # m; position residuals are in units of this length
DIRECTION_MARGIN = 0.01  # the pad / axis inequalities aim this far inside their bound
LIMIT_MARGIN = 0.01  # rad (or m); joint-limit penalties aim this far inside the URDF limits
STAGE_NFEV = 30  # function evaluations per LM stage, times (len(x) + 1)


def rpy_matrix(rpy: Sequence[float]) -> Array:
    """Return ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (URDF convention) for ``rpy`` in rad."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def axis_angle_matrix(axis: Array, angle: float) -> Array:
    """Return the rotation by ``angle`` (rad) about the unit vector ``axis`` (Rodrigues)."""
    x, y, z = axis
    c, s = np.cos(angle), np.sin(angle)
    C = 1.0 - c
    return np.array(
        [
            [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
        ]
    )


def rotvec_matrix(v: Array) -> Array:
    """Return the rotation matrix of a rotation vector ``v`` (rad)."""
    angle = float(np.linalg.norm(v))
    if angle < 1e-12:
        return np.eye(3)
    return axis_angle_matrix(v / angle, angle)


@dataclass
class Joint:
    """A URDF joint.

    Attributes
    ----------
    name, type, parent, child : str
        As in the URDF (type: revolute, continuous, prismatic or fixed).
    origin : ndarray, shape (4, 4)
        ``X_PJ``: the joint frame in the parent link frame (origin xyz in m, rpy in rad).
    axis : ndarray, shape (3,)
        Unit axis in the joint frame.
    lower, upper : float
        Limits (rad or m); -inf / inf for continuous joints.
    mimic : tuple of (str, float, float) or None
        ``(source, multiplier, offset)``.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: Array
    axis: Array
    lower: float
    upper: float
    mimic: tuple[str, float, float] | None

    def __post_init__(self) -> None:
        a = self.axis
        self._K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        self._aa = np.outer(a, a)
        self._I = np.eye(3)

    def rotation(self, q: float) -> Array:
        """Return the rotation (3, 3) of a revolute / continuous joint at ``q`` (rad)."""
        c, s = np.cos(q), np.sin(q)
        return c * self._I + s * self._K + (1.0 - c) * self._aa

    def motion(self, q: float) -> Array:
        """Return ``X_JC``, the child frame in the joint frame at value ``q`` (rad or m)."""
        X = np.eye(4)
        if self.type in ("revolute", "continuous"):
            X[:3, :3] = axis_angle_matrix(self.axis, q)
        elif self.type == "prismatic":
            X[:3, 3] = self.axis * q
        return X


def _floats(text: str | None, default: str) -> Array:
    return np.array([float(v) for v in (text or default).split()])


class UrdfKinematics:
    """Forward kinematics of a URDF tree in NumPy.

    Parameters
    ----------
    path : str or pathlib.Path
        The URDF file (read with ``xml.etree``; visual and collision elements are ignored).
    """

    def __init__(self, path: str | Path) -> None:
        root = ET.parse(path).getroot()
        self.joints: dict[str, Joint] = {}
        for j in root.iter("joint"):
            o = j.find("origin")
            X = np.eye(4)
            if o is not None:
                X[:3, :3] = rpy_matrix(_floats(o.get("rpy"), "0 0 0"))
                X[:3, 3] = _floats(o.get("xyz"), "0 0 0")
            a = j.find("axis")
            axis = _floats(a.get("xyz") if a is not None else None, "1 0 0")
            axis = axis / np.linalg.norm(axis)
            lim = j.find("limit")
            jt = j.attrib["type"]
            lo, hi = -np.inf, np.inf
            if jt in ("revolute", "prismatic") and lim is not None:
                lo, hi = float(lim.get("lower", "0")), float(lim.get("upper", "0"))
            m = j.find("mimic")
            mimic = None
            if m is not None:
                mimic = (
                    m.attrib["joint"],
                    float(m.get("multiplier", "1")),
                    float(m.get("offset", "0")),
                )
            self.joints[j.attrib["name"]] = Joint(
                j.attrib["name"],
                jt,
                j.find("parent").attrib["link"],  # type: ignore[union-attr]
                j.find("child").attrib["link"],  # type: ignore[union-attr]
                X,
                axis,
                lo,
                hi,
                mimic,
            )
        self.parent_joint = {j.child: j for j in self.joints.values()}
        links = [lk.attrib["name"] for lk in root.iter("link")]
        roots = [lk for lk in links if lk not in self.parent_joint]
        self.root = roots[0]
        self.movable = [n for n, j in self.joints.items() if j.type != "fixed"]
        self.dofs = [n for n in self.movable if self.joints[n].mimic is None]

    def chain(self, link: str) -> list[Joint]:
        """Return the joints from the root to ``link``, root first."""
        out = []
        while link in self.parent_joint:
            j = self.parent_joint[link]
            out.append(j)
            link = j.parent
        return out[::-1]

    def value(self, joint: Joint, dofs: Mapping[str, float]) -> float:
        """Return a movable joint's value (rad or m) given the independent DOF values."""
        if joint.mimic is not None:
            src, mult, off = joint.mimic
            return mult * dofs[src] + off
        return dofs[joint.name]

    def link_pose(self, link: str, dofs: Mapping[str, float]) -> Array:
        """Return ``X_HL``, the pose of ``link`` in the hand (root) frame."""
        X = np.eye(4)
        for j in self.chain(link):
            X = X @ j.origin
            if j.type != "fixed":
                X = X @ j.motion(self.value(j, dofs))
        return X

    def mid(self, name: str) -> float:
        """Return the middle of a joint's range (0 for continuous joints), rad or m."""
        j = self.joints[name]
        return 0.0 if not np.isfinite(j.lower) else 0.5 * (j.lower + j.upper)

    def all_joints(self, dofs: Mapping[str, float]) -> dict[str, float]:
        """Return every movable joint's value; DOFs not in ``dofs`` are at mid range."""
        full = {d: float(dofs.get(d, self.mid(d))) for d in self.dofs}
        return {n: float(self.value(self.joints[n], full)) for n in self.movable}


def kabsch(P: Array, Q: Array) -> Array:
    """Return the rigid ``X`` (4, 4) minimising ``sum |X P_i - Q_i|^2``; P, Q shape (n, 3), m.

    For two points the rotation about their line is whatever the SVD gives.
    """
    pc, qc = P.mean(axis=0), Q.mean(axis=0)
    H = (P - pc).T @ (Q - qc)
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0
    R = Vt.T @ np.diag([1.0, 1.0, d]) @ U.T
    X = np.eye(4)
    X[:3, :3] = R
    X[:3, 3] = qc - R @ pc
    return X


@dataclass
class Answer:
    """A method's answer: ``X_WH`` (4, 4), every joint value (rad or m) and bookkeeping."""

    wrist: Array | None
    joints: dict[str, float] | None
    restarts: int = 0
    nfev: int = 0
    info: str = ""


class PaperSolver:
    """The penalty least-squares formulation of the paper for one hand and finger set.

    Parameters
    ----------
    hc : HandCase
        The hand (its URDF file is parsed here; the pinchgrasp object is only used by the
        verifier).
    fingers : sequence of str
        Finger of each contact.
    grasp : str
        ``"pinch"`` or ``"precision"``.
    """

    def __init__(self, hc: HandCase, fingers: Sequence[str], grasp: str) -> None:
        self.hc = hc
        self.kin = UrdfKinematics(hc.urdf)
        self.fingers = list(fingers)
        self.grasp = grasp
        self.specs = [hc.specs[f] for f in self.fingers]
        self.chains = [self.kin.chain(s.link) for s in self.specs]
        used: list[str] = []
        for ch in self.chains:
            for j in ch:
                if j.type == "fixed":
                    continue
                d = j.mimic[0] if j.mimic is not None else j.name
                if d not in used:
                    used.append(d)
        self.dofs = used
        self.lo = np.array([self.kin.joints[d].lower for d in used])
        self.hi = np.array([self.kin.joints[d].upper for d in used])
        self.finite = np.isfinite(self.lo)
        self.seg = [(np.asarray(s.segment[0]), np.asarray(s.segment[1])) for s in self.specs]
        self.pads = [np.asarray(s.pad, dtype=float) for s in self.specs]
        self.length = np.array([np.linalg.norm(b - a) for a, b in self.seg])
        self.n_slides = len(self.fingers) if grasp == "pinch" else 0
        # Mimic joints on the chains (value = mult * source + offset) still carry limits.
        self.mimic_limits = [
            (j.mimic[0], j.mimic[1], j.mimic[2], j.lower, j.upper)
            for j in {jj.name: jj for ch in self.chains for jj in ch}.values()
            if j.mimic is not None and np.isfinite(j.lower)
        ]

    # -- kinematics -------------------------------------------------------------------------
    def _distal_poses(self, q: Array) -> list[tuple[Array, Array]]:
        """Return ``(R_HL, t_HL)`` of each contact's distal link (t in m)."""
        dofs = dict(zip(self.dofs, q))
        out = []
        for ch in self.chains:
            R, t = np.eye(3), np.zeros(3)
            for j in ch:
                t = R @ j.origin[:3, 3] + t
                R = R @ j.origin[:3, :3]
                if j.type in ("revolute", "continuous"):
                    R = R @ j.rotation(self.kin.value(j, dofs))
                elif j.type == "prismatic":
                    t = t + R @ (j.axis * self.kin.value(j, dofs))
            out.append((R, t))
        return out

    def _segments(self, x: Array) -> list[tuple[Array, Array, Array]]:
        """Return world ``(A, u, pad)`` per contact for parameters ``x``."""
        R_WH = rotvec_matrix(x[3:6])
        t_WH = x[:3]
        out = []
        poses = self._distal_poses(x[6 : 6 + len(self.dofs)])
        for (R_HL, t_HL), (a, b), pad_l in zip(poses, self.seg, self.pads):
            R = R_WH @ R_HL
            t = R_WH @ t_HL + t_WH
            A = R @ a + t
            u = R @ (b - a)
            u /= np.linalg.norm(u)
            pad = R @ pad_l
            pad = pad - (pad @ u) * u
            pad /= np.linalg.norm(pad)
            out.append((A, u, pad))
        return out

    # -- residuals (the paper's H = sum of squares of these) --------------------------------
    def residuals(self, x: Array, c: Array, n: Array, pe: float, pb: float) -> Array:
        """Return the penalty residual vector at ``x``.

        Parameters
        ----------
        x : ndarray
            ``(t_WH [m], rotvec_WH [rad], dofs [rad or m], slides [m])``.
        c, n : ndarray, shape (k, 3)
            Offset contacts (m) and normals, world frame.
        pe, pb : float
            Equality-penalty weight and bound-penalty sharpness.
        """
        nd = len(self.dofs)
        q = x[6 : 6 + nd]
        slides = x[6 + nd :]
        eq: list[float] = []  # equality residuals (unweighted)
        ex: list[float] = []  # inequality functions g (want g <= 0)
        for i, (A, u, pad) in enumerate(self._segments(x)):
            if self.grasp == "pinch":
                L = self.length[i]
                eq.extend((A + slides[i] * u - c[i]) / POSITION_SCALE)
                eq.append(float(u @ n[i]))
                ex.extend(
                    (float(pad @ n[i]) + DIRECTION_MARGIN, -slides[i] / L, (slides[i] - L) / L)
                )
            else:
                eq.extend((A + self.length[i] * u - c[i]) / POSITION_SCALE)
                ex.append(float(u @ n[i]) + DIRECTION_MARGIN)
        fin = self.finite
        ex.extend(self.lo[fin] + LIMIT_MARGIN - q[fin])
        ex.extend(q[fin] - self.hi[fin] + LIMIT_MARGIN)
        dofs = dict(zip(self.dofs, q))
        for src, mult, off, lo, hi in self.mimic_limits:
            v = mult * dofs[src] + off
            ex.extend((lo + LIMIT_MARGIN - v, v - hi + LIMIT_MARGIN))
        bound = np.exp(np.minimum(0.5 * pb * np.asarray(ex), EXPONENT_CAP))
        return np.concatenate((np.sqrt(pe) * np.asarray(eq), bound))

    # -- start and solve ----------------------------------------------------------------------
    def start(self, c: Array, q0: Array) -> Array:
        """Return the start ``x``: joints ``q0`` and the Kabsch wrist fit of the tips onto ``c``."""
        x = np.zeros(6 + len(self.dofs) + self.n_slides)
        x[6 : 6 + len(self.dofs)] = q0
        tips = []
        for (R, t), (a, b) in zip(self._distal_poses(q0), self.seg):
            local = 0.5 * (a + b) if self.grasp == "pinch" else b
            tips.append(R @ local + t)
        X_WH = kabsch(np.array(tips), c)
        x[:3] = X_WH[:3, 3]
        x[3:6] = _matrix_rotvec(X_WH[:3, :3])
        if self.n_slides:
            x[6 + len(self.dofs) :] = 0.5 * self.length
        return x

    def shared_start(self, problem: Problem) -> Array:
        """Return the start ``x`` at pinchgrasp's first start (``pinchgrasp.first_start``)."""
        fs = pg.first_start(
            self.hc.hand, problem.points, problem.normals, problem.fingers, grasp=problem.grasp
        )
        x = np.zeros(6 + len(self.dofs) + self.n_slides)
        x[:3] = fs["wrist"][:3, 3]
        x[3:6] = _matrix_rotvec(fs["wrist"][:3, :3])
        x[6 : 6 + len(self.dofs)] = [fs["joints"][d] for d in self.dofs]
        if self.n_slides:
            x[6 + len(self.dofs) :] = 0.5 * self.length
        return x

    def answer(self, x: Array) -> tuple[Array, dict[str, float]]:
        """Return ``(X_WH, all joint values)`` for parameters ``x``."""
        X = np.eye(4)
        X[:3, :3] = rotvec_matrix(x[3:6])
        X[:3, 3] = x[:3]
        dofs = dict(zip(self.dofs, x[6 : 6 + len(self.dofs)]))
        return X, self.kin.all_joints(dofs)

    def solve(
        self, problem: Problem, restarts: int = 2, seed: int = 0, first: str = "fit"
    ) -> Answer:
        """Solve one problem; restart (random joints, seeded) while the verifier rejects.

        Parameters
        ----------
        problem : Problem
            World-frame points (m) and outward normals.
        restarts : int
            Extra starts after the first one.
        seed : int
            Seed of the random restart joints.
        first : {"fit", "pinchgrasp"}
            The first start: mid-range joints with the points-only Kabsch wrist fit, or
            pinchgrasp's own first start (``pinchgrasp.first_start``: mid range, the fit
            of points, pads and normals).

        Returns
        -------
        Answer
            The last answer tried (verified, or the final failing one).
        """
        radius = np.array([s.radius for s in self.specs])
        c = problem.points + radius[:, None] * problem.normals
        n = problem.normals
        rng = np.random.default_rng(seed)
        fin = np.isfinite(self.lo)
        q_mid = np.where(fin, 0.5 * (np.where(fin, self.lo, 0) + np.where(fin, self.hi, 0)), 0.0)
        nfev = 0
        ans = Answer(None, None)
        for k in range(restarts + 1):
            if k == 0:
                q0 = q_mid
            else:
                q0 = np.where(
                    fin, rng.uniform(np.where(fin, self.lo, -1), np.where(fin, self.hi, 1)), 0.0
                )
            x = self.start(c, q0) if k > 0 or first == "fit" else self.shared_start(problem)
            for pe, pb in STAGES:
                r = least_squares(
                    self.residuals,
                    x,
                    method="lm",
                    args=(c, n, pe, pb),
                    max_nfev=STAGE_NFEV * (len(x) + 1),
                    xtol=1e-8,
                    ftol=1e-8,
                )
                x = r.x
                nfev += int(r.nfev)
                wrist, joints = self.answer(x)
                ans = Answer(wrist, joints, restarts=k, nfev=nfev)
                if verify(self.hc, problem, wrist, joints, independent=False).ok:
                    return ans
        return ans


def _matrix_rotvec(R: Array) -> Array:
    """Return the rotation vector (rad) of a rotation matrix."""
    cos = np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0)
    angle = float(np.arccos(cos))
    if angle < 1e-9:
        return np.zeros(3)
    if np.pi - angle < 1e-6:
        # Near pi: axis from the largest diagonal of (R + I) / 2.
        B = 0.5 * (R + np.eye(3))
        i = int(np.argmax(np.diag(B)))
        axis = B[:, i] / np.sqrt(B[i, i])
        return axis * angle
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w / (2.0 * np.sin(angle)) * angle


def solve_problems(
    hc: HandCase, problems: Sequence[Problem], restarts: int = 2, first: str = "fit"
) -> list[tuple[Answer, float, float]]:
    """Solve problems one by one; return ``(answer, wall s, CPU s)`` per problem.

    `first` is the first start of every problem (see :meth:`PaperSolver.solve`).
    """
    import time

    out: list[tuple[Answer, float, float]] = []
    solvers: dict[tuple[Any, ...], PaperSolver] = {}
    for pr in problems:
        key = (tuple(pr.fingers), pr.grasp)
        if key not in solvers:
            solvers[key] = PaperSolver(hc, pr.fingers, pr.grasp)
        t0, c0 = time.perf_counter(), time.process_time()
        ans = solvers[key].solve(pr, restarts=restarts, seed=pr.seed, first=first)
        out.append((ans, time.perf_counter() - t0, time.process_time() - c0))
    return out
