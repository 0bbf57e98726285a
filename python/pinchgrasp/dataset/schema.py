"""The row schema of a grasp dataset: one row per verified grasp.

Frames: ``O`` the object (mesh) frame, which is also the solve's world frame ``W``; ``H``
the hand (URDF root link). Units: metres and radians (prismatic joints in metres).

Columns
-------
object : string
    The object's name.
chunk : int32
    The work unit's chunk index within the object.
candidate : int32
    Index of the contact set within its chunk (chunk contact sets are ranked best first).
seed : int64
    The solve seed: ``pinchgrasp.solve(hand, points, normals, fingers=fingers,
    grasp=grasp, seed=seed, options=...)`` gives this row's configuration again.
fingers, grasp : list<string>
    Finger and grasp type (``"pinch"`` or ``"precision"``) of each contact.
points, normals : list<fixed_size_list<double, 3>>
    Contact points (m) and outward unit normals, object frame, one per contact.
contact_quality : double
    Ferrari-Canny epsilon of the contact set (0 when not force closure).
wrist : fixed_size_list<double, 16>
    ``X_OH``, the hand root in the object frame, (4, 4) row-major, metres.
wrist_quaternion : fixed_size_list<double, 4>
    Its rotation as the unit quaternion ``(x, y, z, w)``, ``w >= 0`` (as in the JSON
    results).
joints : struct<joint name: double>
    Every movable joint of the hand (mimic joints included), rad or m.
slides : list<double>
    Per contact: distance along the distal segment to the contact (m); null for
    precision contacts.
position_error : list<double>
    Per contact: distance of the offset contact from the segment or tip centre (m).
axis_dot, pad_dot : list<double>
    Per contact: ``axis . n`` and ``pad . n`` (the verification figures).
max_position_error : double
    Largest of ``position_error`` (m).
iterations, restarts : int32
    Levenberg-Marquardt iterations over all starts; starts after the first.
min_joint_margin, mean_joint_margin : double
    Normalised joint margins in [0, 0.5].
max_normal_force : list<double>
    Per contact: the largest normal force the finger can press within its effort limits
    (N; inf when no effort limit resists).
collision_free : bool
    True: checked, the hand collides neither with the object nor with itself (every kept
    row); null when the dataset does not check collisions.
held : bool
    ``--simulate`` only: the grasp held the object in MuJoCo (:mod:`pinchgrasp.sim`,
    DexGraspBench's criteria); the next three columns are its figures.
displacement, rotation : double
    Largest movement (m) and rotation (rad) of the object over the disturbances.
failed_direction : string
    The first disturbance direction that failed (``"+x"``, ..., ``"penetration"``); null
    when held.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

__all__ = ["grasp_schema"]


#: The columns ``dataset --simulate`` adds (:mod:`pinchgrasp.sim`).
SIMULATION_COLUMNS = ("held", "displacement", "rotation", "failed_direction")


def grasp_schema(joint_names: Sequence[str], simulated: bool = False) -> Any:
    """Return the Arrow schema of a dataset for a hand with these joints.

    Parameters
    ----------
    joint_names : sequence of str
        The hand's movable joints, in ``Hand.joint_names`` order.
    simulated : bool
        Add the columns of :data:`SIMULATION_COLUMNS`.

    Returns
    -------
    pyarrow.Schema
    """
    import pyarrow as pa

    f64 = pa.float64()
    vec3 = pa.list_(f64, 3)
    return pa.schema(
        [
            ("object", pa.string()),
            ("chunk", pa.int32()),
            ("candidate", pa.int32()),
            ("seed", pa.int64()),
            ("fingers", pa.list_(pa.string())),
            ("grasp", pa.list_(pa.string())),
            ("points", pa.list_(vec3)),
            ("normals", pa.list_(vec3)),
            ("contact_quality", f64),
            ("wrist", pa.list_(f64, 16)),
            ("wrist_quaternion", pa.list_(f64, 4)),
            ("joints", pa.struct([(name, f64) for name in joint_names])),
            ("slides", pa.list_(f64)),
            ("position_error", pa.list_(f64)),
            ("axis_dot", pa.list_(f64)),
            ("pad_dot", pa.list_(f64)),
            ("max_position_error", f64),
            ("iterations", pa.int32()),
            ("restarts", pa.int32()),
            ("min_joint_margin", f64),
            ("mean_joint_margin", f64),
            ("max_normal_force", pa.list_(f64)),
            ("collision_free", pa.bool_()),
        ]
        + (
            [
                ("held", pa.bool_()),
                ("displacement", f64),
                ("rotation", f64),
                ("failed_direction", pa.string()),
            ]
            if simulated
            else []
        )
    )
