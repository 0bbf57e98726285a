#!/usr/bin/env python3
r"""Check a pinchgrasp hand sidecar (``*.hand.toml``) against its URDF.

The sidecar names, for every finger, the URDF link its distal segment is fixed
to, the segment end points and pad direction in that link's frame, and the
fingertip radius.  This script parses the URDF with :mod:`xml.etree`, runs its
own forward kinematics (numpy only, mimic joints followed) and prints, at
``q = 0`` and at mid-range joint values:

* each finger's segment start and end in the URDF root frame,
* the segment length,
* whether flexing the finger's last non-fixed joint (or, if that joint is a
  mimic joint, its master) in the closing direction moves the fingertip
  towards the pad direction.

Why it has its own URDF parser and kinematics: it is an independent check of
the sidecars, so it deliberately shares no code path with the package.  A
sidecar checked through pinchgrasp's own URDF reader and forward kinematics
would inherit any error in them (an ``rpy`` convention, a mimic joint's
multiplier or offset, a frame of a fixed joint) and agree with itself; this
script reads the URDF text a second, unrelated way.  It also runs without
building the Rust extension (numpy and the standard library only; ``tomllib``
needs Python 3.11 or later).

The closing direction of a joint is taken as the side of its range that lies
farther from zero (``sign(lower + upper)``); e.g. ``[-0.2, 1.6]`` closes with
positive angles and ``[-0.785, 0]`` with negative ones.  It can be overridden
per finger with ``--closing FINGER=+1`` or ``--closing FINGER=-1``.

Static checks: the pad vector is a unit vector and roughly perpendicular to
the segment, the radius is positive, the link exists, finger names are unique.
Optional ``--expect FINGER=x,y,z`` compares the segment end (fingertip sphere
centre) at ``q = 0`` with a reference position in the root frame.

The exit status is 0 if every check passes and 1 otherwise.

Examples
--------
::

    python tools/check_hand_sidecar.py crates/grasp_core/data/dlr_hand2/dlr_hand2.hand.toml
    python tools/check_hand_sidecar.py tests/data/hands/allegro.hand.toml \
        --urdf /path/to/allegro_hand_right.urdf
"""

from __future__ import annotations

import argparse
import sys
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

Vec = NDArray[np.float64]
Mat = NDArray[np.float64]

#: Maximum allowed ``|cos|`` between the pad vector and the segment axis.
PAD_PERP_TOL = 0.1
#: Maximum allowed deviation of ``|pad|`` from 1.
PAD_UNIT_TOL = 1e-3
#: Joint step (rad or m) for the finite-difference flexion test.
FLEX_STEP = 1e-3


# --------------------------------------------------------------------------- #
# URDF model
# --------------------------------------------------------------------------- #
@dataclass
class Joint:
    """One URDF joint.

    Attributes
    ----------
    name, type, parent, child : str
        As in the URDF.
    origin : ndarray, shape (4, 4)
        Homogeneous transform parent frame -> joint frame at zero motion.
    axis : ndarray, shape (3,)
        Unit joint axis in the joint frame.
    lower, upper : float or None
        Position limits (``None`` if absent, e.g. continuous joints).
    mimic : tuple of (str, float, float) or None
        ``(master joint, multiplier, offset)`` if the joint mimics another.
    """

    name: str
    type: str
    parent: str
    child: str
    origin: Mat
    axis: Vec
    lower: float | None = None
    upper: float | None = None
    mimic: tuple[str, float, float] | None = None

    @property
    def moving(self) -> bool:
        """Whether the joint has a 1-DOF motion this checker models."""
        return self.type in ("revolute", "continuous", "prismatic")

    def motion(self, q: float) -> Mat:
        """Return the joint-motion transform for position ``q``.

        Parameters
        ----------
        q : float
            Joint position (rad for rotational, m for prismatic joints).

        Returns
        -------
        ndarray, shape (4, 4)
        """
        T = np.eye(4)
        if self.type in ("revolute", "continuous"):
            T[:3, :3] = axis_angle(self.axis, q)
        elif self.type == "prismatic":
            T[:3, 3] = self.axis * q
        return T


