"""Optional dependencies of :mod:`pinchgrasp.sim` (MuJoCo; CoACD for non-convex objects), errors."""

from __future__ import annotations

from types import ModuleType

from pinchgrasp._core import MissingDependencyError, PinchGraspError
from pinchgrasp._extras import require

__all__ = ["SimDependencyError", "SimModelError", "require_coacd", "require_mujoco"]

#: The error of a missing simulation package (the package's one class for missing extras).
SimDependencyError = MissingDependencyError


class SimModelError(PinchGraspError):
    """MuJoCo rejected the simulation model built for a hand and an object."""


def require_mujoco() -> ModuleType:
    """Return the ``mujoco`` module, or raise the error naming the ``sim`` extra."""
    return require("mujoco", "sim", "pinchgrasp.sim")


def require_coacd() -> ModuleType:
    """Return the ``coacd`` module, or raise the error naming the ``sim`` extra."""
    return require("coacd", "sim", "the convex pieces of a non-convex object")
