"""Type stubs of the Rust extension ``pinchgrasp._core`` (private; use ``pinchgrasp``).

Units: metres and radians. Frames: ``W`` world, ``H`` hand (the URDF root link),
``L`` a link. ``X_AB`` is the pose of frame ``B`` in frame ``A`` as a (4, 4)
homogeneous ``float64`` matrix.
"""

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Final, Literal, Protocol, final

import numpy as np
from numpy.typing import ArrayLike, NDArray
from typing_extensions import Self, TypeAlias

__all__ = [
    "BatchResult",
    "Collision",
    "CollisionMesh",
    "MeshError",
    "ContactReport",
    "FingerSpec",
    "FingerSpecError",
    "Hand",
    "HandFileError",
    "CancelledError",
    "JointValueError",
    "TransformError",
    "HandTreeError",
    "InternalError",
    "JointLimitsError",
    "MimicError",
    "MissingDependencyError",
    "NonFiniteError",
    "NormalError",
    "OptionError",
    "PinchGraspError",
    "RepeatedFingerError",
    "ShapeError",
    "SidecarError",
    "Solution",
    "SolveOptions",
    "UnknownNameError",
    "UrdfError",
    "__version__",
    "DEFAULT_CONTACT_RADIUS",
    "DEFAULT_EDGES",
    "DEFAULT_MIN_SEPARATION",
    "MAX_CONTACTS",
    "MIN_CONTACTS",
    "OPPOSITION_ANGLE",
    "OVERSAMPLE",
    "WRENCH_DIM",
    "check_rigid_transform",
    "first_start",
    "generate_problem",
    "solve_batch",
    "solve",
    "squeeze",
    "contact_sets",
    "surface_reference",
    "contact_wrenches",
    "ferrari_canny",
    "hull_epsilon",
    "read_mesh",
]

__version__: Final[str]

# The constants of ``grasp_core::planning`` (metres and radians).
MIN_CONTACTS: Final[int]
MAX_CONTACTS: Final[int]
OVERSAMPLE: Final[int]
DEFAULT_MIN_SEPARATION: Final[float]
OPPOSITION_ANGLE: Final[float]
DEFAULT_EDGES: Final[int]
DEFAULT_CONTACT_RADIUS: Final[float]
WRENCH_DIM: Final[int]

_Vec3 = tuple[float, float, float]
_StrPath: TypeAlias = str | os.PathLike[str]
_Grasp: TypeAlias = str | Sequence[str]

class _HasCollisionMesh(Protocol):
    """Anything with a ``core`` collision mesh (``pinchgrasp.Mesh``)."""

    @property
    def core(self) -> CollisionMesh: ...

_Obstacle: TypeAlias = (
    "CollisionMesh | _HasCollisionMesh | tuple[CollisionMesh | _HasCollisionMesh, ArrayLike]"
)

class PinchGraspError(ValueError):
    """Base class of every pinchgrasp error (a subclass of ValueError)."""

class UrdfError(PinchGraspError):
    """The URDF text is not well-formed XML or not a <robot>."""

class HandTreeError(PinchGraspError):
    """The URDF's links and joints do not form a tree (missing link, cycle, ...)."""

class JointLimitsError(PinchGraspError):
    """A joint's limits are unusable (lower > upper, or not finite)."""

class MimicError(PinchGraspError):
    """A <mimic> element names a joint that does not exist or cannot be followed."""

class FingerSpecError(PinchGraspError):
    """A finger specification is unusable (missing link, zero-length segment, ...)."""

class SidecarError(PinchGraspError):
    """A hand sidecar (TOML finger specs) is malformed or could not be found."""

class ShapeError(PinchGraspError):
    """An input array or list has the wrong shape or length."""

class NonFiniteError(PinchGraspError):
    """A NaN or infinite number where a finite one is needed."""

class NormalError(PinchGraspError):
    """A contact normal that is not a unit vector."""

class MeshError(PinchGraspError):
    """A triangle mesh that cannot be used (no triangle, bad index, unreadable file)."""

class UnknownNameError(PinchGraspError):
    """A finger, joint, link, grasp type or hand name that is not known."""

class RepeatedFingerError(PinchGraspError):
    """One finger named for more than one contact."""

class OptionError(PinchGraspError):
    """An invalid option or argument value (bad tolerance, non-rigid transform, ...)."""

class HandFileError(PinchGraspError):
    """A hand file (URDF or sidecar) could not be read."""

class TransformError(PinchGraspError):
    """A (4, 4) matrix that is not a rigid transform (last row, orthonormal rotation, det +1)."""

class JointValueError(PinchGraspError):
    """Joint values that contradict each other through a mimic coupling."""

class CancelledError(PinchGraspError):
    """The batch was cancelled (Ctrl-C) before this problem started."""

class MissingDependencyError(PinchGraspError):
    """An optional package that this feature needs is not installed; the message names the extra."""

class InternalError(PinchGraspError):
    """A bug in pinchgrasp (a caught Rust panic); please report it."""

