"""Physical validation of grasps in MuJoCo: does a grasp hold the object.

Install with ``pip install pinchgrasp[sim]`` (MuJoCo, and CoACD for the convex
pieces of non-convex objects). :func:`validate` builds a MuJoCo model of the
hand (from the same URDF, limits, mimic couplings and collision shapes the
solver uses) and the object, squeezes each grasp with position servos and
pushes the object along the six axis directions in turn, as DexGraspBench does;
:class:`GraspResult` says whether it held, how far the object moved and turned,
the first direction that failed and the contact forces. See docs/simulation.md.

Examples
--------
>>> import pinchgrasp as pg
>>> from pinchgrasp import sim  # doctest: +SKIP
>>> results = sim.validate(hand, mesh, solutions, object_pose=X_WO)  # doctest: +SKIP
>>> [r.held for r in results]  # doctest: +SKIP
"""

from __future__ import annotations

from pinchgrasp.sim._deps import SimDependencyError, SimModelError, require_mujoco

require_mujoco()

from pinchgrasp._core import squeeze  # noqa: E402
from pinchgrasp.sim.contacts import contacts_of  # noqa: E402
from pinchgrasp.sim.result import DIRECTIONS, GraspResult  # noqa: E402
from pinchgrasp.sim.scene import Scene, build_scene  # noqa: E402
from pinchgrasp.sim.settings import Criteria, ObjectSettings, SimSettings  # noqa: E402
from pinchgrasp.sim.trial import Simulator, Trial, compile_scene  # noqa: E402
from pinchgrasp.sim.validate import validate  # noqa: E402

__all__ = [
    "DIRECTIONS",
    "Criteria",
    "GraspResult",
    "ObjectSettings",
    "Scene",
    "SimDependencyError",
    "SimModelError",
    "SimSettings",
    "Simulator",
    "Trial",
    "build_scene",
    "compile_scene",
    "contacts_of",
    "squeeze",
    "validate",
]
