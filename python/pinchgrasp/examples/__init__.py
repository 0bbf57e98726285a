"""Example objects made by the package: ``example_mesh("pen" | "glass" | "phone")``."""

from __future__ import annotations

from collections.abc import Callable

from pinchgrasp._core import UnknownNameError
from pinchgrasp.examples.shapes import cocktail_glass, mobile_phone, pen
from pinchgrasp.mesh import Mesh

__all__ = ["EXAMPLES", "cocktail_glass", "example_mesh", "example_names", "mobile_phone", "pen"]

#: Example name -> builder (default dimensions). Aliases map to the same builder.
EXAMPLES: dict[str, Callable[[], Mesh]] = {
    "pen": pen,
    "glass": cocktail_glass,
    "cocktail_glass": cocktail_glass,
    "phone": mobile_phone,
    "mobile_phone": mobile_phone,
}


def example_names() -> list[str]:
    """Return the names :func:`example_mesh` accepts."""
    return list(EXAMPLES)


def example_mesh(name: str) -> Mesh:
    """Return an example object by name.

    Parameters
    ----------
    name : str
        ``"pen"``, ``"glass"`` (``"cocktail_glass"``) or ``"phone"`` (``"mobile_phone"``).

    Returns
    -------
    Mesh
        In metres, object frame (see :mod:`pinchgrasp.examples.shapes`).

    Raises
    ------
    UnknownNameError
        For other names.
    """
    try:
        builder = EXAMPLES[name]
    except KeyError:
        raise UnknownNameError(
            f"unknown example object {name!r}; known: {', '.join(EXAMPLES)}"
        ) from None
    return builder()
