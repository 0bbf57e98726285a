"""The optional dependencies of :mod:`pinchgrasp.sim`: MuJoCo, and CoACD for non-convex objects."""

from __future__ import annotations

from types import ModuleType

from pinchgrasp._core import MissingDependencyError
from pinchgrasp._extras import require

__all__ = ["SimDependencyError", "require_coacd", "require_mujoco"]

#: The error of a missing simulation package (the package's one class for missing extras).
SimDependencyError = MissingDependencyError


def require_mujoco() -> ModuleType:
    """Return the ``mujoco`` module, or raise the error naming the ``sim`` extra."""
    return require("mujoco", "sim", "pinchgrasp.sim")


def require_coacd() -> ModuleType:
    """Return the ``coacd`` module, or raise the error naming the ``sim`` extra."""
    return require("coacd", "sim", "the convex pieces of a non-convex object")
