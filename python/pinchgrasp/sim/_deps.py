"""The optional dependency of :mod:`pinchgrasp.sim`: MuJoCo, imported once with a clear error."""

from __future__ import annotations

from types import ModuleType
from typing import cast

from pinchgrasp._core import PinchGraspError

__all__ = ["SimDependencyError", "require_mujoco"]


class SimDependencyError(PinchGraspError):
    """MuJoCo (or CoACD, for a non-convex object) is missing: ``pip install pinchgrasp[sim]``."""


def require_mujoco() -> ModuleType:
    """Return the ``mujoco`` module, or raise :class:`SimDependencyError` naming the extra."""
    try:
        import mujoco
    except ImportError as exc:
        raise SimDependencyError(
            "pinchgrasp.sim needs MuJoCo: pip install pinchgrasp[sim]"
        ) from exc
    return cast(ModuleType, mujoco)


def require_coacd() -> ModuleType:
    """Return the ``coacd`` module, or raise :class:`SimDependencyError` naming the extra."""
    try:
        import coacd
    except ImportError as exc:
        raise SimDependencyError(
            "a non-convex object needs CoACD for its convex pieces: pip install pinchgrasp[sim]"
        ) from exc
    return cast(ModuleType, coacd)
