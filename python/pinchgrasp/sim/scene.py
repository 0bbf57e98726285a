"""The MJCF scene of one hand and one object, and the compiled model's index maps.

The scene is MJCF text generated here and compiled by
``mujoco.MjModel.from_xml_string``: the hand (:mod:`pinchgrasp.sim.hand_model`)
on a mocap body placed at the wrist pose ``X_WH``, and the object on a free
joint, its geoms the convex pieces of its mesh
(:mod:`pinchgrasp.sim.convex_pieces`). Gravity is off (DexGraspBench's
force-closure test); contacts use the elliptic friction cone with MuJoCo's
``implicitfast`` integrator. The text travels to worker processes, each of
which compiles its own model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pinchgrasp._core import Hand
from pinchgrasp.mesh import Mesh
from pinchgrasp.sim._frames import fmt, mesh_asset
from pinchgrasp.sim.convex_pieces import convex_pieces
from pinchgrasp.sim.hand_model import hand_mjcf
from pinchgrasp.sim.settings import ObjectSettings, SimSettings

__all__ = ["OBJECT_BODY", "Scene", "build_scene"]

#: Name of the object's body.
OBJECT_BODY = "pg_object"

#: Contact time constant in time steps (MuJoCo's ``solref``; 2 is the
#: stiffest it keeps stable). MuJoCo's default of 0.02 s lets the fingers sink
#: into a 100 g object (its contact stiffness scales with the mass it acts on)
#: until most of the squeeze is taken by penetration, not by the servos.
CONTACT_TIMECONST_STEPS = 2.0

#: Collision bits: object geoms touch hand geoms only.
OBJECT_BITS = 'contype="2" conaffinity="1"'


@dataclass(frozen=True)
class Scene:
    """An MJCF scene and the names a simulation looks up in its compiled model.

    Attributes
    ----------
    xml : str
        The MJCF text.
    hand_root : str
        The mocap body of the hand's root link (placed at ``X_WH``).
    dof_joints : tuple of str
        The joint each actuator drives, actuator order (``Hand.dof_names``).
    joints : tuple of str
        Every movable joint of the hand.
    mass : float
        The object's mass, kg.
    link_of_geom : dict of str to str
        Hand geom name -> URDF link name.
    """

    xml: str
    hand_root: str
    dof_joints: tuple[str, ...]
    joints: tuple[str, ...]
    mass: float
    link_of_geom: dict[str, str]


def build_scene(
    hand: Hand,
    mesh: Mesh,
    *,
    settings: SimSettings | None = None,
    obj: ObjectSettings | None = None,
    decompose: str = "auto",
) -> Scene:
    """Return the MJCF scene of `hand` and `mesh` (see :class:`Scene`).

    Parameters
    ----------
    hand : Hand
        The hand.
    mesh : Mesh
        The object, object frame ``O``, metres; its body frame is ``O``.
    settings : SimSettings, optional
        Time step and servo gains; defaults if None.
    obj : ObjectSettings, optional
        Mass and friction; defaults if None.
    decompose : {"auto", "hull", "coacd"}
        How the object becomes convex pieces (:func:`convex_pieces`).
    """
    settings = settings or SimSettings()
    obj = obj or ObjectSettings()
    model = hand_mjcf(hand, settings, obj)
    pieces = convex_pieces(mesh, decompose=decompose)
    volumes = [_hull_volume(v) for v, _ in pieces]
    total = sum(volumes)
    friction = (
        f'friction="{fmt([obj.sliding_friction, obj.torsional_friction, 0.0001])}" condim="4"'
    )
    assets, geoms = [], []
    for i, ((v, f), vol) in enumerate(zip(pieces, volumes)):
        assets.append(mesh_asset(f"pg_object_{i}", v, f))
        mass = obj.mass * vol / total if total > 0.0 else obj.mass / len(pieces)
        geoms.append(
            f'<geom name="pg_object_{i}" type="mesh" mesh="pg_object_{i}" mass="{mass!r}" '
            f"{OBJECT_BITS} {friction}/>"
        )
    root = model.body.split('"', 2)[1]
    timeconst = CONTACT_TIMECONST_STEPS * settings.timestep
    xml = (
        '<mujoco model="pinchgrasp_sim">'
        '<compiler angle="radian" boundmass="0.001" boundinertia="1e-9" inertiafromgeom="auto" '
        'balanceinertia="true"/>'
        f'<option timestep="{settings.timestep!r}" gravity="0 0 0" integrator="implicitfast" '
        'cone="elliptic" impratio="10"/>'
        f'<default><geom solref="{fmt([timeconst, 1.0])}"/></default>'
        f"<asset>{model.assets}{''.join(assets)}</asset>"
        "<worldbody>"
        f"{model.body}"
        f'<body name="{OBJECT_BODY}"><freejoint name="pg_object_joint"/>{"".join(geoms)}</body>'
        "</worldbody>"
        f"<equality>{model.equalities}</equality>"
        f"<actuator>{model.actuators}</actuator>"
        "</mujoco>"
    )
    return Scene(
        xml=xml,
        hand_root=root,
        dof_joints=tuple(model.dof_joints),
        joints=tuple(model.joints),
        mass=obj.mass,
        link_of_geom=model.link_of_geom,
    )


def _hull_volume(vertices: np.ndarray) -> float:
    """Volume of the convex hull of `vertices` (m^3); 0 for a degenerate one."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        return float(ConvexHull(vertices).volume)
    except (QhullError, ValueError):
        return 0.0