@final
class FingerSpec:
    """Contact geometry of one finger, in the frame of its distal link.

    Parameters
    ----------
    name : str
        Unique finger name.
    link : str
        URDF link the segment is fixed to (the finger's distal link).
    segment : tuple of two 3-tuples of float
        Start and end of the distal segment, link frame, metres. The end is the
        centre of the fingertip sphere.
    pad : 3-tuple of float
        Palmar direction, link frame; only its part perpendicular to the segment
        is used.
    radius : float
        Fingertip sphere and distal cylinder radius, metres.
    """

    def __new__(
        cls,
        name: str,
        link: str,
        segment: tuple[Sequence[float], Sequence[float]],
        pad: Sequence[float],
        radius: float,
    ) -> Self: ...
    @property
    def name(self) -> str:
        """Unique finger name."""
    @property
    def link(self) -> str:
        """Name of the distal URDF link."""
    @property
    def segment(self) -> tuple[_Vec3, _Vec3]:
        """``(start, end)`` of the distal segment, link frame, metres."""
    @property
    def pad(self) -> _Vec3:
        """Palmar direction, link frame."""
    @property
    def radius(self) -> float:
        """Fingertip radius, metres."""
    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle by the constructor arguments."""
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class Hand:
    """A robot hand: a URDF kinematic tree plus a :class:`FingerSpec` per finger.

    The hand frame ``H`` is the frame of the URDF root link. Joint values are in
    radians (revolute, continuous) or metres (prismatic). Immutable and safe to
    share between threads.
    """

    @staticmethod
    def from_urdf(
        path: _StrPath,
        fingers: Sequence[FingerSpec] | None = None,
        *,
        sidecar: _StrPath | None = None,
        tips: Sequence[str] | None = None,
    ) -> Hand:
        """Load a hand from a URDF file.

        Parameters
        ----------
        path : str or os.PathLike
            The URDF file.
        fingers : sequence of FingerSpec, optional
            The finger specs. If None, they are read from `sidecar`, or else
            from ``<urdf stem>.hand.toml`` beside the URDF, or else inferred
            from the kinematic tree and the collision geometry (see
            docs/hands.md; ``hand.finger_specs`` shows them).
        sidecar : str or os.PathLike, optional
            A sidecar TOML file giving the finger specs.
        tips : sequence of str, optional
            Names of the fingertip links, one per finger: the specs are
            inferred for exactly these fingers. Not with `fingers` or
            `sidecar` (OptionError).

        Raises
        ------
        HandFileError, UrdfError, HandTreeError, JointLimitsError, MimicError,
        FingerSpecError, SidecarError
        """
    @staticmethod
    def from_mjcf(
        path: _StrPath,
        fingers: Sequence[FingerSpec] | None = None,
        *,
        tips: Sequence[str] | None = None,
    ) -> Hand:
        """Load a hand from an MJCF file, compiled by MuJoCo (needs the ``mjcf`` extra).

        The compiled model is written as URDF (bodies as links in their body frames, hinge
        and slide joints, collision geoms, linear joint equalities as mimic couplings) to a
        cache folder; see :mod:`pinchgrasp.mjcf`. The hand frame is the root body's frame.

        Parameters
        ----------
        path : str or os.PathLike
            The MJCF file.
        fingers : sequence of FingerSpec, optional
            Finger specs on body names; inferred from the model when None.
        tips : sequence of str, optional
            Tip body names to infer the fingers from (not with `fingers`).

        Raises
        ------
        pinchgrasp.mjcf.MjcfError
            mujoco is missing, or the model holds what cannot be expressed (ball joints,
            nonlinear joint couplings).

        Warns
        -----
        pinchgrasp.mjcf.MjcfCouplingWarning
            For each coupling not enforced (tendons), saying what was done.
        """
    @staticmethod
    def from_sidecar(path: _StrPath, *, urdf: _StrPath | None = None) -> Hand:
        """Load a hand from a sidecar TOML; the URDF is `urdf`, else the sidecar's ``urdf`` key."""
    @staticmethod
    def from_urdf_string(text: str, fingers: Sequence[FingerSpec]) -> Hand:
        """Build a hand from URDF text and finger specs."""
    @staticmethod
    def dlr_hand2() -> Hand:
        """Return the built-in DLR Hand II (4 fingers, 16 joints of which 4 mimic, 12 DOF)."""
    @staticmethod
    def builtin(name: str) -> Hand:
        """Return a built-in hand by name; raise UnknownNameError for other names."""
    @staticmethod
    def builtin_names() -> list[str]:
        """Names accepted by :meth:`Hand.builtin`."""
    @property
    def name(self) -> str:
        """The robot name from the URDF."""
    @property
    def finger_names(self) -> list[str]:
        """Finger names, in spec order."""
    @property
    def joint_names(self) -> list[str]:
        """Every movable joint (mimic joints included), topological order."""
    @property
    def dof_names(self) -> list[str]:
        """The independent degrees of freedom (names of their defining joints)."""
    @property
    def n_dofs(self) -> int:
        """Number of independent degrees of freedom."""
    @property
    def finger_specs(self) -> list[FingerSpec]:
        """The finger specs, in order."""
    @property
    def urdf_path(self) -> str | None:
        """The URDF file the hand was read from; None for built-in hands and URDF text."""
    def link_shapes(self) -> list[dict[str, Any]]:
        """Return the hand's collision shapes, one dict per shape.

        Keys: ``"link"`` (URDF link name), ``"kind"`` (``"box"``, ``"cylinder"``,
        ``"sphere"``, ``"capsule"`` or ``"convex"``), ``"origin"`` ((4, 4) pose
        X_LS of the shape in the link frame), ``"fallback"`` (True for capsules
        substituted for missing geometry), and per kind ``"size"`` (full box
        sizes, m), ``"radius"`` and ``"length"`` (m; cylinders along their z),
        ``"a"``/``"b"`` (capsule ends, shape frame, m), ``"vertices"`` ((V, 3),
        m) and ``"faces"`` ((F, 3)) for convex hulls of URDF meshes.
        """
    @property
    def collision_notes(self) -> list[str]:
        """Notes on substituted geometry (unreadable meshes, fallback capsules)."""
    @property
    def urdf_text(self) -> str:
        """The URDF text the hand was built from (also for built-in hands)."""
    @property
    def joint_limits(self) -> dict[str, tuple[float, float]]:
        """Joint name -> (lower, upper) in rad or m; +-inf for continuous joints."""
    def mid_configuration(self) -> NDArray[np.float64]:
        """Return the middle of every DOF's range (0 if unbounded), rad or m, shape (n_dofs,)."""
    def link_poses(
        self, joints: Mapping[str, float] | None = None
    ) -> dict[str, NDArray[np.float64]]:
        """Return every link's pose ``X_HL`` in the hand (URDF root) frame.

        Parameters
        ----------
        joints : mapping of str to float, optional
            Joint or DOF name -> value (rad or m). A mimic joint's value sets its
            source DOF through the coupling. Joints not given are at mid range.

        Returns
        -------
        dict of str to ndarray
            Link name -> (4, 4) float64 homogeneous matrix.
        """
    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle by value: a built-in hand by its name, another by its URDF text.

        The finger specs and the file the hand was read from go with the text; the
        unpickled hand is read from that file again while it holds the same text.
        """

@final
class SolveOptions:
    """Settings of the penalty Levenberg-Marquardt solve and its verification.

    Every argument is keyword-only; None (the default) takes the core's default,
    so ``repr(SolveOptions())`` lists the defaults.

    Parameters
    ----------
    position_tolerance : float
        Largest accepted contact position error, metres.
    orientation_tolerance : float
        Pinch: largest accepted ``|axis . n|``.
    precision_max_axis_dot : float
        Precision: largest accepted ``axis . n``.
    pad_max_dot : float
        Pinch: ``pad . n`` must be below this, in (-1, 1].
    direction_margin : float
        Margin that the pad and axis penalties aim inside their bounds.
    precheck_reach : bool
        Before solving, look for a proof that the contacts are out of reach (two
        contacts further apart than their fingers can span); if found, return at
        once with ``termination == "unreachable"`` and the proof in ``reason``.
    max_restarts : int
        Restarts after the first start.
    max_iterations : int
        LM iterations per start.
    abandon_error : float
        A start is abandoned when, after its first stage, a contact is further
        than this many position tolerances away.
    stage_iterations : int
        LM iterations per penalty stage, at most: the first stage also ends
        once two accepted steps in a row each lower its cost by under 1 %.
    max_stages : int
        Penalty stages per start.
    penalty_initial, penalty_growth : float
        Initial equality-penalty weight and its growth per stage.
    sharpness_initial, sharpness_growth : float
        Initial bound-penalty sharpness and its growth per stage (defaults 15
        and 3).
    exponent_cap : float
        Cap on a bound penalty's exponent.
    lambda_initial : float
        Initial LM damping, relative to the diagonal (and its floor when a
        penalty stage begins). Default 0.3.
    time_budget : float or None
        Wall-clock budget in seconds; None for none. A budget makes the result
        depend on machine speed.
    objective : str or mapping, optional
        Secondary objective optimised once the constraints hold, the constraints
        staying verified: ``"joint_margin"`` (keep every joint away from its
        limits, paper section 4), ``"force"`` (maximise the force each finger can
        press along its contact normal within the URDF effort limits), ``"none"``,
        or weights ``{"joint_margin": w, "force": w}``.
    refine_iterations : int
        Iterations of that refinement (sequential quadratic programming on the
        solution space; each costs about 2n residual evaluations for n unknowns).
    objective_starts : int
        With an objective: verified starts refined before the one with the best
        objective value is returned (the solution space can hold several local
        optima). The second start is the solver's own heuristic when ``initial``
        was given, then random restarts. Default 1: the local optimum of the
        first verified start.

    Raises
    ------
    OptionError
        For an invalid value.
    """

    def __new__(
        cls,
        *,
        position_tolerance: float | None = None,
        orientation_tolerance: float | None = None,
        precision_max_axis_dot: float | None = None,
        pad_max_dot: float | None = None,
        direction_margin: float | None = None,
        precheck_reach: bool | None = None,
        max_restarts: int | None = None,
        max_iterations: int | None = None,
        abandon_error: float | None = None,
        stage_iterations: int | None = None,
        max_stages: int | None = None,
        penalty_initial: float | None = None,
        penalty_growth: float | None = None,
        sharpness_initial: float | None = None,
        sharpness_growth: float | None = None,
        exponent_cap: float | None = None,
        lambda_initial: float | None = None,
        time_budget: float | None = None,
        objective: str | Mapping[str, float] | None = None,
        refine_iterations: int | None = None,
        objective_starts: int | None = None,
    ) -> Self: ...
    @property
    def objective(self) -> dict[str, float]:
        """Weights of the secondary objectives: ``{"joint_margin": w, "force": w}``."""
    @property
    def refine_iterations(self) -> int:
        """Iterations of the objective refinement."""
    @property
    def objective_starts(self) -> int:
        """Verified starts refined before the best objective is returned."""
    @property
    def position_tolerance(self) -> float:
        """Largest accepted contact position error, metres."""
    @property
    def orientation_tolerance(self) -> float:
        """Pinch: largest accepted ``|axis . n|``."""
    @property
    def precision_max_axis_dot(self) -> float:
        """Precision: largest accepted ``axis . n``."""
    @property
    def pad_max_dot(self) -> float:
        """Pinch: ``pad . n`` must be below this."""
    @property
    def direction_margin(self) -> float:
        """Margin the direction penalties aim inside their bounds."""
    @property
    def precheck_reach(self) -> bool:
        """Look for a proof that the contacts are out of reach before solving."""
    @property
    def max_restarts(self) -> int:
        """Restarts after the first start."""
    @property
    def max_iterations(self) -> int:
        """LM iterations per start."""
    @property
    def abandon_error(self) -> float:
        """Abandon a start past this many position tolerances after its first stage."""
    @property
    def stage_iterations(self) -> int:
        """LM iterations per penalty stage."""
    @property
    def max_stages(self) -> int:
        """Penalty stages per start."""
    @property
    def penalty_initial(self) -> float:
        """Initial equality-penalty weight."""
    @property
    def penalty_growth(self) -> float:
        """Growth of the equality-penalty weight per stage."""
    @property
    def sharpness_initial(self) -> float:
        """Initial bound-penalty sharpness."""
    @property
    def sharpness_growth(self) -> float:
        """Growth of the bound-penalty sharpness per stage."""
    @property
    def exponent_cap(self) -> float:
        """Cap on a bound penalty's exponent."""
    @property
    def lambda_initial(self) -> float:
        """Initial LM damping."""
    @property
    def time_budget(self) -> float | None:
        """Wall-clock budget in seconds, or None."""
    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle by every field: ``SolveOptions(**fields)`` rebuilds the options."""
    def __eq__(self, other: object, /) -> bool: ...
    def __ne__(self, other: object, /) -> bool: ...

@final
class ContactReport:
    """The verification figures of one contact (configuration clamped into the limits)."""

    @property
    def finger(self) -> str:
        """Finger name."""
    @property
    def grasp(self) -> str:
        """``"pinch"`` or ``"precision"``."""
    @property
    def position_error(self) -> float:
        """Distance from the offset contact to the segment or tip-sphere centre, metres."""
    @property
    def axis_dot(self) -> float:
        """``axis . n``: distal segment direction against the contact normal."""
    @property
    def pad_dot(self) -> float:
        """``pad . n``; negative when the pad faces the object."""
    @property
    def slide(self) -> float | None:
        """Distance along the segment from its start to the contact (m); None for precision."""
    @property
    def position_ok(self) -> bool:
        """Position within tolerance."""
    @property
    def orientation_ok(self) -> bool:
        """Orientation condition holds."""
    @property
    def pad_ok(self) -> bool:
        """Pinch: the pad faces the object (always True for precision)."""
    @property
    def ok(self) -> bool:
        """Every condition holds."""
    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle by the fields of ``Solution.to_dict()["contacts"]``."""