@dataclass
class Urdf:
    """Kinematic tree of a URDF file (links, joints, root)."""

    links: set[str]
    joints: dict[str, Joint]
    root: str
    joint_to_child: dict[str, Joint] = field(default_factory=dict)

    def chain(self, link: str) -> list[Joint]:
        """Return the joints from the root to ``link``, root first.

        Parameters
        ----------
        link : str
            Target link name.

        Returns
        -------
        list of Joint
        """
        out: list[Joint] = []
        cur = link
        while cur != self.root:
            j = self.joint_to_child[cur]
            out.append(j)
            cur = j.parent
        return out[::-1]

    def independent_joints(self) -> list[Joint]:
        """Return the moving, non-mimic joints."""
        return [j for j in self.joints.values() if j.moving and j.mimic is None]

    def full_configuration(self, q: dict[str, float]) -> dict[str, float]:
        """Expand independent joint values to all moving joints.

        Missing independent joints are 0; mimic joints follow their master,
        ``q_mimic = multiplier * q_master + offset`` (chains of mimics allowed).

        Parameters
        ----------
        q : dict of str to float
            Values of (some of) the independent joints.

        Returns
        -------
        dict of str to float
            A value for every moving joint.
        """
        full: dict[str, float] = {}

        def value(name: str, depth: int = 0) -> float:
            if name in full:
                return full[name]
            if depth > len(self.joints):
                raise ValueError(f"mimic cycle involving joint {name!r}")
            j = self.joints[name]
            if j.mimic is None:
                v = float(q.get(name, 0.0))
            else:
                master, mult, off = j.mimic
                v = mult * value(master, depth + 1) + off
            full[name] = v
            return v

        for j in self.joints.values():
            if j.moving:
                value(j.name)
        return full

    def link_pose(self, link: str, q: dict[str, float]) -> Mat:
        """Return the pose of ``link`` in the root frame.

        Parameters
        ----------
        link : str
            Link name.
        q : dict of str to float
            Independent joint values (others 0, mimics followed).

        Returns
        -------
        ndarray, shape (4, 4)
        """
        full = self.full_configuration(q)
        T = np.eye(4)
        for j in self.chain(link):
            T = T @ j.origin
            if j.moving:
                T = T @ j.motion(full[j.name])
        return T


