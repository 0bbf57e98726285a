"""Naming a hand and its fingers on the command line or in :func:`build_dataset`."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from pinchgrasp._core import Hand, HandFileError, UnknownNameError

__all__ = ["load_hand", "parse_names"]


def load_hand(hand: Hand | str | os.PathLike[str]) -> Hand:
    """Return a hand given as a Hand, a built-in name, a URDF file or a sidecar.

    Parameters
    ----------
    hand : Hand, str or os.PathLike
        A :class:`Hand`; a name of :meth:`Hand.builtin_names` (``"dlr2"``); a ``.urdf``
        file (with its ``.hand.toml`` sidecar beside it); or a ``.toml`` sidecar.

    Raises
    ------
    UnknownNameError
        A string that is neither a built-in name nor an existing file.
    HandFileError, UrdfError, SidecarError, ...
        As :meth:`Hand.from_urdf` and :meth:`Hand.from_sidecar`.
    """
    if isinstance(hand, Hand):
        return hand
    text = os.fspath(hand)
    if text in Hand.builtin_names():
        return Hand.builtin(text)
    path = Path(text)
    if not path.exists():
        raise UnknownNameError(
            f"unknown hand {text!r}: not a built-in ({', '.join(Hand.builtin_names())}) "
            "and no such file"
        )
    if path.suffix.lower() == ".toml":
        return Hand.from_sidecar(path)
    if path.suffix.lower() == ".urdf":
        return Hand.from_urdf(path)
    raise HandFileError(f"a hand file must be a .urdf or a .toml sidecar, got {path}")


def parse_names(names: str | Sequence[str]) -> tuple[str, ...]:
    """Return names given as a sequence or as one comma-separated string (``"thumb,index"``)."""
    if isinstance(names, str):
        return tuple(n.strip() for n in names.split(",") if n.strip())
    return tuple(names)