@final
class Solution:
    """The result of a solve: verified, or the best configuration found and why it fails."""

    @property
    def feasible(self) -> bool:
        """True when every contact verifies and every joint is within its limits."""
    @property
    def wrist(self) -> NDArray[np.float64]:
        """Wrist pose ``X_WH`` (world <- URDF root link), (4, 4)."""
    @property
    def joints(self) -> dict[str, float]:
        """Joint name -> value (rad or m), every movable joint incl. mimic joints."""
    @property
    def dofs(self) -> NDArray[np.float64]:
        """DOF values (rad or m), shape (n_dofs,), in ``Hand.dof_names`` order."""
    @property
    def slides(self) -> dict[str, float]:
        """Finger name -> slide along its distal segment (m), pinch contacts only."""
    @property
    def contacts(self) -> list[ContactReport]:
        """One report per contact, input order."""
    @property
    def errors(self) -> NDArray[np.float64]:
        """Position error of every contact (m), shape (n,)."""
    @property
    def max_position_error(self) -> float:
        """Largest contact position error (m)."""
    @property
    def reason(self) -> str:
        """``"verified"``, or which contacts and joints fail and by how much."""
    @property
    def termination(self) -> str:
        """``"verified"``, ``"restarts_exhausted"``, ``"time_budget"`` or ``"unreachable"``."""
    @property
    def iterations(self) -> int:
        """Levenberg-Marquardt iterations over all starts."""
    @property
    def restarts(self) -> int:
        """Starts after the first one."""
    @property
    def penalty(self) -> float:
        """Final equality-penalty weight of the start that produced this answer."""
    @property
    def fingers(self) -> list[str]:
        """Finger name of each contact, input order."""
    @property
    def criteria(self) -> dict[str, Any]:
        """Joint margins and finger forces of the configuration.

        ``min_joint_margin``, ``mean_joint_margin`` (normalised, in [0, 0.5]) and
        ``max_normal_force`` (per contact, N; inf when no effort limit resists).
        """
    @property
    def wrist_box_violation(self) -> float:
        """Metres by which the wrist origin is outside ``wrist_box`` (0 inside or none)."""
    @property
    def approach_violation(self) -> float:
        """Radians by which the approach axis is outside its cone (0 inside or none)."""
    @property
    def collision_free(self) -> bool | None:
        """True when free of obstacle and self collisions; None without obstacles."""
    @property
    def collisions(self) -> list[Collision]:
        """The colliding links (empty when collision-free or unchecked)."""
    @property
    def limit_violations(self) -> list[tuple[str, float, float, float]]:
        """``(joint, value, lower, upper)`` of each joint outside its limits."""
    @staticmethod
    def from_dict(d: dict[str, Any]) -> Solution:
        """Rebuild the Solution a ``to_dict()`` came from (results read back from JSON)."""
    def to_dict(self) -> dict[str, Any]:
        """Return every field as a plain, JSON-serialisable dict."""
    def __reduce__(self) -> tuple[Any, ...]:
        """Pickle losslessly by :meth:`to_dict` (:meth:`from_dict` rebuilds it)."""

