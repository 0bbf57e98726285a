"""What a simulated grasp test assumes (object, contacts, servos, schedule) and what counts as held.

Every default follows DexGraspBench (Chen et al., the MuJoCo benchmark of BODex,
ICRA 2025) where it has one: a 100 g object, friction 0.6 sliding and 0.02
torsional, gravity off and a disturbing force of 10 m/s^2 times the object's mass
along +x, -x, +y, -y, +z, -z in turn for 2 s each, held when the object moves
less than 5 cm and turns less than 15 degrees in every direction, and an initial
penetration deeper than 1 cm a failure. See docs/simulation.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pinchgrasp._core import OptionError

__all__ = ["Criteria", "ObjectSettings", "SimSettings"]


@dataclass(frozen=True)
class Criteria:
    """When a grasp counts as held.

    Parameters
    ----------
    max_displacement : float
        Largest accepted movement of the object's centre of mass from its initial
        position, metres, in every disturbance direction.
    max_rotation : float
        Largest accepted rotation of the object from its initial orientation, rad.
    max_penetration : float
        Deepest accepted hand-object penetration at the solved configuration,
        metres; a deeper one fails the grasp before it is simulated.
    """

    max_displacement: float = 0.05
    max_rotation: float = math.radians(15.0)
    max_penetration: float = 0.01

    def __post_init__(self) -> None:
        _positive(self, ("max_displacement", "max_rotation", "max_penetration"))


@dataclass(frozen=True)
class ObjectSettings:
    """The object's physical properties.

    Parameters
    ----------
    mass : float
        Mass, kg; the inertia is that of the solid of uniform density.
    sliding_friction : float
        Coulomb coefficient between object and hand (MuJoCo takes the larger of
        the two geoms'; both get this value).
    torsional_friction : float
        Torsional friction coefficient, metres (MuJoCo ``condim=4``).
    """

    mass: float = 0.1
    sliding_friction: float = 0.6
    torsional_friction: float = 0.02

    def __post_init__(self) -> None:
        _positive(self, ("mass", "sliding_friction"))
        if not (math.isfinite(self.torsional_friction) and self.torsional_friction >= 0.0):
            raise OptionError(
                f"torsional_friction must be finite and >= 0, got {self.torsional_friction}"
            )


@dataclass(frozen=True)
class SimSettings:
    """The test schedule, the servos and the squeeze.

    Parameters
    ----------
    squeeze_depth : float
        How far each contact's finger point is pressed along the inward normal
        for the squeeze targets, metres (computed by the core from the finger
        Jacobians, :func:`pinchgrasp.sim.squeeze`).
    force_acceleration : float
        The disturbing force is this times the object's mass, N per kg (m/s^2).
    timestep : float
        MuJoCo time step, seconds; 4 ms as DexGraspBench's (its 2 s per
        direction are 500 steps).
    close_time : float
        Time over which the joint targets ramp from the solved to the squeeze
        configuration, seconds (then as long again to settle).
    disturb_time : float
        Time each disturbing force is applied, seconds.
    servo_saturation : float
        Joint error (rad or m) at which a position servo reaches its joint's URDF
        effort limit: ``kp = effort / servo_saturation``; the servo force is
        clipped at the effort. A joint without an effort limit gets
        ``default_effort``.
    servo_damping : float
        Servo damping as a time constant, seconds: ``kv = servo_damping * kp``.
    default_effort : float
        Effort limit (N m or N) of joints whose URDF gives none (or 0).
    """

    squeeze_depth: float = 0.003
    force_acceleration: float = 10.0
    timestep: float = 0.004
    close_time: float = 0.1
    disturb_time: float = 2.0
    servo_saturation: float = 0.1
    servo_damping: float = 0.02
    default_effort: float = 1.0

    def __post_init__(self) -> None:
        _positive(
            self,
            (
                "force_acceleration",
                "timestep",
                "close_time",
                "disturb_time",
                "servo_saturation",
                "servo_damping",
                "default_effort",
            ),
        )
        if not (math.isfinite(self.squeeze_depth) and self.squeeze_depth >= 0.0):
            raise OptionError(f"squeeze_depth must be finite and >= 0, got {self.squeeze_depth}")


def _positive(obj: object, names: tuple[str, ...]) -> None:
    """Raise OptionError unless each named field of `obj` is finite and > 0."""
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
            raise OptionError(f"{type(obj).__name__}.{name} must be finite and > 0, got {value!r}")