def axis_angle(axis: Vec, angle: float) -> Mat:
    """Rotation matrix for a rotation of ``angle`` about the unit ``axis``."""
    x, y, z = axis
    K = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def rpy_matrix(roll: float, pitch: float, yaw: float) -> Mat:
    """URDF rotation ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def _floats(text: str | None, n: int, default: float = 0.0) -> list[float]:
    """Parse a whitespace-separated list of ``n`` floats (missing -> default)."""
    if text is None:
        return [default] * n
    vals = [float(t) for t in text.split()]
    if len(vals) != n:
        raise ValueError(f"expected {n} numbers, got {text!r}")
    return vals


def load_urdf(path: Path) -> Urdf:
    """Parse a URDF file into a :class:`Urdf`.

    Parameters
    ----------
    path : Path
        URDF file.

    Returns
    -------
    Urdf

    Raises
    ------
    ValueError
        If the file does not describe a single tree.
    """
    robot = ET.parse(path).getroot()
    links = {el.get("name", "") for el in robot.findall("link")}
    joints: dict[str, Joint] = {}
    for el in robot.findall("joint"):
        name = el.get("name", "")
        jtype = el.get("type", "")
        parent = el.find("parent")
        child = el.find("child")
        if parent is None or child is None:
            raise ValueError(f"joint {name!r} lacks parent or child")
        org = el.find("origin")
        xyz = _floats(org.get("xyz") if org is not None else None, 3)
        rpy = _floats(org.get("rpy") if org is not None else None, 3)
        T = np.eye(4)
        T[:3, :3] = rpy_matrix(*rpy)
        T[:3, 3] = xyz
        ax_el = el.find("axis")
        if ax_el is None or ax_el.get("xyz") is None:
            axis = np.array([1.0, 0.0, 0.0])  # URDF default axis
        else:
            axis = np.array(_floats(ax_el.get("xyz"), 3))
        if jtype in ("revolute", "continuous", "prismatic"):
            norm = np.linalg.norm(axis)
            if norm == 0:
                raise ValueError(f"joint {name!r} has a zero axis")
            axis = axis / norm
        lim = el.find("limit")
        lower = upper = None
        if lim is not None and jtype != "continuous":
            lower = float(lim.get("lower", 0.0))
            upper = float(lim.get("upper", 0.0))
        mim = el.find("mimic")
        mimic = None
        if mim is not None:
            mimic = (
                mim.get("joint", ""),
                float(mim.get("multiplier", 1.0)),
                float(mim.get("offset", 0.0)),
            )
        if jtype in ("floating", "planar"):
            print(f"warning: joint {name!r} of type {jtype} treated as fixed", file=sys.stderr)
        joints[name] = Joint(
            name, jtype, parent.get("link", ""), child.get("link", ""), T, axis, lower, upper, mimic
        )
    by_child: dict[str, Joint] = {}
    for j in joints.values():
        if j.child in by_child:
            raise ValueError(f"link {j.child!r} has two parent joints")
        by_child[j.child] = j
    roots = sorted(links - set(by_child))
    if len(roots) != 1:
        raise ValueError(f"expected one root link, found {roots}")
    for j in joints.values():
        if j.mimic is not None and j.mimic[0] not in joints:
            raise ValueError(f"joint {j.name!r} mimics unknown joint {j.mimic[0]!r}")
    return Urdf(links, joints, roots[0], by_child)


# --------------------------------------------------------------------------- #
# Sidecar
# --------------------------------------------------------------------------- #
@dataclass
class Finger:
    """One ``[[finger]]`` table of a sidecar (all vectors in ``link`` frame)."""

    name: str
    link: str
    segment_start: Vec
    segment_end: Vec
    pad: Vec
    radius: float


def load_sidecar(path: Path) -> tuple[str | None, list[Finger]]:
    """Read a ``*.hand.toml`` sidecar.

    Parameters
    ----------
    path : Path
        Sidecar file.

    Returns
    -------
    urdf : str or None
        The optional ``urdf`` key (relative to the sidecar).
    fingers : list of Finger
    """
    with path.open("rb") as fh:
        data = tomllib.load(fh)
    fingers = []
    for f in data.get("finger", []):
        fingers.append(
            Finger(
                name=str(f["name"]),
                link=str(f["link"]),
                segment_start=np.asarray(f["segment_start"], dtype=float),
                segment_end=np.asarray(f["segment_end"], dtype=float),
                pad=np.asarray(f["pad"], dtype=float),
                radius=float(f["radius"]),
            )
        )
    return data.get("urdf"), fingers


# --------------------------------------------------------------------------- #
# Checks
# --------------------------------------------------------------------------- #
def mid_configuration(model: Urdf) -> dict[str, float]:
    """Mid-range value of every independent joint (continuous joints: 0)."""
    q = {}
    for j in model.independent_joints():
        if j.lower is not None and j.upper is not None:
            q[j.name] = 0.5 * (j.lower + j.upper)
        else:
            q[j.name] = 0.0
    return q


def flex_joint(model: Urdf, link: str) -> tuple[Joint, Joint]:
    """Return the last moving joint above ``link`` and the joint driving it.

    Parameters
    ----------
    model : Urdf
    link : str

    Returns
    -------
    last : Joint
        Last non-fixed joint on the chain root -> ``link``.
    driver : Joint
        ``last`` itself, or the independent master it (transitively) mimics.
    """
    moving = [j for j in model.chain(link) if j.moving]
    if not moving:
        raise ValueError(f"link {link!r} has no moving joint above it")
    last = moving[-1]
    driver = last
    while driver.mimic is not None:
        driver = model.joints[driver.mimic[0]]
    return last, driver


def closing_sign(joint: Joint) -> float:
    """Return the closing direction of a joint: the side of its range farther from 0."""
    if joint.lower is None or joint.upper is None:
        return 1.0
    s = joint.lower + joint.upper
    return 1.0 if s >= 0 else -1.0


def to_root(T: Mat, p: Vec) -> Vec:
    """Map a point from a link frame to the root frame."""
    return T[:3, :3] @ p + T[:3, 3]


def fmt(v: Vec) -> str:
    """Format a 3-vector in metres with 5 decimals."""
    return "(" + ", ".join(f"{x: .5f}" for x in v) + ")"


def check(
    model: Urdf,
    fingers: list[Finger],
    expect: dict[str, Vec],
    closing: dict[str, float],
    tol: float,
) -> bool:
    """Print the report for all fingers and return whether all checks pass.

    Parameters
    ----------
    model : Urdf
        Parsed URDF.
    fingers : list of Finger
        Sidecar fingers.
    expect : dict of str to ndarray
        Optional reference segment ends at ``q = 0`` (root frame).
    closing : dict of str to float
        Optional closing-sign overrides (+1 / -1) per finger.
    tol : float
        Tolerance for ``expect`` (m).

    Returns
    -------
    bool
    """
    ok = True

    def fail(msg: str) -> None:
        nonlocal ok
        ok = False
        print(f"  FAIL: {msg}")

    names = [f.name for f in fingers]
    print(
        f"root link: {model.root}; {len(fingers)} fingers; "
        f"{len(model.independent_joints())} independent joints"
    )
    if len(set(names)) != len(names):
        fail(f"duplicate finger names {names}")
    if not fingers:
        fail("no [[finger]] tables")
    configs = {"q=0": {}, "q=mid": mid_configuration(model)}
    for f in fingers:
        print(f"\n[{f.name}] link {f.link}, radius {f.radius:.4f} m")
        if f.link not in model.links:
            fail(f"link {f.link!r} not in URDF")
            continue
        seg = f.segment_end - f.segment_start
        seg_len = float(np.linalg.norm(seg))
        pad_norm = float(np.linalg.norm(f.pad))
        print(f"  segment length {seg_len:.5f} m; |pad| = {pad_norm:.5f}")
        if f.radius <= 0:
            fail("radius must be > 0")
        if abs(pad_norm - 1.0) > PAD_UNIT_TOL:
            fail(f"pad is not a unit vector (|pad| = {pad_norm:.5f})")
        if seg_len > 0 and pad_norm > 0:
            c = float(seg @ f.pad) / (seg_len * pad_norm)
            print(f"  cos(pad, segment) = {c:+.4f}")
            if abs(c) > PAD_PERP_TOL:
                fail(f"pad not perpendicular to segment (cos = {c:+.3f})")
        elif seg_len == 0:
            print("  note: zero-length segment (sphere-only fingertip)")
        last, driver = flex_joint(model, f.link)
        sign = closing.get(f.name, closing_sign(driver))
        via = "" if driver is last else f" (mimic of {driver.name})"
        print(
            f"  flex joint: {last.name}{via}, closing sign {sign:+.0f}, "
            f"range [{driver.lower}, {driver.upper}]"
        )
        for label, q in configs.items():
            T = model.link_pose(f.link, q)
            a, b = to_root(T, f.segment_start), to_root(T, f.segment_end)
            length = np.linalg.norm(b - a)
            print(f"  {label:5s} start {fmt(a)}  end {fmt(b)}  |end-start| {length:.5f}")
            # finite-difference flexion test
            q2 = dict(q)
            q2[driver.name] = q.get(driver.name, 0.0) + sign * FLEX_STEP
            b2 = to_root(model.link_pose(f.link, q2), f.segment_end)
            d = b2 - b
            pad_root = T[:3, :3] @ f.pad
            dn = float(np.linalg.norm(d))
            if dn < 1e-12:
                fail(f"{label}: tip does not move when flexing {driver.name}")
                continue
            c = float(d @ pad_root) / (dn * max(pad_norm, 1e-12))
            verdict = "yes" if c > 0 else "NO"
            print(
                f"  {label:5s} closing {driver.name} moves tip towards pad: "
                f"{verdict} (cos = {c:+.3f})"
            )
            if c <= 0:
                fail(f"{label}: closing moves the tip away from the pad")
        if f.name in expect:
            b0 = to_root(model.link_pose(f.link, {}), f.segment_end)
            err = float(np.linalg.norm(b0 - expect[f.name]))
            status = "ok" if err <= tol else "FAIL"
            print(f"  expected end at q=0 {fmt(expect[f.name])}: error {err:.2e} m [{status}]")
            if err > tol:
                fail(f"segment end differs from expected by {err:.2e} m")
    unknown = set(expect) - set(names)
    if unknown:
        fail(f"--expect names unknown fingers {sorted(unknown)}")
    print("\nRESULT:", "all checks passed" if ok else "some checks FAILED")
    return ok


def _parse_vec(spec: str) -> tuple[str, Vec]:
    """Parse ``NAME=x,y,z``."""
    name, _, rest = spec.partition("=")
    vals = [float(t) for t in rest.split(",")]
    if len(vals) != 3:
        raise argparse.ArgumentTypeError(f"expected NAME=x,y,z, got {spec!r}")
    return name, np.asarray(vals)


def _parse_sign(spec: str) -> tuple[str, float]:
    """Parse ``NAME=+1`` / ``NAME=-1``."""
    name, _, rest = spec.partition("=")
    v = float(rest)
    if v not in (1.0, -1.0):
        raise argparse.ArgumentTypeError(f"expected NAME=+1 or NAME=-1, got {spec!r}")
    return name, v


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the exit status."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("sidecar", type=Path, help="*.hand.toml file")
    ap.add_argument("--urdf", type=Path, help="URDF file (default: the sidecar's `urdf` key)")
    ap.add_argument(
        "--expect",
        type=_parse_vec,
        action="append",
        default=[],
        metavar="FINGER=x,y,z",
        help="reference segment end at q=0, root frame (m)",
    )
    ap.add_argument(
        "--closing",
        type=_parse_sign,
        action="append",
        default=[],
        metavar="FINGER=+1|-1",
        help="override the closing sign of a finger's flex joint",
    )
    ap.add_argument("--tol", type=float, default=1e-5, help="tolerance for --expect (m)")
    args = ap.parse_args(argv)

    urdf_key, fingers = load_sidecar(args.sidecar)
    urdf_path = args.urdf
    if urdf_path is None:
        if urdf_key is None:
            ap.error("sidecar has no `urdf` key; pass --urdf")
        urdf_path = args.sidecar.parent / urdf_key
    print(f"sidecar: {args.sidecar}\nurdf:    {urdf_path}")
    model = load_urdf(urdf_path)
    ok = check(model, fingers, dict(args.expect), dict(args.closing), args.tol)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