def solve(
    hand: Hand,
    points: ArrayLike,
    normals: ArrayLike,
    *,
    fingers: Sequence[str] | None = None,
    grasp: _Grasp = "pinch",
    seed: int = 0,
    initial: Solution | Mapping[str, Any] | None = None,
    fixed_wrist: ArrayLike | None = None,
    options: SolveOptions | None = None,
    wrist_box: tuple[ArrayLike, ArrayLike] | None = None,
    approach: tuple[ArrayLike, ArrayLike, float] | None = None,
    hold: Mapping[str, float] | None = None,
    rest: Mapping[str, float] | None = None,
    obstacles: Sequence[_Obstacle] | None = None,
    avoid_collisions: bool = False,
    self_collision: bool = True,
    collision_tolerance: float = 0.001,
    contact_region: float = 0.015,
    collision_depth: Literal["first", "deepest"] = "first",
) -> Solution:
    """Find a wrist pose and joint values realising a grasp.

    Parameters
    ----------
    hand : Hand
        The hand.
    points : array_like, shape (n, 3)
        Contact points on the object surface, world frame, metres.
    normals : array_like, shape (n, 3)
        Outward unit surface normals at the points, world frame.
    fingers : sequence of str, optional
        The finger of each contact. None only when n equals the number of
        fingers: then the hand's fingers, in order.
    grasp : str or sequence of str
        ``"pinch"`` (the pad lies on the surface) or ``"precision"`` (the
        fingertip touches it), for all contacts or one per contact.
    seed : int
        Seed of the restarts; the same inputs and seed give identical results.
    initial : Solution or mapping, optional
        A start: a previous Solution, or a mapping with optional keys
        ``"wrist"`` ((4, 4) ``X_WH``) and ``"joints"`` (joint name -> value).
    fixed_wrist : array_like, shape (4, 4), optional
        Hold the wrist at this ``X_WH`` (world <- URDF root link, translation
        in metres); only the finger joints move.
    options : SolveOptions, optional
        Solver settings; defaults if None.
    wrist_box : (lower, upper), each array_like of shape (3,), optional
        The wrist origin stays in this axis-aligned box (world frame, metres).
    approach : (hand_axis (3,), direction (3,), max_angle), optional
        ``hand_axis`` (hand frame, e.g. the palm normal) stays within ``max_angle``
        (rad) of the world ``direction``.
    hold : mapping, optional
        Joints held at these values (rad or m).
    rest : mapping, optional
        Posture (rad or m) of the joints that move no contact's finger (unused
        fingers); the joints not named stay at mid range. Without ``rest``,
        ``avoid_collisions`` holds all of them at zero clamped into their
        limits (straight fingers, out of the way).

    obstacles : sequence of Mesh or (Mesh, (4, 4) X_WO), optional
        Object meshes (object frame) placed in the world (identity if no pose
        is given). The answer is checked against them and, with
        ``self_collision``, against itself: see ``Solution.collisions``.
    avoid_collisions : bool
        Push the hand out of the obstacles (and, with ``self_collision``, its
        links apart) during the solve: penalty rows on surface points of the
        links closer than 1 mm to another link, or than 1 mm plus the mesh's
        distance-grid spacing (0.5 mm and up, about 1.7 mm for a 12 cm mug) to
        an obstacle, in the same Levenberg-Marquardt problem. A verified answer
        that still collides is repaired with them (at once, none deeper than
        12 mm, at most 10 repairs or 32 colliding starts; a repair pushed off
        its contacts goes on with them weighted ``penalty_growth`` times
        more and the bounds ``sharpness_growth`` times sharper); the least
        colliding answer is returned only when no collision-free one is
        found. Without ``initial``, the first start is then an open hand (it
        collides less than the mid-range one), and without ``rest`` the
        unused fingers are held at zero clamped into their limits (the
        URDF's reference pose: straight fingers) rather than at mid range.
        With two contacts, a
        start of the solver's own wrist (no ``initial`` wrist, ``fixed_wrist``,
        ``wrist_box`` or ``approach``) is first turned about the line through
        them to the best of 8 turns: the one whose deepest link origin is
        least deep in the obstacles.
    self_collision : bool
        Also test non-adjacent links against each other.
    collision_tolerance : float
        Penetration up to this depth (m) is contact, not collision.
    contact_region : float
        On a finger's distal link and the links fixed to it (a fingertip link),
        penetration within this distance (m) of its contact point is the
        intended contact, never a collision.
    collision_depth : {"first", "deepest"}
        The depth (m) ``Solution.collisions`` gives a link colliding with an
        obstacle. ``"first"``: that of the first penetration beyond the
        tolerance the check finds in each of the link's shapes, a lower bound
        of the deepest, at the cost of the verdict alone (on check-only YCB
        pinches, a median 0.6-0.8 of the deepest and a quarter to a third of
        them under half). ``"deepest"``: the deepest penetration (of the
        shapes' inner sample spheres, and parry's contact depth against each
        triangle); those check-only solves then took up to 6.6 times as long
        (DLR Hand II 4.0-6.6x). Which links collide, and the answer, are the
        same either way.

    Returns
    -------
    Solution
        Feasible or not; not finding a grasp is not an error.

    Raises
    ------
    ShapeError, NonFiniteError, NormalError, UnknownNameError,
    RepeatedFingerError, OptionError
        For invalid input.
    """

