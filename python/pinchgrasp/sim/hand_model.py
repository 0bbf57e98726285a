"""The hand as an MJCF body tree, from the same model the solver uses.

The kinematic tree, joint axes, limits, effort limits and mimic couplings come
from the hand's URDF text (:attr:`Hand.urdf_text`); the collision geometry is
:meth:`Hand.link_shapes`, the shapes the core checks collisions with (URDF
boxes, cylinders, spheres, convex hulls of meshes, and the capsules it
substitutes for missing geometry), so the simulated hand touches the object
where the solver's does. Each link is a body in its own URDF frame; a joint's
origin becomes the child body's pose; a ``<mimic>`` becomes a joint equality
``q = offset + multiplier q_source`` (``polycoef``). Masses and inertias are the
URDF's ``<inertial>``; a link without one gets MuJoCo's inertia of its geoms at
the density of water (and a floor of 1 g, so that no moving body is massless).

Every independent DOF (the joint defining it, not a mimic) gets a position
servo: ``kp = effort / servo_saturation`` from the URDF effort limit, force
clipped at the effort, damping ``kv = servo_damping * kp``.

Hand geoms collide with the object only (``contype``/``conaffinity`` bits), as
the solver's collision check does not ask the hand to avoid itself here: the
verified answers are already free of self collision.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pinchgrasp._core import Hand
from pinchgrasp.sim._frames import fmt, mesh_asset, quat_from_matrix, rpy_matrix
from pinchgrasp.sim.settings import ObjectSettings, SimSettings

__all__ = ["BODY_PREFIX", "HandModel", "body_name", "hand_mjcf"]

#: Prefix of the MJCF body of each URDF link (see :func:`body_name`).
BODY_PREFIX = "pg_link_"

#: Joint armature (kg m^2 or kg): the rotor inertia a real servo adds; it keeps
#: the light distal links stable at the simulation's time step.
ARMATURE = 1e-4

#: Collision bits: hand geoms touch object geoms only.
HAND_BITS = 'contype="1" conaffinity="2"'


@dataclass(frozen=True)
class _UrdfJoint:
    name: str
    kind: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    effort: float
    mimic: tuple[str, float, float] | None


@dataclass
class HandModel:
    """The hand's MJCF text and what a simulation needs to drive it.

    Attributes
    ----------
    body : str
        The MJCF ``<body>`` of the root link (a mocap body placed at ``X_WH``).
    equalities : str
        The ``<equality>`` children (mimic couplings).
    actuators : str
        The ``<actuator>`` children, one position servo per DOF.
    assets : str
        The ``<asset>`` children (meshes of convex link shapes).
    dof_joints : list of str
        The joint each servo drives, actuator order (the hand's DOF names).
    joints : list of str
        Every movable joint, MJCF names equal to the URDF's.
    """

    body: str
    equalities: str
    actuators: str
    assets: str
    dof_joints: list[str]
    joints: list[str]
    link_of_geom: dict[str, str] = field(default_factory=dict)


def hand_mjcf(hand: Hand, settings: SimSettings, obj: ObjectSettings) -> HandModel:
    """Return the MJCF pieces of `hand` (see :class:`HandModel`).

    Parameters
    ----------
    hand : Hand
        The hand; its URDF text and collision shapes are read.
    settings : SimSettings
        Servo gains.
    obj : ObjectSettings
        Friction of the hand geoms (the object's, so that the pair's is it).
    """
    root = ET.fromstring(hand.urdf_text)
    joints = [_parse_joint(j) for j in root.iter("joint")]
    inertials = {link.get("name", ""): link.find("inertial") for link in root.iter("link")}
    children: dict[str, list[_UrdfJoint]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
    child_links = {j.child for j in joints}
    root_link = next(
        name
        for name in (link.get("name", "") for link in root.iter("link"))
        if name not in child_links
    )
    shapes: dict[str, list[dict[str, Any]]] = {}
    for s in hand.link_shapes():
        shapes.setdefault(s["link"], []).append(s)
    friction = (
        f'friction="{fmt([obj.sliding_friction, obj.torsional_friction, 0.0001])}" condim="4"'
    )
    assets: list[str] = []
    link_of_geom: dict[str, str] = {}

    def geoms(link: str) -> str:
        out = []
        for k, s in enumerate(shapes.get(link, [])):
            name = f"{link}__{k}"
            link_of_geom[name] = link
            out.append(_geom(name, s, friction, assets))
        return "".join(out)

    def body(link: str, joint: _UrdfJoint | None) -> str:
        head = f'<body name="{body_name(link)}"'
        if joint is not None:
            quat = quat_from_matrix(joint.origin[:3, :3])
            head += f' pos="{fmt(joint.origin[:3, 3])}" quat="{fmt(quat)}"'
        parts = [head + ">"]
        if joint is not None and joint.kind != "fixed":
            parts.append(_joint(joint))
        parts.append(_inertial(inertials.get(link)))
        parts.append(geoms(link))
        parts.extend(body(j.child, j) for j in children.get(link, []))
        parts.append("</body>")
        return "".join(parts)

    movable = [j for j in joints if j.kind != "fixed"]
    by_name = {j.name: j for j in movable}
    dof_joints = list(hand.dof_names)
    actuators = "".join(_servo(by_name[name], settings) for name in dof_joints)
    equalities = "".join(
        f'<joint joint1="{j.name}" joint2="{j.mimic[0]}" '
        f'polycoef="{fmt([j.mimic[2], j.mimic[1], 0, 0, 0])}"/>'
        for j in movable
        if j.mimic is not None
    )
    root_body = body_name(root_link)
    tree = body(root_link, None).replace(
        f'<body name="{root_body}">', f'<body name="{root_body}" mocap="true">', 1
    )
    return HandModel(
        body=tree,
        equalities=equalities,
        actuators=actuators,
        assets="".join(assets),
        dof_joints=dof_joints,
        joints=[j.name for j in movable],
        link_of_geom=link_of_geom,
    )


def body_name(link: str) -> str:
    """Return the name of the MJCF body of URDF link `link`.

    It is prefixed: a URDF may name a link ``world`` (the Shadow hand's root), the
    name of MuJoCo's own world body.
    """
    return f"{BODY_PREFIX}{link}"


def _parse_joint(e: ET.Element) -> _UrdfJoint:
    """One URDF ``<joint>`` element."""
    origin = np.eye(4)
    o = e.find("origin")
    if o is not None:
        origin[:3, 3] = [float(v) for v in o.get("xyz", "0 0 0").split()]
        origin[:3, :3] = rpy_matrix(*(float(v) for v in o.get("rpy", "0 0 0").split()))
    a = e.find("axis")
    axis = np.array(
        [float(v) for v in (a.get("xyz", "1 0 0") if a is not None else "1 0 0").split()]
    )
    limit = e.find("limit")
    lower = float(limit.get("lower", "0")) if limit is not None else 0.0
    upper = float(limit.get("upper", "0")) if limit is not None else 0.0
    effort = float(limit.get("effort", "0")) if limit is not None else 0.0
    m = e.find("mimic")
    mimic = (
        (m.get("joint", ""), float(m.get("multiplier", "1")), float(m.get("offset", "0")))
        if m is not None
        else None
    )
    parent, child = e.find("parent"), e.find("child")
    return _UrdfJoint(
        name=e.get("name", ""),
        kind=e.get("type", "fixed"),
        parent=parent.get("link", "") if parent is not None else "",
        child=child.get("link", "") if child is not None else "",
        origin=origin,
        axis=axis / max(float(np.linalg.norm(axis)), 1e-12),
        lower=lower,
        upper=upper,
        effort=effort,
        mimic=mimic,
    )


def _joint(j: _UrdfJoint) -> str:
    """Return the MJCF ``<joint>`` of a movable URDF joint."""
    kind = "slide" if j.kind == "prismatic" else "hinge"
    limits = (
        f'limited="true" range="{fmt([j.lower, j.upper])}"'
        if j.kind != "continuous"
        else 'limited="false"'
    )
    axis = fmt(j.axis)
    return f'<joint name="{j.name}" type="{kind}" axis="{axis}" {limits} armature="{ARMATURE}"/>'


def _servo(j: _UrdfJoint, settings: SimSettings) -> str:
    """Return the position servo of a DOF's defining joint (gains from its effort limit)."""
    effort = j.effort if j.effort > 0.0 else settings.default_effort
    kp = effort / settings.servo_saturation
    ctrl = (
        f'ctrlrange="{fmt([j.lower, j.upper])}" ctrllimited="true"'
        if j.kind != "continuous"
        else ""
    )
    return (
        f'<position name="{j.name}" joint="{j.name}" kp="{kp!r}" '
        f'kv="{settings.servo_damping * kp!r}" '
        f'forcelimited="true" forcerange="{fmt([-effort, effort])}" {ctrl}/>'
    )


def _inertial(e: ET.Element | None) -> str:
    """Return the MJCF ``<inertial>`` of a URDF one; empty (inertia from geoms) without."""
    if e is None:
        return ""
    mass_e, inertia_e = e.find("mass"), e.find("inertia")
    mass = float(mass_e.get("value", "0")) if mass_e is not None else 0.0
    if mass <= 0.0 or inertia_e is None:
        return ""
    o = e.find("origin")
    pos = [float(v) for v in o.get("xyz", "0 0 0").split()] if o is not None else [0.0, 0.0, 0.0]
    rpy = [float(v) for v in o.get("rpy", "0 0 0").split()] if o is not None else [0.0, 0.0, 0.0]
    i = {k: float(inertia_e.get(k, "0")) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    if min(i["ixx"], i["iyy"], i["izz"]) <= 0.0:
        return ""
    tensor = np.array(
        [
            [i["ixx"], i["ixy"], i["ixz"]],
            [i["ixy"], i["iyy"], i["iyz"]],
            [i["ixz"], i["iyz"], i["izz"]],
        ]
    )
    r = rpy_matrix(*rpy)
    t = r @ tensor @ r.T  # MJCF's fullinertia is in the link frame's axes
    full = [t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2]]
    return f'<inertial pos="{fmt(pos)}" mass="{mass!r}" fullinertia="{fmt(full)}"/>'


def _geom(name: str, s: dict[str, Any], friction: str, assets: list[str]) -> str:
    """Return the MJCF ``<geom>`` of one shape of :meth:`Hand.link_shapes` (link frame)."""
    x_ls = np.asarray(s["origin"], dtype=np.float64)
    pose = f'pos="{fmt(x_ls[:3, 3])}" quat="{fmt(quat_from_matrix(x_ls[:3, :3]))}"'
    common = f'name="{name}" {HAND_BITS} {friction} group="1"'
    kind = s["kind"]
    if kind == "box":
        return f'<geom type="box" size="{fmt(0.5 * np.asarray(s["size"]))}" {pose} {common}/>'
    if kind == "sphere":
        return f'<geom type="sphere" size="{s["radius"]!r}" {pose} {common}/>'
    if kind == "cylinder":
        size = fmt([s["radius"], 0.5 * s["length"]])
        return f'<geom type="cylinder" size="{size}" {pose} {common}/>'
    if kind == "capsule":
        a = x_ls[:3, :3] @ np.asarray(s["a"]) + x_ls[:3, 3]
        b = x_ls[:3, :3] @ np.asarray(s["b"]) + x_ls[:3, 3]
        if float(np.linalg.norm(a - b)) < 1e-9:
            return f'<geom type="sphere" size="{s["radius"]!r}" pos="{fmt(a)}" {common}/>'
        return f'<geom type="capsule" size="{s["radius"]!r}" fromto="{fmt(np.r_[a, b])}" {common}/>'
    if kind == "convex":
        assets.append(mesh_asset(name, s["vertices"], s["faces"]))
        return f'<geom type="mesh" mesh="{name}" {pose} {common}/>'
    raise ValueError(f"unknown shape kind {kind!r}")  # the core's kinds are all handled above
