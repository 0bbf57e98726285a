"""From an object mesh to ranked grasps: contact sets, grasp quality, planning.

Frames: ``O`` the object (mesh) frame, ``W`` the world, ``H`` the hand (URDF root
link). Units: metres and radians.
"""

from pinchgrasp._core import Collision
from pinchgrasp.planning.contacts import ContactSets, candidate_contact_sets
from pinchgrasp.planning.plan import PlannedGrasp, PlanResult, plan
from pinchgrasp.planning.quality import contact_wrenches, ferrari_canny, is_force_closure

__all__ = [
    "Collision",
    "ContactSets",
    "PlanResult",
    "PlannedGrasp",
    "candidate_contact_sets",
    "contact_wrenches",
    "ferrari_canny",
    "is_force_closure",
    "plan",
]