@final
class BatchResult:
    """The answers of a batch, in input order.

    ``result[i]`` is the Solution of problem i, or raises the error of its bad
    input; ``solutions[i]`` is None and ``errors[i]`` the exception then.
    """

    def __len__(self) -> int: ...
    def __getitem__(self, key: int, /) -> Solution: ...
    @property
    def solutions(self) -> list[Solution | None]:
        """One Solution per problem; None where the input was bad."""
    @property
    def errors(self) -> list[PinchGraspError | None]:
        """The exception of each bad input; None where the input was good."""
    @property
    def feasible(self) -> NDArray[np.bool_]:
        """Shape (B,): verified answers."""
    @property
    def wrists(self) -> NDArray[np.float64]:
        """Shape (B, 4, 4): wrist poses ``X_WH`` (world <- URDF root link), metres; NaN if bad."""
    @property
    def joints(self) -> NDArray[np.float64]:
        """Shape (B, n_joints): joint values (rad or m), ``joint_names`` order; NaN if bad."""
    @property
    def joint_names(self) -> list[str]:
        """Columns of ``joints``: every movable joint, mimic joints included."""

@final
class CollisionMesh:
    """A triangle mesh with a bounding-volume hierarchy, object frame, metres.

    Built by :attr:`pinchgrasp.Mesh.core`; use :class:`pinchgrasp.Mesh` instead.
    """

    def __new__(
        cls, vertices: NDArray[np.float64], faces: NDArray[np.int64], name: str = ...
    ) -> Self: ...
    @property
    def name(self) -> str:
        """The mesh's name."""
    @property
    def n_triangles(self) -> int:
        """Number of triangles."""
    @property
    def is_oriented(self) -> bool:
        """True when closed and consistently oriented (inside points recognised)."""
    def signed_distance(self, point: Sequence[float], pose: ArrayLike | None = None) -> float:
        """Return the signed distance (m) of a world point to the mesh at ``pose``.

        ``pose`` is X_WO, (4, 4), identity if None; negative inside when oriented.
        """

