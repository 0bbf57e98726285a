"""The outcome of simulating one grasp."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["DIRECTIONS", "GraspResult"]

#: The disturbance directions, in the order they are tried (world frame).
DIRECTIONS: tuple[str, ...] = ("+x", "-x", "+y", "-y", "+z", "-z")


@dataclass(frozen=True)
class GraspResult:
    """What happened to the object when one grasp was squeezed and disturbed.

    Attributes
    ----------
    held : bool
        True when the object stayed within the criteria in every direction.
    displacement : float
        Largest movement of the object's centre of mass from its initial
        position over the directions tried, metres (0 when not simulated).
    rotation : float
        Largest rotation of the object from its initial orientation, rad.
    failed : str or None
        The first direction that failed (``"+x"``, ``"-x"``, ..., world frame),
        ``"penetration"`` when the initial penetration was too deep, None when held.
    penetration : float
        Deepest hand-object penetration at the solved configuration, metres.
    contact_forces : dict of str to float
        Hand link -> total normal contact force on the object after the squeeze,
        before any disturbance, N.
    displacements, rotations : tuple of float
        Per direction of :data:`DIRECTIONS` (m, rad); NaN for directions not
        tried (after a failure).
    squeeze_depths : tuple of float
        How far the squeeze targets press each contact along its inward normal,
        metres (the core's :func:`pinchgrasp.sim.squeeze`).
    """

    held: bool
    displacement: float
    rotation: float
    failed: str | None
    penetration: float
    contact_forces: dict[str, float] = field(default_factory=dict)
    displacements: tuple[float, ...] = ()
    rotations: tuple[float, ...] = ()
    squeeze_depths: tuple[float, ...] = ()

    @property
    def total_force(self) -> float:
        """Sum of :attr:`contact_forces`, N."""
        return float(sum(self.contact_forces.values()))
