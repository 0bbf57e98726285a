"""Optional packages: import one on first use, or say which extra installs it.

The main job (``plan`` and ``dataset`` on a mesh) needs only the required dependencies;
pictures, viewers, Ray and the tests' cross-checks need extras. :func:`require` turns a
missing one into a :class:`~pinchgrasp.MissingDependencyError` whose message names the
``pip install`` line, so that the command line prints one line and exits with status 2.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from pinchgrasp._core import MissingDependencyError

__all__ = ["require"]


def require(module: str, extra: str, feature: str) -> ModuleType:
    """Import `module`, or raise an error naming the extra that installs it.

    Parameters
    ----------
    module : str
        The module to import (``"matplotlib.pyplot"``).
    extra : str
        The pinchgrasp extra that brings it (``"plot"``).
    feature : str
        What needs it, for the message (``"--render"``).

    Returns
    -------
    module
        The imported module.

    Raises
    ------
    MissingDependencyError
        When the module (or a package it needs) is not installed.
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        top = module.split(".")[0]
        raise MissingDependencyError(
            f"{feature} needs the {top!r} package, which is not installed: "
            f"pip install 'pinchgrasp[{extra}]'"
        ) from exc