@final
class Collision:
    """One colliding link of a solution."""

    @property
    def link(self) -> str:
        """The colliding link (URDF name)."""
    @property
    def other(self) -> str:
        """What it collides with: an obstacle's name or another link's name."""
    @property
    def kind(self) -> str:
        """``"object"`` or ``"link"``."""
    @property
    def depth(self) -> float:
        """Penetration depth (m), above the collision tolerance.

        Against a link, the deepest contact of the two links' shapes; against an
        obstacle, as ``solve(collision_depth=...)`` asked: the first penetration
        the check found in each of the link's shapes (a lower bound of the
        deepest, the default) or the deepest.
        """
    @property
    def point(self) -> tuple[float, float, float]:
        """A witness point on the link, world frame (m)."""

def solve_batch(
    hand: Hand,
    points: ArrayLike | Sequence[ArrayLike],
    normals: ArrayLike | Sequence[ArrayLike],
    *,
    fingers: Sequence[str] | Sequence[Sequence[str]] | None = None,
    grasp: _Grasp | Sequence[Sequence[str]] = "pinch",
    seed: int = 0,
    threads: int | None = None,
    options: SolveOptions | None = None,
    fixed_wrist: ArrayLike | None = None,
    wrist_box: tuple[ArrayLike, ArrayLike] | None = None,
    approach: tuple[ArrayLike, ArrayLike, float] | None = None,
    hold: Mapping[str, float] | None = None,
    rest: Mapping[str, float] | None = None,
    progress: Callable[[int, int], object] | None = None,
    obstacles: Sequence[_Obstacle] | None = None,
    avoid_collisions: bool = False,
    self_collision: bool = True,
    collision_tolerance: float = 0.001,
    contact_region: float = 0.015,
    collision_depth: Literal["first", "deepest"] = "first",
) -> BatchResult:
    """Solve many grasp problems on all cores, with the GIL released.

    Parameters
    ----------
    hand : Hand
        The hand.
    points, normals : array_like, shape (B, n, 3), or a sequence of (n_i, 3)
        Contact points (metres) and outward unit normals, world frame, per problem.
    fingers : sequence of str, or one sequence per problem, optional
        Finger names of the contacts; None: all the hand's fingers, in order.
    grasp : str, sequence of str, or one sequence per problem
        ``"pinch"`` or ``"precision"``, for all contacts, per contact, or per problem.
    seed : int
        Problem i uses seed ``seed + i``: results are bit-identical whatever ``threads``.
    threads : int, optional
        Worker threads; None uses all cores.
    options : SolveOptions, optional
        Solver settings for every problem.
    fixed_wrist : array_like, shape (4, 4) or (B, 4, 4), optional
        Hold the wrist at this ``X_WH`` (world <- URDF root link, translation in
        metres): one pose for every problem, or one per problem. Only the finger
        joints move.
    wrist_box : (lower, upper), each array_like of shape (3,) or (B, 3), optional
        The wrist origin stays in this axis-aligned box (world frame, metres):
        one box for every problem, or one per problem (row i for problem i).
    approach : (hand_axis (3,), direction (3,), max_angle), optional
        In every problem, ``hand_axis`` (hand frame, e.g. the palm normal) stays
        within ``max_angle`` (rad) of the world ``direction``.
    hold : mapping, optional
        Joints held at these values (rad or m) in every problem.
    rest : mapping, optional
        Posture (rad or m) of the joints that move no contact's finger, in every
        problem; the others stay at mid range.
    progress : callable, optional
        Called as ``progress(done, total)`` about every 0.1 s while the batch
        runs, and once as ``progress(total, total)`` at its end; an exception
        it raises stops the batch and is raised.
    obstacles : sequence of Mesh or (Mesh, (4, 4) X_WO), optional
        Object meshes (object frame) placed in the world (identity if no pose
        is given). The answer is checked against them and, with
        ``self_collision``, against itself: see ``Solution.collisions``.
    avoid_collisions : bool
        As in ``solve``, in every problem: push the hand out of the obstacles
        (and, with ``self_collision``, its links apart) during the solve, repair
        verified answers that still collide (none deeper than 12 mm, at most
        10 repairs or 32 colliding starts), and return
        the least colliding answer only when no collision-free one is found;
        unused fingers straight unless ``rest`` is given; two-contact starts
        turned about the contact line away from the obstacles.
    self_collision : bool
        Also test non-adjacent links against each other.
    collision_tolerance : float
        Penetration up to this depth (m) is contact, not collision.
    contact_region : float
        On a finger's distal link and the links fixed to it (a fingertip link),
        penetration within this distance (m) of its contact point is the
        intended contact, never a collision.
    collision_depth : {"first", "deepest"}
        As in ``solve``: the depth (m) of a link colliding with an obstacle,
        the first penetration found in each of its shapes (a lower bound) or
        the deepest (dearer); the answers are the same either way.

    Returns
    -------
    BatchResult
        A bad problem reports its error in its own slot; the batch goes on.
        On Ctrl-C no further problem starts (within 0.1 s), and
        KeyboardInterrupt is raised once those running have ended. Problem i
        gives exactly the Solution of ``solve`` with the same constraints and
        seed ``seed + i``.

    Raises
    ------
    ShapeError
        For ``points``/``normals``/``fingers``/``grasp``, ``fixed_wrist`` or
        ``wrist_box`` of another shape, or with B other than the number of problems,
        and for an ``approach`` of another form.
    NonFiniteError
        For NaN or infinity in ``fixed_wrist``, ``wrist_box``, ``approach``,
        ``hold`` or ``rest``.
    TransformError
        For a ``fixed_wrist`` that is not a rigid transform.
    UnknownNameError
        For an unknown joint in ``hold`` or ``rest``.
    OptionError
        For invalid options: ``threads``, a box with lower > upper (its message
        names the problem), an approach with a zero axis or an angle outside
        [0, pi], a held or rest value outside its joint's limits.
    """

