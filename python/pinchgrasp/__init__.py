"""Hand configurations for precision and pinch grasps.

After Borst, Fischer and Hirzinger, "Calculating hand configurations for
precision and pinch grasps" (IROS 2002). Given a :class:`Hand` (a URDF
kinematic tree plus a :class:`FingerSpec` per finger) and contact points with
outward normals in the world frame, :func:`solve` finds the wrist pose ``X_WH``
(world <- URDF root link) and every joint value realising the grasp, or
reports the best configuration found and why it fails.

Units: metres and radians throughout. Arrays are ``float64`` NumPy arrays.

Examples
--------
>>> import pinchgrasp
>>> hand = pinchgrasp.Hand.dlr_hand2()
>>> problem = pinchgrasp.generate_problem(hand, ["thumb", "index"], seed=0)
>>> sol = pinchgrasp.solve(hand, problem["points"], problem["normals"],
...                        fingers=problem["fingers"])
>>> sol.feasible
True
"""

# First: on a CPU the extension is not built for, an ImportError, not a crash.
from pinchgrasp import _cpu  # noqa: F401  (checks the CPU when imported)
from pinchgrasp._core import (
    BatchResult,
    CancelledError,
    Collision,
    CollisionMesh,
    ContactReport,
    FingerSpec,
    FingerSpecError,
    Hand,
    HandFileError,
    HandTreeError,
    InternalError,
    JointLimitsError,
    JointValueError,
    MeshError,
    MimicError,
    MissingDependencyError,
    NonFiniteError,
    NormalError,
    OptionError,
    PinchGraspError,
    RepeatedFingerError,
    ShapeError,
    SidecarError,
    Solution,
    SolveOptions,
    TransformError,
    UnknownNameError,
    UrdfError,
    __version__,
    first_start,
    generate_problem,
    solve,
    solve_batch,
)
from pinchgrasp.dataset import DatasetReport, build_dataset, read_dataset
from pinchgrasp.mesh import Mesh

__all__ = [
    "BatchResult",
    "CancelledError",
    "Collision",
    "CollisionMesh",
    "ContactReport",
    "DatasetReport",
    "FingerSpec",
    "FingerSpecError",
    "Hand",
    "HandFileError",
    "HandTreeError",
    "InternalError",
    "MissingDependencyError",
    "JointLimitsError",
    "JointValueError",
    "Mesh",
    "MeshError",
    "MimicError",
    "NonFiniteError",
    "NormalError",
    "OptionError",
    "PinchGraspError",
    "RepeatedFingerError",
    "ShapeError",
    "SidecarError",
    "Solution",
    "SolveOptions",
    "TransformError",
    "UnknownNameError",
    "UrdfError",
    "__version__",
    "build_dataset",
    "first_start",
    "generate_problem",
    "read_dataset",
    "solve",
    "solve_batch",
]