def generate_problem(
    hand: Hand,
    fingers: Sequence[str],
    grasp: _Grasp = "pinch",
    *,
    seed: int = 0,
    reachable: bool = True,
) -> dict[str, Any]:
    """Generate a seeded test problem with a known answer (reachable) or none (unreachable).

    Returns
    -------
    dict
        ``"points"`` and ``"normals"`` ((n, 3) float64, world frame, m),
        ``"fingers"`` (list of str), ``"grasp"`` (list of str); for reachable
        problems also ``"wrist"`` ((4, 4) ``X_WH``) and ``"joints"`` (joint name
        -> value, rad or m) of the configuration the contacts were read off.
    """

def check_rigid_transform(x: ArrayLike, name: str = "transform") -> None:
    """Check that `x` is a (4, 4) rigid transform (translation in metres).

    The rule every pose argument of the solver follows: finite, last row ``0 0 0 1``,
    an orthonormal rotation block with determinant +1 (within 1e-6).

    Raises
    ------
    ShapeError
        Not (4, 4).
    NonFiniteError
        NaN or infinite entries.
    TransformError
        Not a rigid transform.
    """

# Contact-set generation and grasp quality (grasp_core::planning) -----------------------

def surface_reference(vertices: ArrayLike, faces: ArrayLike) -> tuple[NDArray[np.float64], float]:
    """Check a mesh as :func:`contact_sets` does; return the quality's torque reference.

    Returns ``(centroid, radius)``: the area-weighted centroid (3,), object frame,
    metres, and the largest distance from it to a vertex, metres. The surface is kept
    for the calls that follow on the same mesh.
    """

def contact_sets(
    vertices: ArrayLike,
    faces: ArrayLike,
    n_contacts: int,
    count: int,
    *,
    seed: int = 0,
    friction: float = 0.5,
    samples: int = 2000,
    min_separation: float = 0.01,
    max_span: float | None = None,
    side_spacing: float | None = None,
    edges: int = 8,
    contact_radius: float = 0.005,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Candidate contact sets on a mesh, ranked by Ferrari-Canny epsilon.

    Returns ``(points, normals, quality)``: (K, n, 3) metres and outward unit
    normals, object frame, and (K,) epsilon, best first. Seeded; the answer
    does not depend on the number of threads.
    """

def contact_wrenches(
    points: ArrayLike,
    normals: ArrayLike,
    *,
    friction: float,
    center: ArrayLike,
    length: float,
    edges: int = 8,
    contact_radius: float = 0.005,
) -> NDArray[np.float64]:
    """Primitive wrenches (n * m, 6) of soft contacts with linearised friction cones."""

def hull_epsilon(wrenches: ArrayLike) -> float:
    """Distance from the origin to the boundary of the wrenches' convex hull (0 if outside)."""

def ferrari_canny(
    points: ArrayLike,
    normals: ArrayLike,
    *,
    friction: float,
    center: ArrayLike,
    length: float,
    edges: int = 8,
    contact_radius: float = 0.005,
) -> float:
    """Ferrari-Canny epsilon of one contact set (0 when not force closure)."""

def first_start(
    hand: Hand,
    points: ArrayLike,
    normals: ArrayLike,
    fingers: Sequence[str],
    *,
    grasp: str | Sequence[str] = "pinch",
) -> dict[str, Any]:
    """Return the first start :func:`solve` tries when given no start.

    The DOFs at mid range (DOFs with equal limits at their lower limit) and the
    wrist placed by the rigid fit of the hand at that configuration onto the
    contacts: the points (pinch: the middle of each distal segment; precision:
    the tip-sphere centre) and the directions (the pad, or halfway between pad
    and axis, against the inward normals). Without collision avoidance a solve
    starts here; with it an open hand goes first. Other solvers started here
    are compared from the same start as pinchgrasp.

    Parameters
    ----------
    hand : Hand
        The hand.
    points, normals : array_like, shape (n, 3)
        Contact points (m) and outward unit normals, world frame.
    fingers : sequence of str
        The finger of each contact.
    grasp : str or sequence of str
        ``"pinch"`` or ``"precision"``, for all contacts or one per contact.

    Returns
    -------
    dict
        ``"wrist"`` (ndarray (4, 4): ``X_WH``, world <- URDF root link, metres)
        and ``"joints"`` (joint name -> value, rad or m, mimic joints included).

    Raises
    ------
    ShapeError, NonFiniteError, NormalError, UnknownNameError, RepeatedFingerError
        For contacts the solver would reject.
    """

def squeeze(
    hand: Hand,
    wrist: ArrayLike,
    joints: Mapping[str, float],
    points: ArrayLike,
    normals: ArrayLike,
    fingers: Sequence[str],
    *,
    depth: float = 0.003,
) -> dict[str, Any]:
    """Return joint values that press each contact `depth` further into the object.

    Each contact's finger point (the offset contact ``p + r n`` on the distal
    segment, fixed to the distal link at ``joints``) is moved to
    ``p + r n - depth n``, the wrist held at ``wrist``, by damped Gauss-Newton
    on the finger Jacobians with every DOF kept within its limits: the targets
    of a position-controlled hand that squeezes the grasp.

    Parameters
    ----------
    hand : Hand
        The hand.
    wrist : array_like, shape (4, 4)
        Wrist pose ``X_WH`` (world <- URDF root link), metres.
    joints : mapping of str to float
        The solved joint values (rad or m), e.g. ``Solution.joints``; joints not
        given are at mid range.
    points, normals : array_like, shape (n, 3)
        Contact points (m) and outward unit normals, world frame.
    fingers : sequence of str
        The finger of each contact.
    depth : float
        Press depth along each inward normal, metres, >= 0.

    Returns
    -------
    dict
        ``"joints"`` (joint name -> value, rad or m, mimic joints included),
        ``"dofs"`` ((n_dofs,) float64), ``"depths"`` ((n,) float64: how far
        each finger point moved along the inward normal, m; less than `depth`
        where a limit stops it) and ``"max_error"`` (largest distance of a finger
        point from its target, m).

    Raises
    ------
    ShapeError, NonFiniteError, NormalError, UnknownNameError,
    RepeatedFingerError, TransformError, OptionError
        For invalid input.
    """

def read_mesh(
    path: str | os.PathLike[str], scale: float = 1.0
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Read an STL, OBJ or PLY file in the core: (V, 3) vertices (m, scaled), (F, 3) faces."""
